// The contour-line texture (Interrante et al.'s comparison): the surface cut by evenly spaced
// planes normal to chosen world axes. Analytic: no mesh, no centres, no BVH.
#pragma once

#include "core/math.h"

namespace isoink {

struct ContourPlanes {
    bool axis[3] = {true, true, true};  // planes normal to x, y, z
    double spacing_mm = 5.0;
    double width_mm = 0.6;
    // 1 where p (world mm) lies within width/2 of a plane, else 0.
    double coverage(const vec3& p) const;
};

}  // namespace isoink
