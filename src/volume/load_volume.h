// Reading and writing volumes: NRRD (Teem), NIfTI-1 (nifticlib), MetaImage, headerless raw.
// World space is LPS millimetres where the file defines patient space (NIfTI's RAS is turned
// into LPS; so is an NRRD in right-anterior-superior), otherwise the file's own frame.
#pragma once

#include "volume/volume.h"

#include <optional>
#include <string>

namespace isoink {

// What to do with NaN and ±Inf samples in floating-point volumes.
struct NanPolicy {
    bool replace = false;      // false: refuse the volume (the default)
    double replacement = 0.0;  // the value that replaces every non-finite sample
};

// Layout of a headerless raw file, given in the scene.
struct RawLayout {
    ivec3 dims{0};
    SampleType type = SampleType::uint8;
    vec3 spacing{1.0};
    vec3 origin{0.0};
    bool big_endian = false;
    std::uint64_t header_bytes = 0;  // bytes to skip at the start of the file
};

struct LoadOptions {
    NanPolicy nan;
    std::optional<RawLayout> raw;  // set: the file is read as headerless raw
};

// Chooses the reader by extension (.nrrd .nhdr .nii .nii.gz .mha .mhd) or options.raw.
// Refuses, before allocating, headers that claim more samples than the file holds or than the
// memory limit allows. Throws InputError naming the file.
Volume load_volume(const std::string& path, const LoadOptions& options = {});

Volume read_nrrd(const std::string& path);
Volume read_nifti(const std::string& path);
Volume read_metaimage(const std::string& path);
Volume read_raw(const std::string& path, const RawLayout& layout);

struct NrrdWriteOptions {
    bool gzip = true;
    bool big_endian = false;
};
// Writes an attached-header .nrrd atomically. Throws InputError on failure.
void write_nrrd(const Volume& volume, const std::string& path,
                const NrrdWriteOptions& options = {});

// Writes a single-file NIfTI-1 (.nii, or .nii.gz compressed) atomically, in the volume's sample
// type, placed by its sform and qform (the patient frame's LPS as NIfTI's RAS). Throws
// InputError on failure.
void write_nifti(const Volume& volume, const std::string& path);

// Applies the policy; throws InputError naming the count and the first bad voxel when refused.
// Returns how many samples were replaced.
std::uint64_t apply_nan_policy(Volume& volume, const NanPolicy& policy);

// Grid sanity shared by the readers: positive dims, finite positive spacing, an invertible
// direction matrix. Throws InputError naming `source`.
void check_grid(const Grid& grid, const std::string& source);

// Size of a file in bytes; throws InputError when it cannot be opened.
std::uint64_t file_size_or_throw(const std::string& path);

}  // namespace isoink
