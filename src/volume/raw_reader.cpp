// Headerless raw volumes (layout from the scene) and the sample-block reading MetaImage shares.
#include "core/error.h"
#include "core/memory.h"
#include "volume/finite_scan.h"
#include "volume/load_volume.h"
#include "volume/raw_samples.h"

#include <libdeflate.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace isoink {
namespace {

// The bytes each read asks for: one 2 MiB page of the volume, still in the core's cache when it
// is swapped and scanned, large enough that the system calls cost nothing (bench/README.md).
constexpr std::uint64_t read_chunk = std::uint64_t(2) << 20;

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

// Reverses the bytes of each of the samples in p[0, bytes) (bytes a multiple of `size`): a
// byte-swap per sample, which the compiler turns into vector shuffles.
std::uint16_t byte_swapped(std::uint16_t u) { return __builtin_bswap16(u); }
std::uint32_t byte_swapped(std::uint32_t u) { return __builtin_bswap32(u); }
std::uint64_t byte_swapped(std::uint64_t u) { return __builtin_bswap64(u); }

template <class U>
void swap_run(unsigned char* p, std::uint64_t bytes) {
    for (std::uint64_t at = 0; at + sizeof(U) <= bytes; at += sizeof(U)) {
        U u;
        std::memcpy(&u, p + at, sizeof(U));
        u = byte_swapped(u);
        std::memcpy(p + at, &u, sizeof(U));
    }
}

void swap_run(unsigned char* p, std::uint64_t bytes, std::size_t size) {
    if (size == 2) swap_run<std::uint16_t>(p, bytes);
    if (size == 4) swap_run<std::uint32_t>(p, bytes);
    if (size == 8) swap_run<std::uint64_t>(p, bytes);
}

// In parallel: a 256³ float volume is 16 M swaps.
void swap_bytes(Volume& volume) {
    const std::size_t size = sample_size(volume.type());
    if (size == 1) return;
    unsigned char* p = static_cast<unsigned char*>(volume.data());
    const std::uint64_t n = volume.grid().voxel_count();
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, n, 1 << 16), [&](const auto& r) {
        swap_run(p + r.begin() * size, (r.end() - r.begin()) * size, size);
    });
}

// Whether the samples in p[0, bytes) hold a NaN or an infinity (false for integer types).
bool run_non_finite(const unsigned char* p, std::uint64_t bytes, SampleType type) {
    if (type == SampleType::float32)
        return any_non_finite(reinterpret_cast<const float*>(p), bytes / sizeof(float));
    if (type == SampleType::float64)
        return any_non_finite(reinterpret_cast<const double*>(p), bytes / sizeof(double));
    return false;
}

bool host_is_big_endian() { return std::endian::native == std::endian::big; }

std::uint64_t bytes_after(std::FILE* f, std::uint64_t offset, const std::string& path) {
    if (std::fseek(f, 0, SEEK_END) != 0) throw InputError(path + ": cannot seek in the file");
    const long end = std::ftell(f);
    if (end < 0) throw InputError(path + ": cannot tell the file's size");
    if (std::uint64_t(end) < offset)
        throw InputError(path + ": data offset lies past the end of the file");
    return std::uint64_t(end) - offset;
}

// zlib's streaming inflate, for a stream that holds more than `out` (its first out.size()
// bytes are the samples, as Teem and ITK read such files) or that libdeflate refused.
std::uint64_t inflate_streaming(const unsigned char* in, std::uint64_t in_size, unsigned char* out,
                                std::uint64_t needed) {
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 32) != Z_OK) return 0;  // +32: accept zlib and gzip wrappers
    std::uint64_t produced = 0, in_left = in_size;
    int rc = Z_OK;
    zs.next_in = const_cast<unsigned char*>(in);
    while (produced < needed) {
        const uInt in_chunk = uInt(std::min<std::uint64_t>(in_left, 1u << 30));
        const uInt out_chunk = uInt(std::min<std::uint64_t>(needed - produced, 1u << 30));
        zs.avail_in = in_chunk;
        zs.next_out = out + produced;
        zs.avail_out = out_chunk;
        rc = inflate(&zs, Z_NO_FLUSH);
        produced += out_chunk - zs.avail_out;
        in_left -= in_chunk - zs.avail_in;
        if (rc == Z_STREAM_END) {
            // Another gzip member may follow.
            if (produced < needed && (in_left == 0 || inflateReset(&zs) != Z_OK)) break;
        } else if (rc != Z_OK || (zs.avail_out == out_chunk && in_left == 0)) {
            break;  // an error, or no progress
        }
    }
    inflateEnd(&zs);
    return produced;
}

}  // namespace

void read_raw_samples(std::FILE* f, std::uint64_t offset, const std::string& path, bool big_endian,
                      Volume& volume) {
    const std::uint64_t needed = volume.byte_count();
    const std::uint64_t have = bytes_after(f, offset, path);
    if (have < needed)
        throw InputError(path + ": expected " + std::to_string(needed) + " bytes of " +
                         sample_type_name(volume.type()) + " samples after byte " +
                         std::to_string(offset) + " but the file holds " + std::to_string(have) +
                         " (truncated?)");
    // Straight into the volume, in chunks read in parallel (pread, so the threads share the file
    // without sharing a position): each thread's copy out of the page cache and its page faults
    // on the fresh buffer run beside the other's. Each chunk is byte-swapped and tested for NaN
    // and infinity right after its read, while it is still in cache, so the samples cross the
    // memory bus once; the NaN policy then has nothing left to scan.
    const int fd = fileno(f);
    unsigned char* out = static_cast<unsigned char*>(volume.data());
    const std::size_t size = sample_size(volume.type());
    const bool swap = big_endian != host_is_big_endian();
    std::atomic<bool> failed{false}, non_finite{false};
    tbb::parallel_for(
        std::uint64_t(0), (needed + read_chunk - 1) / read_chunk, [&](std::uint64_t c) {
            const std::uint64_t begin = c * read_chunk, end = std::min(needed, begin + read_chunk);
            std::uint64_t at = begin;
            while (at < end && !failed) {
                const ssize_t n = pread(fd, out + at, end - at, off_t(offset + at));
                if (n <= 0) {
                    if (n < 0 && errno == EINTR) continue;
                    failed = true;
                    break;
                }
                at += std::uint64_t(n);
            }
            if (at < end) return;
            if (swap) swap_run(out + begin, end - begin, size);
            if (run_non_finite(out + begin, end - begin, volume.type())) non_finite = true;
        });
    if (failed) throw InputError(path + ": read failed after byte " + std::to_string(offset));
    volume.known_finite = !non_finite;
}

void read_raw_samples(const std::string& path, std::uint64_t offset, bool big_endian,
                      Volume& volume) {
    file_size_or_throw(path);  // "no such file" before "cannot open"
    std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
    if (!f) throw InputError(path + ": cannot open for reading");
    read_raw_samples(f.get(), offset, path, big_endian, volume);
}

void read_compressed_samples(std::FILE* f, std::uint64_t offset, std::uint64_t compressed_bytes,
                             const std::string& path, bool big_endian, Volume& volume) {
    const std::uint64_t avail = bytes_after(f, offset, path);
    if (compressed_bytes == 0 || compressed_bytes > avail) compressed_bytes = avail;
    const std::uint64_t needed = volume.byte_count();
    if (needed > compressed_bytes * 1100 + (std::uint64_t(1) << 20))
        throw InputError(path + ": expected " + std::to_string(needed) +
                         " bytes of samples, more than " + std::to_string(compressed_bytes) +
                         " compressed bytes can hold");
    check_allocation(compressed_bytes, path + " (compressed samples)");
    std::vector<unsigned char> in(compressed_bytes);
    if (std::fseek(f, long(offset), SEEK_SET) != 0 ||
        std::fread(in.data(), 1, in.size(), f) != in.size())
        throw InputError(path + ": cannot read the compressed samples");
    // libdeflate inflates each gzip member (or the one zlib stream) into the volume in one call.
    unsigned char* out = static_cast<unsigned char*>(volume.data());
    const bool gzip = in.size() >= 2 && in[0] == 0x1f && in[1] == 0x8b;
    std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> d(
        libdeflate_alloc_decompressor(), libdeflate_free_decompressor);
    if (!d) throw InputError(path + ": could not allocate a decompressor");
    std::uint64_t produced = 0, used = 0;
    libdeflate_result rc = LIBDEFLATE_SUCCESS;
    while (produced < needed && used < in.size() && rc == LIBDEFLATE_SUCCESS) {
        std::size_t in_n = 0, out_n = 0;
        rc = gzip ? libdeflate_gzip_decompress_ex(d.get(), in.data() + used, in.size() - used,
                                                  out + produced, needed - produced, &in_n, &out_n)
                  : libdeflate_zlib_decompress_ex(d.get(), in.data() + used, in.size() - used,
                                                  out + produced, needed - produced, &in_n, &out_n);
        if (rc == LIBDEFLATE_SUCCESS) {
            used += in_n;
            produced += out_n;
            if (!gzip) break;  // zlib holds one stream
        }
    }
    if (rc == LIBDEFLATE_INSUFFICIENT_SPACE)
        produced = inflate_streaming(in.data(), in.size(), out, needed);
    if (produced < needed)
        throw InputError(path + ": could not read the samples: the compressed data are " +
                         (rc == LIBDEFLATE_SUCCESS ? std::string("complete but short")
                                                   : "truncated or corrupt") +
                         ": " + std::to_string(needed) + " bytes of samples expected from " +
                         std::to_string(in.size()) + " compressed bytes");
    if (big_endian != host_is_big_endian()) swap_bytes(volume);
}

void read_compressed_samples(const std::string& path, std::uint64_t offset,
                             std::uint64_t compressed_bytes, bool big_endian, Volume& volume) {
    file_size_or_throw(path);
    std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
    if (!f) throw InputError(path + ": cannot open for reading");
    read_compressed_samples(f.get(), offset, compressed_bytes, path, big_endian, volume);
}

Volume read_raw(const std::string& path, const RawLayout& layout) {
    Grid grid;
    grid.dims = layout.dims;
    grid.spacing = layout.spacing;
    grid.origin = layout.origin;
    check_grid(grid, path);
    const std::uint64_t needed = grid.byte_count(layout.type, path);
    const std::uint64_t have = file_size_or_throw(path);
    if (have < layout.header_bytes || have - layout.header_bytes < needed)
        throw InputError(path + ": the raw layout needs " + std::to_string(needed) +
                         " bytes after " + std::to_string(layout.header_bytes) +
                         " header bytes but the file holds " + std::to_string(have));
    Volume volume(grid, layout.type, path);
    volume.source = path;
    read_raw_samples(path, layout.header_bytes, layout.big_endian, volume);
    return volume;
}

}  // namespace isoink
