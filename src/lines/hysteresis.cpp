#include "lines/hysteresis.h"

#include <algorithm>
#include <cmath>

namespace isoink {
namespace {

const StrengthRule* rule_for(const Hysteresis& h, LineType t) {
    if (t == LineType::contour) return &h.contour;
    if (t == LineType::suggestive) return &h.suggestive;
    return nullptr;
}

float fade_of(double r, const StrengthRule& rule) {
    if (!(rule.high > rule.low)) return 1.0f;
    const double x = std::clamp((r - rule.low) / (rule.high - rule.low), 0.0, 1.0);
    return float(x * x * (3.0 - 2.0 * x));
}

// The points i … j (inclusive, indices modulo n) of a line as a new open polyline.
Polyline sub_line(const Polyline& l, std::size_t first, std::size_t count) {
    Polyline out;
    out.surface = l.surface;
    out.type = l.type;
    out.plane = l.plane;
    const std::size_t n = l.points.size();
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = (first + k) % n;
        out.points.push_back(l.points[i]);
        out.visible.push_back(l.visible.empty() ? true : bool(l.visible[i]));
        if (!l.radial.empty()) out.radial.push_back(l.radial[i]);
        out.strength.push_back(l.strength[i]);
    }
    return out;
}

}  // namespace

void relative_strength(std::vector<Polyline>& lines, double curvedness) {
    if (!(curvedness > 0.0) || !std::isfinite(curvedness)) return;
    for (Polyline& l : lines) {
        const double d = l.type == LineType::contour      ? curvedness
                         : l.type == LineType::suggestive ? curvedness * curvedness
                                                          : 1.0;
        for (float& s : l.strength) s = float(s / d);
    }
}

std::vector<Polyline> apply_hysteresis(std::vector<Polyline> lines, const Hysteresis& h,
                                       const Camera& camera, HysteresisCounters* counters) {
    HysteresisCounters c;
    std::vector<Polyline> out;
    out.reserve(lines.size());
    for (Polyline& l : lines) {
        const StrengthRule* rule = rule_for(h, l.type);
        const std::size_t n = l.points.size();
        if (!rule || l.strength.size() != n || n < 2) {
            out.push_back(std::move(l));
            continue;
        }
        const std::size_t pieces = l.closed ? n : n - 1;
        std::vector<double> strength(pieces), length(pieces);
        std::vector<vec2> screen(n);
        for (std::size_t i = 0; i < n; ++i) screen[i] = camera.project(l.points[i]);
        std::size_t start = 0;  // a loop is scanned from just after a weak piece
        bool any_weak = false;
        for (std::size_t k = 0; k < pieces; ++k) {
            const std::size_t j = (k + 1) % n;
            strength[k] = 0.5 * (double(l.strength[k]) + double(l.strength[j]));
            length[k] = glm::length(screen[j] - screen[k]);
            if (!(strength[k] >= rule->low)) {
                if (!any_weak) start = (k + 1) % pieces;
                any_weak = true;
            }
        }
        if (!l.closed) start = 0;
        // Scan the pieces from `start`, collecting runs of candidates.
        std::size_t k = 0;
        while (k < pieces) {
            const std::size_t p0 = (start + k) % pieces;
            if (!(strength[p0] >= rule->low)) {
                ++k;
                continue;
            }
            std::size_t count = 0;
            double stretch = 0.0, longest = 0.0;
            while (k + count < pieces && strength[(start + k + count) % pieces] >= rule->low) {
                const std::size_t p = (start + k + count) % pieces;
                stretch = strength[p] >= rule->high ? stretch + length[p] : 0.0;
                longest = std::max(longest, stretch);
                ++count;
            }
            ++c.runs;
            if (longest >= h.length_px) {
                ++c.runs_kept;
                Polyline r = sub_line(l, p0, count + 1);
                // A loop whose every piece passes stays a loop.
                if (l.closed && count == pieces) {
                    r = sub_line(l, 0, n);
                    r.closed = true;
                }
                r.fade.resize(r.points.size());
                for (std::size_t i = 0; i < r.points.size(); ++i)
                    r.fade[i] = h.fade ? fade_of(r.strength[i], *rule) : 1.0f;
                out.push_back(std::move(r));
            }
            k += count;
        }
    }
    if (counters) *counters = c;
    return out;
}

}  // namespace isoink
