// Headerless raw volumes (layout from the scene) and the sample-block reading MetaImage shares.
#include "core/error.h"
#include "core/memory.h"
#include "volume/load_volume.h"
#include "volume/raw_samples.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <memory>
#include <vector>

namespace isoink {
namespace {

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

void swap_bytes(Volume& volume) {
    const std::size_t size = sample_size(volume.type());
    if (size == 1) return;
    unsigned char* p = static_cast<unsigned char*>(volume.data());
    const std::uint64_t n = volume.grid().voxel_count();
    for (std::uint64_t i = 0; i < n; ++i, p += size) std::reverse(p, p + size);
}

bool host_is_big_endian() { return std::endian::native == std::endian::big; }

}  // namespace

void read_raw_samples(const std::string& path, std::uint64_t offset, bool big_endian,
                      Volume& volume) {
    const std::uint64_t needed = volume.byte_count();
    const std::uint64_t have = file_size_or_throw(path);
    if (have < offset || have - offset < needed)
        throw InputError(path + ": expected " + std::to_string(needed) + " bytes of " +
                         sample_type_name(volume.type()) + " samples after byte " +
                         std::to_string(offset) + " but the file holds " +
                         std::to_string(have > offset ? have - offset : 0) + " (truncated?)");
    std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
    if (!f) throw InputError(path + ": cannot open for reading");
    if (std::fseek(f.get(), long(offset), SEEK_SET) != 0 ||
        std::fread(volume.data(), 1, needed, f.get()) != needed)
        throw InputError(path + ": read failed after byte " + std::to_string(offset));
    if (big_endian != host_is_big_endian()) swap_bytes(volume);
}

void read_compressed_samples(const std::string& path, std::uint64_t offset,
                             std::uint64_t compressed_bytes, bool big_endian, Volume& volume) {
    const std::uint64_t have = file_size_or_throw(path);
    if (have < offset) throw InputError(path + ": data offset lies past the end of the file");
    const std::uint64_t avail = have - offset;
    if (compressed_bytes == 0 || compressed_bytes > avail) compressed_bytes = avail;
    const std::uint64_t needed = volume.byte_count();
    if (needed > compressed_bytes * 1100 + (std::uint64_t(1) << 20))
        throw InputError(path + ": expected " + std::to_string(needed) +
                         " bytes of samples, more than " + std::to_string(compressed_bytes) +
                         " compressed bytes can hold");
    std::vector<unsigned char> in(compressed_bytes);
    std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
    if (!f || std::fseek(f.get(), long(offset), SEEK_SET) != 0 ||
        std::fread(in.data(), 1, in.size(), f.get()) != in.size())
        throw InputError(path + ": cannot read the compressed samples");
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 32) != Z_OK)  // +32: accept zlib and gzip wrappers
        throw InputError(path + ": zlib failed to start");
    unsigned char* out = static_cast<unsigned char*>(volume.data());
    std::uint64_t produced = 0;
    int rc = Z_OK;
    zs.next_in = in.data();
    std::uint64_t in_left = in.size();
    while (produced < needed && rc != Z_STREAM_END) {
        const uInt in_chunk = uInt(std::min<std::uint64_t>(in_left, 1u << 30));
        const uInt out_chunk = uInt(std::min<std::uint64_t>(needed - produced, 1u << 30));
        zs.avail_in = in_chunk;
        zs.next_out = out + produced;
        zs.avail_out = out_chunk;
        rc = inflate(&zs, Z_NO_FLUSH);
        produced += out_chunk - zs.avail_out;
        in_left -= in_chunk - zs.avail_in;
        if (rc != Z_OK && rc != Z_STREAM_END) break;
        if (rc == Z_OK && zs.avail_out == out_chunk && in_left == 0) break;  // no progress
    }
    inflateEnd(&zs);
    if (produced < needed)
        throw InputError(path + ": compressed samples end after " + std::to_string(produced) +
                         " of " + std::to_string(needed) + " bytes (truncated or corrupt)");
    if (big_endian != host_is_big_endian()) swap_bytes(volume);
}

Volume read_raw(const std::string& path, const RawLayout& layout) {
    Grid grid;
    grid.dims = layout.dims;
    grid.spacing = layout.spacing;
    grid.origin = layout.origin;
    check_grid(grid, path);
    const std::uint64_t needed = grid.voxel_count() * sample_size(layout.type);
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
