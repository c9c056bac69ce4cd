// The smooth reconstruction the line functions read (Burns et al. §3.1 leave the choice open):
// n̂ = −∇φ/|∇φ| comes from the approximating cubic B-spline of the samples, and the Hessian for
// s from the B-spline of the field first smoothed by a Gaussian of `scale_mm` (second
// derivatives are where noise lives), while the isosurface the lines lie on stays the
// trilinear one the raycaster draws (marching-cubes vertices on the lattice edges). Contours
// therefore stay on the surface's own silhouette, which visibility tests against; a smoothed
// normal would put them behind it.
// The papers' central differences remain as the kernel "central" (a null LineField).
#pragma once

#include "core/math.h"
#include "volume/kernels.h"
#include "volume/volume.h"

#include <memory>
#include <optional>
#include <string>

namespace isoink {

enum class LineKernel { central, bspline3 };
const char* line_kernel_name(LineKernel k);
bool parse_line_kernel(const std::string& text, LineKernel& out);  // "central", "bspline3"

struct LineReconstruction {
    LineKernel kernel = LineKernel::bspline3;
    // Gaussian σ applied first (bspline3 only), mm; 0: none; negative: "auto", one voxel along
    // each lattice axis (its spacing). The smoothed field gives s and confirms contours.
    double scale_mm = -1.0;
    vec3 scale_for(const Volume& v) const;  // σ along each lattice axis, mm
};

class LineField {
public:
    // Derivatives are asked for inside the lattice nodes lo … hi (a surface's active box);
    // with a scale, only that box (plus the B-spline's support) is smoothed and kept, checked
    // against the memory limit. The volume must outlive this. Kernel must be bspline3.
    LineField(const Volume& volume, const LineReconstruction& r, const ivec3& lo, const ivec3& hi);
    ~LineField();

    // World gradient (of the samples' B-spline) and Hessian (of the smoothed field's, when there
    // is a scale), mm, at an index-space point of the volume; `smoothed_gradient` (may be null)
    // receives the smoothed field's gradient (the samples' without a scale). Thread-safe.
    // want_hessian false: the Hessian is left zero (contours need none; half the work).
    void at(const vec3& p_index, vec3& gradient, mat3& hessian, vec3* smoothed_gradient = nullptr,
            bool want_hessian = true) const;
    bool smoothed() const { return bool(smoothed_probe_); }

    std::uint64_t smoothed_bytes() const;  // the smoothed box's samples (0 without a scale)
    const vec3& scale_mm() const { return scale_mm_; }  // the Gaussian σ per axis (0: none)
    double smoothing_seconds() const { return smoothing_seconds_; }

private:
    const Volume& volume_;
    std::optional<Volume> smoothed_;
    vec3 offset_{0.0};  // the smoothed box's node lo, in the volume's index space
    std::unique_ptr<FieldProbe> probe_, smoothed_probe_;
    mat3 to_world_;  // M⁻ᵀ: index-space gradient → world
    double smoothing_seconds_ = 0.0;
    vec3 scale_mm_{0.0};
};

}  // namespace isoink
