// A structure's closed planar contours as the field reconstruction reads them: each plane's
// polygons in 2-D coordinates of the field's grid (u along its first axis, v along its second,
// both in mm from its origin) and the plane's position w along the third axis. Holes are
// contours nested inside others (even–odd).
#pragma once

#include "core/math.h"

#include <vector>

namespace isoink {

struct ContourPlane {
    double w = 0.0;  // mm from the grid's origin along its third axis
    std::vector<std::vector<vec2>> polygons;
};

// The area the plane's polygons enclose by the even–odd rule (mm²): each polygon's area with
// the sign (−1)^(the number of other polygons around it).
double enclosed_area(const ContourPlane& plane);

}  // namespace isoink
