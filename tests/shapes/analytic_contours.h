// Analytic shapes contoured on evenly spaced axial planes, as a planning system would, and the
// measures of a reconstructed field against them (tests and bench/): the normal from the field's
// gradient (as the raycaster shades: central differences, trilinear) at points of the true surface,
// the distance from each point to the field's zero along the true normal, and the silhouette's
// coverage from above and from the side.
#pragma once

#include "contours/contour_field.h"

#include <functional>
#include <string>
#include <vector>

namespace isoink::test {

struct SurfacePoint {
    vec3 p, n;  // mm in the field grid's frame; the true unit normal (outward)
};

struct AnalyticShape {
    std::string name;
    vec3 lo, hi;                              // its box
    std::function<bool(const vec3&)> inside;  // the truth
    // The contours of the plane z = w: closed polygons, holes as inner polygons.
    std::function<std::vector<std::vector<vec2>>(double)> section;
    std::vector<SurfacePoint> points;  // spread over the surface
};

AnalyticShape ellipsoid(vec3 centre, vec3 semi_axes);
// Lying in the axial plane: its sections are annuli (or nothing).
AnalyticShape torus(vec3 centre, double major, double minor);
// Two spheres of radius r whose centres lie ±e along x: one contour near z = 0, two further out.
// Points within `crease_mm` of the circle where the spheres meet are left out.
AnalyticShape merging_spheres(vec3 centre, double r, double e, double crease_mm);

struct FieldMeasures {
    double normal_mean_deg = 0, normal_p95_deg = 0;
    double distance_p95_mm = 0, distance_max_mm = 0;
    double iou_top = 0, iou_side = 0;  // silhouettes from +z and from +x
};

struct SampledField {
    ContourFieldGrid grid;
    vec3 origin;  // the grid's first sample, in the shape's frame
    std::vector<float> values;
    double at(const vec3& p) const;  // trilinear, clamped to the lattice
    // The gradient the raycaster shades with: the nodes' central differences, trilinear.
    vec3 gradient(const vec3& p) const;
};

// The shape contoured every `gap` mm (planes offset by `phase` × gap from the box's bottom) and
// reconstructed by `method` on a lattice of `spacing` mm.
SampledField reconstruct(const AnalyticShape& s, double gap, double phase, double spacing,
                         ContourInterpolation method);
FieldMeasures measure(const AnalyticShape& s, const SampledField& f);

}  // namespace isoink::test
