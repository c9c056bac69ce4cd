// Reconstruction kernels for values and derivatives at any point: trilinear with central
// differences (the papers' choice), tricubic Catmull–Rom (interpolating, C1), and the tricubic
// B-spline (C2; approximating, or interpolating after the recursive prefilter of Unser et al.).
#pragma once

#include "core/math.h"
#include "volume/volume.h"

#include <memory>
#include <string>

namespace isoink {

enum class Kernel { trilinear, catmull_rom, bspline3 };

const char* kernel_name(Kernel k);
// Accepts "trilinear", "catmull-rom" (or catmull_rom), "bspline3". False for anything else.
bool parse_kernel(const std::string& text, Kernel& out);
// "trilinear, catmull-rom, bspline3": every kernel's name, for messages.
std::string kernel_names();

// Value, gradient and Hessian in world units (mm), at one point.
struct Derivatives {
    double value = 0.0;
    vec3 gradient{0.0};
    mat3 hessian{0.0};
};

class FieldProbe {
public:
    // The volume must outlive the probe. `prefilter` (B-spline only) computes a float64 copy of
    // B-spline coefficients so the kernel interpolates; it is checked against the memory limit.
    FieldProbe(const Volume& volume, Kernel kernel, bool prefilter = false);
    ~FieldProbe();
    FieldProbe(FieldProbe&&) noexcept;

    // Points outside the lattice are clamped to it (edge samples repeat). Thread-safe.
    // hessian false: the cubic kernels skip the second derivatives (left zero).
    Derivatives at_index(const vec3& p_index, bool hessian = true) const;
    Derivatives at_world(const vec3& p_world) const;

    Kernel kernel() const { return kernel_; }
    const Volume& volume() const { return volume_; }

private:
    const Volume& volume_;
    Kernel kernel_;
    mat3 world_to_index_;                     // (D S)^{-1}
    std::unique_ptr<double[]> coefficients_;  // prefiltered B-spline coefficients, or empty
};

// The B-spline coefficients c with Σ c β3 = samples at every voxel (mirror boundaries), computed
// in place, axis by axis, with the causal/anticausal recursive filter (pole √3 − 2).
void bspline_prefilter(double* data, const ivec3& dims);

}  // namespace isoink
