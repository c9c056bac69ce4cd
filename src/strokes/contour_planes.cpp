#include "strokes/contour_planes.h"

#include <cmath>

namespace isoink {

double ContourPlanes::coverage(const vec3& p) const {
    for (int a = 0; a < 3; ++a) {
        if (!axis[a]) continue;
        const double s = p[a] / spacing_mm;
        if (std::abs(s - std::round(s)) * spacing_mm <= 0.5 * width_mm) return 1.0;
    }
    return 0.0;
}

}  // namespace isoink
