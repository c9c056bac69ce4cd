#include "lines/line_field.h"

#include "core/error.h"
#include "volume/gaussian_crop.h"

#include <algorithm>
#include <chrono>

namespace isoink {

const char* line_kernel_name(LineKernel k) {
    return k == LineKernel::central ? "central" : "bspline3";
}

bool parse_line_kernel(const std::string& text, LineKernel& out) {
    if (text == "central")
        out = LineKernel::central;
    else if (text == "bspline3")
        out = LineKernel::bspline3;
    else
        return false;
    return true;
}

vec3 LineReconstruction::scale_for(const Volume& v) const {
    if (kernel == LineKernel::central) return vec3(0.0);
    if (scale_mm >= 0.0) return vec3(scale_mm);
    return v.grid().spacing;
}

LineField::LineField(const Volume& volume, const LineReconstruction& r, const ivec3& lo,
                     const ivec3& hi)
    : volume_(volume),
      to_world_(glm::transpose(glm::inverse(volume.grid().index_to_world_linear()))) {
    ISOINK_CHECK(r.kernel == LineKernel::bspline3);
    const vec3 scale = r.scale_for(volume);
    if (scale.x > 0.0 || scale.y > 0.0 || scale.z > 0.0) {
        scale_mm_ = scale;
        const auto t0 = std::chrono::steady_clock::now();
        // The B-spline reads two nodes beyond a cell on each side.
        const ivec3 lo2 = lo - 2, hi2 = hi + 2;
        smoothed_.emplace(gaussian_crop(volume, lo2, hi2, scale));
        offset_ = glm::max(vec3(lo2), vec3(0.0));
        smoothing_seconds_ =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    probe_ = std::make_unique<FieldProbe>(volume_, Kernel::bspline3);
    if (smoothed_) smoothed_probe_ = std::make_unique<FieldProbe>(*smoothed_, Kernel::bspline3);
}

LineField::~LineField() = default;

void LineField::at(const vec3& p_index, vec3& gradient, mat3& hessian, vec3* smoothed_gradient,
                   bool want_hessian) const {
    const bool raw_hessian = want_hessian && !smoothed_probe_;
    const Derivatives d = probe_->at_index(p_index, raw_hessian);
    gradient = to_world_ * d.gradient;
    if (!smoothed_probe_) {
        hessian = to_world_ * d.hessian * glm::transpose(to_world_);
        if (smoothed_gradient) *smoothed_gradient = gradient;
        return;
    }
    if (!want_hessian && !smoothed_gradient) {
        hessian = mat3(0.0);
        return;
    }
    const Derivatives s = smoothed_probe_->at_index(p_index - offset_, want_hessian);
    hessian = to_world_ * s.hessian * glm::transpose(to_world_);
    if (smoothed_gradient) *smoothed_gradient = to_world_ * s.gradient;
}

std::uint64_t LineField::smoothed_bytes() const { return smoothed_ ? smoothed_->byte_count() : 0; }

}  // namespace isoink
