// Principal curvatures and directions of isosurfaces from the gradient and Hessian of the field.
// Kindlmann, Whitaker, Tasdizen, Möller, "Curvature-based transfer functions for direct volume
// rendering", 2003: the geometry tensor G = −P H P / |g| restricted to the tangent plane.
#pragma once

#include "core/math.h"

namespace isoink {

struct Curvature {
    double k1 = 0.0, k2 = 0.0;  // 1/mm; |k1| ≥ |k2|; positive where the surface bends away from n
    vec3 e1{0.0}, e2{0.0};      // unit principal directions (e1 for k1), tangent, e1 × e2 = n
    vec3 normal{0.0};           // n = −g/|g|: toward lower values
    bool valid = false;         // false: |g| below the floor; every other field is then zero
    bool umbilic = false;       // |k1 − k2| tiny: e1 is the deterministic tangent basis vector
};

// `gradient_floor`: gradients shorter than this count as zero (plateaus). Umbilics are points
// where |k1 − k2| ≤ 1e-6 · max(|k1|, |k2|) + 1e-12 / mm; there e1 is the first tangent basis
// vector (built from the axis least aligned with n), so the choice is the same every run.
Curvature curvature_from_derivatives(const vec3& gradient, const mat3& hessian,
                                     double gradient_floor);

// A tangent basis (u, v) of a unit normal: deterministic, u × v = n.
void tangent_basis(const vec3& n, vec3& u, vec3& v);

}  // namespace isoink
