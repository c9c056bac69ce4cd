#include "contours/planar_contours.h"

#include <cmath>

namespace isoink {
namespace {

bool inside(const std::vector<vec2>& polygon, const vec2& q) {
    bool in = false;
    for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
        const vec2 u = polygon[j], v = polygon[i];
        if ((v.y > q.y) != (u.y > q.y) && q.x < (u.x - v.x) * (q.y - v.y) / (u.y - v.y) + v.x)
            in = !in;
    }
    return in;
}

}  // namespace

double enclosed_area(const ContourPlane& plane) {
    double total = 0.0;
    for (const auto& p : plane.polygons) {
        if (p.size() < 3) continue;
        double twice = 0.0;
        for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
            twice += p[j].x * p[i].y - p[i].x * p[j].y;
        int depth = 0;
        for (const auto& o : plane.polygons)
            if (&o != &p && o.size() >= 3) depth += inside(o, p[0]);
        total += (depth % 2 ? -0.5 : 0.5) * std::abs(twice);
    }
    return total;
}

}  // namespace isoink
