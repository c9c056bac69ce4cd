// NIfTI-1 (.nii, .nii.gz) written through nifticlib, atomically: the samples in their own type,
// placed by an sform and a qform (both "scanner") from the grid, LPS becoming RAS.
#include "core/atomic_file.h"
#include "core/error.h"
#include "volume/load_volume.h"
#include "volume/nifti_types.h"

#include <nifti1_io.h>

#include <filesystem>
#include <memory>

namespace isoink {
namespace {

int nifti_datatype(SampleType t) {
    for (const auto& [code, type] : nifti_sample_types)
        if (type == t) return code;
    return DT_FLOAT32;
}

}  // namespace

void write_nifti(const Volume& volume, const std::string& path) {
    const std::string ext = file_extension(path);
    if (ext != ".nii" && ext != ".nii.gz")
        throw InputError(path +
                         ": NIfTI is written as a single file; expected a .nii or .nii.gz name");
    AtomicOutput out(path);
    const Grid& g = volume.grid();
    int dims[8] = {3, g.dims.x, g.dims.y, g.dims.z, 1, 1, 1, 1};
    struct Free {
        void operator()(nifti_image* n) const {
            n->data = nullptr;  // the volume's samples, not nifticlib's
            nifti_image_free(n);
        }
    };
    std::unique_ptr<nifti_image, Free> nim(
        nifti_make_new_nim(dims, nifti_datatype(volume.type()), 0));
    if (!nim) throw InputError(path + ": nifticlib could not make a header");
    mat44 m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m.m[r][c] = r == c && r == 3 ? 1.0f : 0.0f;
    for (int a = 0; a < 3; ++a) {
        const vec3 col = g.direction[a] * g.spacing[a];
        // LPS → RAS: negate x and y.
        m.m[0][a] = float(-col.x);
        m.m[1][a] = float(-col.y);
        m.m[2][a] = float(col.z);
        nim->pixdim[a + 1] = float(g.spacing[a]);
    }
    m.m[0][3] = float(-g.origin.x);
    m.m[1][3] = float(-g.origin.y);
    m.m[2][3] = float(g.origin.z);
    nim->dx = nim->pixdim[1];
    nim->dy = nim->pixdim[2];
    nim->dz = nim->pixdim[3];
    nim->sform_code = nim->qform_code = NIFTI_XFORM_SCANNER_ANAT;
    nim->sto_xyz = m;
    nim->sto_ijk = nifti_mat44_inverse(m);
    nifti_mat44_to_quatern(m, &nim->quatern_b, &nim->quatern_c, &nim->quatern_d, &nim->qoffset_x,
                           &nim->qoffset_y, &nim->qoffset_z, nullptr, nullptr, nullptr, &nim->qfac);
    nim->qto_xyz = nifti_quatern_to_mat44(nim->quatern_b, nim->quatern_c, nim->quatern_d,
                                          nim->qoffset_x, nim->qoffset_y, nim->qoffset_z, nim->dx,
                                          nim->dy, nim->dz, nim->qfac);
    nim->qto_ijk = nifti_mat44_inverse(nim->qto_xyz);
    nim->xyz_units = NIFTI_UNITS_MM;
    nim->data = const_cast<void*>(volume.data());
    if (nifti_set_filenames(nim.get(), out.temp_path().c_str(), 0, 1) != 0)
        throw InputError(path + ": nifticlib refused the file name");
    nifti_set_debug_level(0);
    nifti_image_write(nim.get());
    std::error_code ec;
    const auto written = std::filesystem::file_size(out.temp_path(), ec);
    // A .nii holds at least its 352-byte header; a .nii.gz at least a gzip member.
    if (ec || written < (ext == ".nii" ? 352u : 20u))
        throw InputError(path + ": nifticlib could not write the file (" +
                         (ec ? ec.message() : std::to_string(written) + " bytes") + ")");
    out.commit();
}

}  // namespace isoink
