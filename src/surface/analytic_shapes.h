// Points on the phantoms' surfaces with their closed-form normals, principal curvatures and
// directions: the truth curvature measurements are checked against.
#pragma once

#include "core/math.h"

#include <string>
#include <vector>

namespace isoink {

struct SurfaceTruth {
    vec3 p;         // world point on the surface, mm
    vec3 normal;    // outward unit normal (toward lower field values)
    double k1, k2;  // |k1| ≥ |k2|, 1/mm, positive where convex
    vec3 e1;        // unit first principal direction (zero at umbilics)
};

// Samples of the sphere(radius), torus(major, minor) and ellipsoid(a, b, c) of the phantoms,
// on a parametric grid of about `count` points.
std::vector<SurfaceTruth> sphere_truth(double radius_mm, int count);
std::vector<SurfaceTruth> torus_truth(double major_mm, double minor_mm, int count);
std::vector<SurfaceTruth> ellipsoid_truth(const vec3& axes_mm, int count);

}  // namespace isoink
