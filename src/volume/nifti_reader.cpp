// NIfTI-1 (.nii, .nii.gz, .hdr/.img) through nifticlib. The header is read alone first and its
// size checked; placement comes from the sform, else the qform, else pixdim, and RAS becomes LPS.
#include "core/error.h"
#include "core/memory.h"
#include "volume/load_volume.h"
#include "volume/nifti_types.h"

#include <nifti1_io.h>

#include <cmath>

namespace isoink {
namespace {

bool nifti_to_sample_type(int datatype, SampleType& out) {
    for (const auto& [code, type] : nifti_sample_types)
        if (code == datatype) {
            out = type;
            return true;
        }
    return false;
}

struct NiftiDeleter {
    void operator()(nifti_image* n) const { nifti_image_free(n); }
};

Grid nifti_grid(const nifti_image* nim, const std::string& path) {
    for (int d = 4; d <= nim->dim[0] && d < 8; ++d)
        if (nim->dim[d] > 1)
            throw InputError(
                path + ": has " + std::to_string(nim->dim[0]) +
                " dimensions with extent > 1 beyond the third; expected a 3D scalar volume");
    Grid grid;
    grid.dims = ivec3(nim->nx, std::max(nim->ny, 1), std::max(nim->nz, 1));
    const mat44* m = nim->sform_code > 0   ? &nim->sto_xyz
                     : nim->qform_code > 0 ? &nim->qto_xyz
                                           : nullptr;
    if (m) {
        for (int a = 0; a < 3; ++a) {
            // RAS → LPS: negate the x and y rows.
            const vec3 col(-m->m[0][a], -m->m[1][a], m->m[2][a]);
            grid.spacing[a] = glm::length(col);
            if (!(grid.spacing[a] > 0.0))
                throw InputError(path + ": the " +
                                 std::string(nim->sform_code > 0 ? "sform" : "qform") +
                                 " gives axis " + std::to_string(a) + " zero length");
            grid.direction[a] = col / grid.spacing[a];
        }
        grid.origin = vec3(-m->m[0][3], -m->m[1][3], m->m[2][3]);
    } else {
        for (int a = 0; a < 3; ++a) {
            const double s = nim->pixdim[a + 1];
            grid.spacing[a] = s > 0.0 && std::isfinite(s) ? s : 1.0;
        }
    }
    check_grid(grid, path);
    return grid;
}

}  // namespace

Volume read_nifti(const std::string& path) {
    nifti_set_debug_level(0);
    std::unique_ptr<nifti_image, NiftiDeleter> nim(nifti_image_read(path.c_str(), 0));
    if (!nim) throw InputError(path + ": not a readable NIfTI-1 header");
    SampleType type;
    if (!nifti_to_sample_type(nim->datatype, type))
        throw InputError(
            path + ": NIfTI datatype " + std::to_string(nim->datatype) +
            " is not supported; expected an 8/16/32-bit integer or float/double scalar");
    const Grid grid = nifti_grid(nim.get(), path);
    const std::uint64_t needed = grid.byte_count(type, path);
    check_allocation(needed, path);
    if (nim->iname) {
        const std::uint64_t have = file_size_or_throw(nim->iname);
        const std::uint64_t offset = std::uint64_t(std::max(nim->iname_offset, 0));
        const std::uint64_t avail = have > offset ? have - offset : 0;
        const bool gz = std::string(nim->iname).ends_with(".gz");
        if (!gz && avail < needed)
            throw InputError(path + ": header declares " + std::to_string(needed) +
                             " bytes of samples but the file holds " + std::to_string(avail) +
                             " after the header (truncated?)");
        if (gz && needed > have * 1100 + (std::uint64_t(1) << 20))
            throw InputError(path + ": header declares " + std::to_string(needed) +
                             " bytes, more than the compressed file can hold");
    }
    if (nifti_image_load(nim.get()) != 0 || !nim->data)
        throw InputError(path + ": could not read the samples (truncated?)");
    const bool scaled = nim->scl_slope != 0.0f && std::isfinite(nim->scl_slope) &&
                        (nim->scl_slope != 1.0f || nim->scl_inter != 0.0f);
    if (!scaled) {
        void* data = nim->data;
        nim->data = nullptr;
        Volume volume(grid, type, data);
        volume.source = path;
        return volume;
    }
    // scl_slope/scl_inter map stored values to real ones: keep the real ones, as float32.
    Volume volume(grid, SampleType::float32, path);
    volume.source = path;
    float* out = volume.samples<float>();
    const double slope = nim->scl_slope, inter = nim->scl_inter;
    dispatch_sample_type(type, [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* in = static_cast<const T*>(nim->data);
        for (std::uint64_t i = 0; i < grid.voxel_count(); ++i)
            out[i] = float(in[i] * slope + inter);
        return 0;
    });
    return volume;
}

}  // namespace isoink
