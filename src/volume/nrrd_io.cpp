// NRRD through Teem's nrrd: a header-only pass checks the claimed size against the file and the
// memory limit before any sample is allocated. Raw and gzip samples in one data file are then
// read straight into the volume (raw_samples.h); anything else is Teem's full load, whose buffer
// the Volume keeps.
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/memory.h"
#include "volume/load_volume.h"
#include "volume/raw_samples.h"

#include <teem/nrrd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace isoink {
namespace {

// Teem reports errors as a multi-line biff trace, outermost call first; its last line is the
// specific complaint. Keep that, without the "[nrrd] function:" prefix.
std::string biff_message() {
    char* err = biffGetDone(NRRD);
    std::string text = err ? err : "unknown error";
    free(err);
    std::string last;
    std::size_t start = 0;
    while (start < text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        std::string line = text.substr(start, end - start);
        if (line.find_first_not_of(" \t") != std::string::npos) last = line;
        start = end + 1;
    }
    const auto colon = last.find(": ");
    if (last.rfind("[nrrd]", 0) == 0 && colon != std::string::npos) last = last.substr(colon + 2);
    return last;
}

struct NrrdDeleter {
    void operator()(Nrrd* n) const { nrrdNuke(n); }
};
struct NioDeleter {
    void operator()(NrrdIoState* n) const {
        if (n->dataFile) {
            std::fclose(n->dataFile);
            n->dataFile = nullptr;
        }
        nrrdIoStateNix(n);
    }
};

bool nrrd_to_sample_type(int type, SampleType& out) {
    switch (type) {
        case nrrdTypeUChar:
            out = SampleType::uint8;
            return true;
        case nrrdTypeChar:
            out = SampleType::int8;
            return true;
        case nrrdTypeUShort:
            out = SampleType::uint16;
            return true;
        case nrrdTypeShort:
            out = SampleType::int16;
            return true;
        case nrrdTypeUInt:
            out = SampleType::uint32;
            return true;
        case nrrdTypeInt:
            out = SampleType::int32;
            return true;
        case nrrdTypeFloat:
            out = SampleType::float32;
            return true;
        case nrrdTypeDouble:
            out = SampleType::float64;
            return true;
        default:
            return false;
    }
}

int sample_type_to_nrrd(SampleType type) {
    switch (type) {
        case SampleType::uint8:
            return nrrdTypeUChar;
        case SampleType::int8:
            return nrrdTypeChar;
        case SampleType::uint16:
            return nrrdTypeUShort;
        case SampleType::int16:
            return nrrdTypeShort;
        case SampleType::uint32:
            return nrrdTypeUInt;
        case SampleType::int32:
            return nrrdTypeInt;
        case SampleType::float32:
            return nrrdTypeFloat;
        case SampleType::float64:
            return nrrdTypeDouble;
    }
    return nrrdTypeDouble;
}

// The grid of a loaded header: sizes, and either space directions + origin or plain spacings.
Grid nrrd_grid(const Nrrd* nrrd, const std::string& path) {
    if (nrrd->dim != 2 && nrrd->dim != 3)
        throw InputError(path + ": has " + std::to_string(nrrd->dim) +
                         " axes; expected a scalar volume with 3 (or a single 2D slice)");
    Grid grid;
    for (unsigned a = 0; a < nrrd->dim; ++a) {
        if (nrrd->axis[a].size > size_t(1) << 30)
            throw InputError(path + ": axis " + std::to_string(a) + " claims " +
                             std::to_string(nrrd->axis[a].size) +
                             " samples; expected fewer than 2^30");
        grid.dims[a] = int(nrrd->axis[a].size);
    }
    if (nrrd->dim == 2) grid.dims[2] = 1;
    if (nrrd->spaceDim > 0) {
        if (nrrd->spaceDim != 3)
            throw InputError(path + ": space dimension is " + std::to_string(nrrd->spaceDim) +
                             "; expected 3");
        for (unsigned a = 0; a < nrrd->dim; ++a) {
            vec3 d(nrrd->axis[a].spaceDirection[0], nrrd->axis[a].spaceDirection[1],
                   nrrd->axis[a].spaceDirection[2]);
            if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z))
                throw InputError(path + ": axis " + std::to_string(a) +
                                 " has no space direction; expected one for each spatial axis");
            grid.spacing[a] = glm::length(d);
            if (!(grid.spacing[a] > 0.0))
                throw InputError(path + ": axis " + std::to_string(a) +
                                 " has a zero space direction");
            grid.direction[a] = d / grid.spacing[a];
        }
        if (nrrd->dim == 2)
            grid.direction[2] = glm::normalize(glm::cross(grid.direction[0], grid.direction[1]));
        for (int c = 0; c < 3; ++c)
            grid.origin[c] = std::isfinite(nrrd->spaceOrigin[c]) ? nrrd->spaceOrigin[c] : 0.0;
        // Patient spaces other than LPS are turned into LPS, so volumes from DICOM and NIfTI meet.
        vec3 flip(1.0);
        if (nrrd->space == nrrdSpaceRightAnteriorSuperior) flip = vec3(-1, -1, 1);
        if (nrrd->space == nrrdSpaceLeftAnteriorSuperior) flip = vec3(1, -1, 1);
        for (int a = 0; a < 3; ++a) grid.direction[a] *= flip;
        grid.origin *= flip;
    } else {
        for (unsigned a = 0; a < nrrd->dim; ++a) {
            const double s = nrrd->axis[a].spacing;
            grid.spacing[a] = std::isfinite(s) ? std::abs(s) : 1.0;
            if (std::isfinite(s) && s < 0) grid.direction[a][a] = -1.0;
            const double m = nrrd->axis[a].min;
            grid.origin[a] = std::isfinite(m) ? m : 0.0;
        }
    }
    check_grid(grid, path);
    return grid;
}

// Inflates the gzip data from the file's position into scratch space and refuses it unless it
// holds at least `needed` bytes. Teem leaks its gzip stream when the data are truncated or
// corrupt (found by fuzzing: 2 GB after 158 000 bad inputs), so such data must not reach it; the
// cost is one extra inflate of the samples.
void check_gzip_stream(std::FILE* f, std::uint64_t needed, const std::string& path) {
    z_stream zs{};
    if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK)
        throw InputError(path + ": zlib could not start");
    std::vector<unsigned char> in(1 << 16), out(1 << 16);
    std::uint64_t produced = 0;
    int rc = Z_OK;
    bool failed = false;
    while (produced < needed && !failed) {
        if (zs.avail_in == 0) {
            const std::size_t n = std::fread(in.data(), 1, in.size(), f);
            if (n == 0) break;
            zs.next_in = in.data();
            zs.avail_in = unsigned(n);
        }
        zs.next_out = out.data();
        zs.avail_out = unsigned(out.size());
        rc = inflate(&zs, Z_NO_FLUSH);
        produced += out.size() - zs.avail_out;
        if (rc == Z_STREAM_END) {
            if (produced < needed && inflateReset(&zs) != Z_OK)
                failed = true;  // another gzip member may follow
        } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
            failed = true;
        }
    }
    inflateEnd(&zs);
    if (produced < needed)
        throw InputError(path + ": could not read the samples: the gzip data " +
                         (failed ? std::string("are corrupt") : "end early") + " after " +
                         std::to_string(produced) + " of " + std::to_string(needed) + " bytes");
}

// Refuses a header whose data cannot be in the file, before Teem allocates it.
void check_claimed_size(const Nrrd* nrrd, const NrrdIoState* nio, const std::string& path,
                        std::uint64_t needed) {
    check_allocation(needed, path);
    if (!nio->dataFile || (nio->dataFNArr && nio->dataFNArr->len > 1)) return;
    const long pos = std::ftell(nio->dataFile);
    std::fseek(nio->dataFile, 0, SEEK_END);
    const long end = std::ftell(nio->dataFile);
    if (pos < 0 || end < 0) return;
    // With the data file kept open, Teem has already moved past the header and any byte skip.
    const std::uint64_t available = std::uint64_t(end - pos);
    const NrrdEncoding* enc = nio->encoding;
    (void)nrrd;
    if (enc == nrrdEncodingRaw) {
        if (available < needed && nio->byteSkip >= 0)
            throw InputError(path + ": header declares " + std::to_string(needed) +
                             " bytes of raw samples but the data file holds " +
                             std::to_string(available) + " (truncated?)");
    } else if (enc == nrrdEncodingGzip || enc == nrrdEncodingBzip2) {
        // Deflate cannot expand data more than about 1032:1.
        if (needed > available * 1100 + (std::uint64_t(1) << 20))
            throw InputError(path + ": header declares " + std::to_string(needed) +
                             " bytes of samples, more than " + std::to_string(available) +
                             " compressed bytes can hold");
        if (enc == nrrdEncodingGzip && std::fseek(nio->dataFile, pos, SEEK_SET) == 0)
            check_gzip_stream(nio->dataFile, needed, path);
    }
}

}  // namespace

Volume read_nrrd(const std::string& path) {
    std::unique_ptr<Nrrd, NrrdDeleter> header(nrrdNew());
    {
        std::unique_ptr<NrrdIoState, NioDeleter> nio(nrrdIoStateNew());
        nio->skipData = AIR_TRUE;
        nio->keepNrrdDataFileOpen = AIR_TRUE;
        if (nrrdLoad(header.get(), path.c_str(), nio.get()))
            throw InputError(path + ": not a readable NRRD header: " + biff_message());
        SampleType type;
        if (!nrrd_to_sample_type(header->type, type))
            throw InputError(path + ": sample type '" +
                             std::string(airEnumStr(nrrdType, header->type)) +
                             "' is not supported; expected (u)int8/16/32, float or double");
        const Grid grid = nrrd_grid(header.get(), path);
        const std::uint64_t needed = grid.byte_count(type, path);
        // Raw or gzip samples in one data file, with no skips: read straight into the volume
        // (one read, or one libdeflate inflate); Teem reads everything else.
        const NrrdEncoding* enc = nio->encoding;
        const bool one_file = nio->dataFile && !(nio->dataFNArr && nio->dataFNArr->len > 1);
        if (one_file && nio->byteSkip == 0 && nio->lineSkip == 0 &&
            (enc == nrrdEncodingRaw || enc == nrrdEncodingGzip)) {
            const long pos = std::ftell(nio->dataFile);
            if (pos >= 0) {
                check_allocation(needed, path);
                Volume volume(grid, type, path);
                volume.source = path;
                const bool big = sample_size(type) > 1 && nio->endian == airEndianBig;
                const bool little = sample_size(type) == 1 || nio->endian == airEndianLittle;
                if (big || little) {
                    if (enc == nrrdEncodingRaw)
                        read_raw_samples(nio->dataFile, std::uint64_t(pos), path, big, volume);
                    else
                        read_compressed_samples(nio->dataFile, std::uint64_t(pos), 0, path, big,
                                                volume);
                    return volume;
                }
            }
        }
        check_claimed_size(header.get(), nio.get(), path, needed);
    }
    std::unique_ptr<Nrrd, NrrdDeleter> nrrd(nrrdNew());
    if (nrrdLoad(nrrd.get(), path.c_str(), nullptr))
        throw InputError(path + ": could not read the samples: " + biff_message());
    SampleType type = SampleType::float32;
    if (!nrrd_to_sample_type(nrrd->type, type))
        throw InputError(path + ": the sample type changed between reads");
    const Grid grid = nrrd_grid(nrrd.get(), path);
    void* data = nrrd->data;
    nrrd->data = nullptr;  // the Volume owns it now
    Volume volume(grid, type, data);
    volume.source = path;
    return volume;
}

void write_nrrd(const Volume& volume, const std::string& path, const NrrdWriteOptions& options) {
    if (file_extension(path) != ".nrrd")
        throw InputError(path +
                         ": volumes are written as attached-header NRRD; expected a .nrrd name");
    AtomicOutput out(path);
    std::unique_ptr<Nrrd, NrrdDeleter> nrrd(nrrdNew());
    const Grid& g = volume.grid();
    // Teem labels the byte order it is told but writes memory order: swap a copy ourselves.
    const bool swap =
        options.big_endian != (airMyEndian() == airEndianBig) && sample_size(volume.type()) > 1;
    std::vector<unsigned char> swapped;
    const void* samples = volume.data();
    if (swap) {
        const std::size_t size = sample_size(volume.type());
        check_allocation(volume.byte_count(), path + " (byte-swapped copy)");
        const auto* src = static_cast<const unsigned char*>(volume.data());
        swapped.assign(src, src + volume.byte_count());
        for (std::size_t i = 0; i < swapped.size(); i += size)
            std::reverse(&swapped[i], &swapped[i] + size);
        samples = swapped.data();
    }
    // nrrdWrap_nva does not copy; the nrrd must not free our buffer, so it is cleared below.
    size_t sizes[3] = {size_t(g.dims.x), size_t(g.dims.y), size_t(g.dims.z)};
    if (nrrdWrap_nva(nrrd.get(), const_cast<void*>(samples), sample_type_to_nrrd(volume.type()), 3,
                     sizes) ||
        nrrdSpaceDimensionSet(nrrd.get(), 3)) {
        nrrd->data = nullptr;
        throw InputError(path + ": " + biff_message());
    }
    double dirs[NRRD_DIM_MAX][NRRD_SPACE_DIM_MAX];
    for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) dirs[a][c] = g.direction[a][c] * g.spacing[a];
    nrrdAxisInfoSet_nva(nrrd.get(), nrrdAxisInfoSpaceDirection, dirs);
    int centers[NRRD_DIM_MAX] = {nrrdCenterNode, nrrdCenterNode, nrrdCenterNode};
    nrrdAxisInfoSet_nva(nrrd.get(), nrrdAxisInfoCenter, centers);
    const double origin[3] = {g.origin.x, g.origin.y, g.origin.z};
    nrrdSpaceOriginSet(nrrd.get(), origin);
    std::unique_ptr<NrrdIoState, NioDeleter> nio(nrrdIoStateNew());
    nio->encoding = options.gzip ? nrrdEncodingGzip : nrrdEncodingRaw;
    nio->endian = options.big_endian ? airEndianBig : airEndianLittle;
    const int failed = nrrdSave(out.temp_path().c_str(), nrrd.get(), nio.get());
    nrrd->data = nullptr;
    if (failed) throw InputError(path + ": could not write: " + biff_message());
    out.commit();
}

}  // namespace isoink
