// A structure's signed-distance field (mm, positive inside) from its closed planar contours:
// exact in each contour plane (plane_distance.h) and reconstructed between and beyond them.
//
// `cubic` (the default): along the plane normal through each lattice column, a piecewise cubic
// Hermite through the planes' distances — C1 across every plane — whose slope at a plane is that
// of the parabola through it and its two neighbours (non-uniform Catmull–Rom, so unevenly spaced
// planes and a missing plane are interpolated alike), limited where the distances are monotone
// to three times the smaller neighbouring secant (Hyman 1983), so it never overshoots between
// planes that agree (a cylinder's side stays straight). Shape-based interpolation of distance
// images (Raya & Udupa 1990; Herman et al. 1992) needs no correspondence between contours, so a
// contour that splits in two, a hole and a branch that ends are interpolated without special
// cases. Beyond the first and last planes the shape closes by continuing its profile: the end
// sections' size ρ (the inradius, or √(area/π) for a section larger than the distances computed)
// has ρ² extrapolated — a parabola through the end's three planes, a line from two — to 0 at the
// closing distance δc (at most one gap). Virtual planes beyond the end hold the end section
// scaled about its centroid by σ = ¾, ½, ¼ (σ·D(c + (p − c)/σ)), or, for a ring or several
// contours, thinned (D − (1 − σ)ρ), where ρ² has fallen to σ²ρ², and one beyond the tip where
// every sample is outside; the same cubic through them rounds the cap. A blunt end (its profile
// would not close within two gaps: a box) ends in a flat lid instead, half a gap out when its
// sections do not shrink (docs/structures.md). Contours traced on pixel edges are smoothed
// first (pixel_staircase.h).
//
// `linear`: the earlier reconstruction, kept for comparison — linear between neighbouring
// planes (a kink at each) and a flat lid half a gap beyond the end planes.
#pragma once

#include "contours/planar_contours.h"

#include <string>
#include <vector>

namespace isoink {

enum class ContourInterpolation { cubic, linear };
const char* contour_interpolation_name(ContourInterpolation m);
bool parse_contour_interpolation(const std::string& name, ContourInterpolation& out);

struct ContourFieldGrid {
    ivec3 dims{1};
    vec3 spacing{1.0};  // mm; sample (i, j, k) lies at (i·sx, j·sy) in-plane, w = k·sz
};

// Fills dims.x × dims.y × dims.z floats (x fastest) with the field, clamped to ± band. `planes`
// sorted by w, at least one; `single_gap` is the gap assumed around a ROI on one plane (the
// slice spacing of its image).
void fill_contour_field(const std::vector<ContourPlane>& planes, const ContourFieldGrid& grid,
                        double band, double single_gap, ContourInterpolation method, float* out);

}  // namespace isoink
