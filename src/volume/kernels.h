// Reconstruction kernels for values and derivatives at any point: trilinear with central
// differences (the papers' choice), tricubic Catmull–Rom (interpolating, C1), the cubic and the
// quintic B-splines (C2 and C4), and Teem's C4 hexic (C4, support 6, reproduces cubics). The
// last three approximate; after the recursive prefilter of Unser et al. they interpolate.
#pragma once

#include "core/math.h"
#include "volume/volume.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace isoink {

enum class Kernel { trilinear, catmull_rom, bspline3, bspline5, c4hexic };

constexpr std::array<Kernel, 5> all_kernels() {
    return {Kernel::trilinear, Kernel::catmull_rom, Kernel::bspline3, Kernel::bspline5,
            Kernel::c4hexic};
}
const char* kernel_name(Kernel k);
// Accepts every kernel's name (and catmull_rom for catmull-rom). False for anything else.
bool parse_kernel(const std::string& text, Kernel& out);
// "trilinear, catmull-rom, bspline3, bspline5, c4hexic": every kernel's name, for messages.
std::string kernel_names();
// Samples on each side of a point the kernel reads: 1 (trilinear), 2 (cubics), 3 (hexics).
int kernel_radius(Kernel k);
// The poles of the recursive filter that makes an approximating kernel interpolate (one for
// bspline3, two for bspline5 and c4hexic); empty for the interpolating ones.
std::vector<double> prefilter_poles(Kernel k);

// Value, gradient and Hessian in world units (mm), at one point.
struct Derivatives {
    double value = 0.0;
    vec3 gradient{0.0};
    mat3 hessian{0.0};
};

// With Kernel::trilinear its value and gradient are VoxelView's (volume/voxel_view.h says which
// Hessian each has, and why).
class FieldProbe {
public:
    // The volume must outlive the probe. `prefilter` (for a kernel with prefilter poles; ignored
    // for the others) computes a float64 copy of the coefficients c with Σ c k = samples, so the
    // kernel interpolates; it is checked against the memory limit.
    FieldProbe(const Volume& volume, Kernel kernel, bool prefilter = false);
    ~FieldProbe();
    FieldProbe(FieldProbe&&) noexcept;

    // Points outside the lattice are clamped to it; taps beyond it repeat the edge sample (or, on
    // prefiltered coefficients, mirror the lattice as the prefilter does). Thread-safe.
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

// The coefficients c with Σ c k = samples at every voxel (mirror boundaries) for a symmetric
// kernel k with k's integer samples summing to 1, computed in place, axis by axis, with one
// causal/anticausal recursive filter per pole (Unser, Aldroubi, Eden).
void interpolation_prefilter(double* data, const ivec3& dims, const std::vector<double>& poles);
// interpolation_prefilter for the cubic B-spline (pole √3 − 2).
void bspline_prefilter(double* data, const ivec3& dims);

}  // namespace isoink
