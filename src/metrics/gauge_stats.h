// The measures of a gauge-figure study (DESIGN.md "Gauge figures"; Koenderink, van Doorn,
// Kappers 1992; Cole et al. 2009): normals in view space (x right, y up, z toward the eye), the
// angle between a setting and the truth, slant and tilt, percentile-bootstrap intervals of a
// mean, the best bas-relief (affine depth) correction of one observer's settings, the error an
// observer answering at random would make, and the consistency of repeated settings.
#pragma once

#include "core/math.h"

#include <cstdint>
#include <vector>

namespace isoink {

// The angle between two unit vectors, degrees, exact near 0 and 180 (atan2 of |a×b| and a·b).
double angle_deg(const vec3& a, const vec3& b);
// Slant: the angle between a normal and the view direction (0: facing the eye), degrees.
double slant_deg(const vec3& n);
// Tilt: the direction of the normal's image-plane projection, degrees in (−180, 180].
double tilt_deg(const vec3& n);
// The smaller angle between two tilts, degrees in [0, 180].
double tilt_difference_deg(double a, double b);

struct Interval {
    double lo = 0.0, hi = 0.0;
};
// The 2.5 and 97.5 percentiles of the mean of `values` over `resamples` resamplings with
// replacement drawn from `seed` (the same interval every run). Empty values: {0, 0}.
Interval bootstrap_mean_ci(const std::vector<double>& values, int resamples, std::uint64_t seed);
double mean(const std::vector<double>& values);
double median(std::vector<double> values);

// Depth z' = λ z + μ x + ν y maps depth gradients g = (−n_x/n_z, −n_y/n_z) to λ g + (μ, ν): the
// transform that shading and texture leave undetermined. fit_bas_relief finds the λ, μ, ν whose
// image of the settings' gradients is nearest the truth's (least squares over the pairs whose
// setting and truth both have n_z ≥ min_nz: gradients of near-grazing normals are unbounded).
struct BasRelief {
    double lambda = 1.0, mu = 0.0, nu = 0.0;
    int pairs = 0;  // the pairs fitted; fewer than 2: the identity
};
BasRelief fit_bas_relief(const std::vector<vec3>& truth, const std::vector<vec3>& set,
                         double min_nz = 0.1);
// A setting after the correction: the normal of the mapped gradient.
vec3 apply_bas_relief(const BasRelief& b, const vec3& set);

// The mean angular error, degrees, of normals drawn uniformly on the hemisphere facing the eye
// (z ≥ 0) against `truth`: a deterministic quadrature (57.2958° for a truth facing the eye).
double chance_error_deg(const vec3& truth);

// A uniformly distributed unit normal on the hemisphere z ≥ 0 from two uniform numbers in [0, 1).
vec3 hemisphere_normal(double u, double v);

}  // namespace isoink
