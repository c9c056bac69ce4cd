#include "lines/style.h"

#include <algorithm>
#include <cmath>

namespace isoink {

bool LineStyle::uses_interior() const {
    for (const StyleRule& r : rules)
        if (r.interior) return true;
    return false;
}

bool LineStyle::uses_visibility() const {
    if (!(visible == hidden)) return true;
    for (const StyleRule& r : rules)
        if (r.visible) return true;
    return false;
}

bool rule_matches(const StyleRule& r, const StylePiece& p, const LineStyle& style) {
    const Polyline& l = *p.line;
    if (r.type && *r.type != l.type) return false;
    if (r.surface && *r.surface != l.surface) return false;
    if (r.visible && *r.visible != p.visible()) return false;
    if (r.plane && (l.type != LineType::plane || *r.plane != l.plane)) return false;
    if (r.interior) {
        const bool interior = l.type == LineType::contour && !l.radial.empty() &&
                              l.radial[p.i] < 0 && l.radial[p.j] < 0;
        if (*r.interior != interior) return false;
    }
    if (r.side_plane) {
        if (*r.side_plane < 0 || std::size_t(*r.side_plane) >= style.planes.size()) return false;
        const auto& [n, offset] = style.planes[std::size_t(*r.side_plane)];
        const double d = glm::dot(0.5 * (l.points[p.i] + l.points[p.j]), n) - offset;
        if ((d >= 0.0) != r.side_positive) return false;
    }
    if (r.shorter_than_px && !(p.length_px < *r.shorter_than_px)) return false;
    return true;
}

double screen_length(const Polyline& l, const Camera& camera) {
    double len = 0.0;
    for (std::size_t i = 1; i < l.points.size(); ++i)
        len += glm::length(camera.project(l.points[i]) - camera.project(l.points[i - 1]));
    return len;
}

LineStroke stroke_for(const StylePiece& p, const LineStyle& style) {
    LineStroke s = p.visible() ? style.visible : style.hidden;
    for (const StyleRule& r : style.rules) {
        if (!rule_matches(r, p, style)) continue;
        if (r.omit) s.omit = *r.omit;
        if (r.width_px) s.width_px = *r.width_px;
        if (r.color) s.color = *r.color;
        if (r.dash_px) s.dash_px = *r.dash_px;
    }
    const Polyline& l = *p.line;
    if (!l.fade.empty()) {
        const double f = 0.5 * (double(l.fade[p.i]) + double(l.fade[p.j]));
        s.opacity = std::clamp(std::ceil(8.0 * f) / 8.0, 0.125, 1.0);
    }
    return s;
}

}  // namespace isoink
