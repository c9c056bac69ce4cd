// Reader dispatch by extension, plus the checks every reader shares.
#include "volume/load_volume.h"

#include "core/atomic_file.h"
#include "core/error.h"

#include <cmath>
#include <filesystem>

namespace isoink {

std::uint64_t file_size_or_throw(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": no such file");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path + ": cannot read its size: " + ec.message());
    return size;
}

void check_grid(const Grid& grid, const std::string& source) {
    grid.checked_voxel_count(source);
    for (int a = 0; a < 3; ++a) {
        if (!(std::isfinite(grid.spacing[a]) && grid.spacing[a] > 0.0))
            throw InputError(source + ": spacing of axis " + std::to_string(a) + " is " +
                             std::to_string(grid.spacing[a]) + "; expected a positive number");
        if (!std::isfinite(grid.origin[a])) throw InputError(source + ": the origin is not finite");
    }
    const double det = glm::determinant(grid.direction);
    if (!(std::abs(det) > 1e-6))
        throw InputError(source + ": the axis directions are degenerate (determinant " +
                         std::to_string(det) + "); expected three independent directions");
}

Volume load_volume(const std::string& path, const LoadOptions& options) {
    file_size_or_throw(path);
    Volume volume;
    const std::string ext = file_extension(path);
    if (options.raw) {
        volume = read_raw(path, *options.raw);
    } else if (ext == ".nrrd" || ext == ".nhdr") {
        volume = read_nrrd(path);
    } else if (ext == ".nii" || ext == ".nii.gz" || ext == ".hdr") {
        volume = read_nifti(path);
    } else if (ext == ".mha" || ext == ".mhd") {
        volume = read_metaimage(path);
    } else {
        throw InputError(path + ": unknown volume format '" + ext +
                         "'; expected .nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd, or a raw layout");
    }
    apply_nan_policy(volume, options.nan);
    return volume;
}

}  // namespace isoink
