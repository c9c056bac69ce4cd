// Reading a block of samples from a file at an offset, in either byte order, optionally
// zlib/gzip-compressed: shared by the raw, MetaImage and NRRD readers. Raw samples go straight
// into the volume in one read; compressed ones are inflated by libdeflate straight into it
// (zlib's streaming inflate when a stream holds more than the header says).
#pragma once

#include "volume/volume.h"

#include <cstdint>
#include <cstdio>
#include <string>

namespace isoink {

// Fills volume's samples from `path` starting at byte `offset`. Throws InputError naming the
// file when it holds fewer bytes than needed (checked before reading).
void read_raw_samples(const std::string& path, std::uint64_t offset, bool big_endian,
                      Volume& volume);
// Same, for zlib or gzip-wrapped data of `compressed_bytes` (0: to the end of the file).
void read_compressed_samples(const std::string& path, std::uint64_t offset,
                             std::uint64_t compressed_bytes, bool big_endian, Volume& volume);
// The same from an open file (path names it in messages).
void read_raw_samples(std::FILE* f, std::uint64_t offset, const std::string& path, bool big_endian,
                      Volume& volume);
void read_compressed_samples(std::FILE* f, std::uint64_t offset, std::uint64_t compressed_bytes,
                             const std::string& path, bool big_endian, Volume& volume);

}  // namespace isoink
