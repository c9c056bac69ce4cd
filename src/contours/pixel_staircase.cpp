#include "contours/pixel_staircase.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

namespace isoink {
namespace {

// Whether b lies inside the straight run a → b → c (one direction, no turn).
bool straight(const vec2& a, const vec2& b, const vec2& c) {
    const vec2 u = b - a, v = c - b;
    const double lu = glm::length(u), lv = glm::length(v);
    return lu > 0.0 && lv > 0.0 && std::abs(u.x * v.y - u.y * v.x) <= 1e-9 * lu * lv &&
           glm::dot(u, v) > 0.0;
}

// The polygon without repeated points and without vertices inside a straight run, in one pass
// (a stack), then closed up where its end meets its beginning.
std::vector<vec2> joined(const std::vector<vec2>& polygon) {
    std::vector<vec2> q;
    for (const vec2& p : polygon) {
        if (!q.empty() && glm::length(p - q.back()) < 1e-9) continue;
        while (q.size() >= 2 && straight(q[q.size() - 2], q.back(), p)) q.pop_back();
        q.push_back(p);
    }
    std::size_t first = 0;
    for (bool changed = true; changed && q.size() - first >= 3;) {
        changed = false;
        if (glm::length(q.back() - q[first]) < 1e-9 ||
            straight(q[q.size() - 2], q.back(), q[first])) {
            q.pop_back();
            changed = true;
        } else if (straight(q.back(), q[first], q[first + 1])) {
            ++first;
            changed = true;
        }
    }
    return std::vector<vec2>(q.begin() + std::ptrdiff_t(first), q.end());
}

// A polygon that touches itself (a keyhole's cut runs along one edge twice) is left as drawn:
// its midpoints would open the cut into a wedge.
bool touches_itself(const std::vector<vec2>& q) {
    std::set<std::pair<long long, long long>> seen;
    for (const vec2& p : q)
        if (!seen.insert({std::llround(p.x * 1e4), std::llround(p.y * 1e4)}).second) return true;
    return false;
}

// Positive for a counter-clockwise polygon.
double signed_area(const std::vector<vec2>& q) {
    double a = 0.0;
    for (std::size_t i = 0, j = q.size() - 1; i < q.size(); j = i++)
        a += q[j].x * q[i].y - q[i].x * q[j].y;
    return 0.5 * a;
}

}  // namespace

bool is_pixel_staircase(const std::vector<vec2>& polygon) {
    const std::vector<vec2> q = joined(polygon);
    const std::size_t n = q.size();
    if (n < 12 || touches_itself(q)) return false;
    // Directions modulo 45°, as angles ×8 on the circle: the lattice's axes and diagonals are
    // one point there.
    std::vector<double> length(n), folded(n);
    vec2 mean(0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const vec2 e = q[(i + 1) % n] - q[i];
        length[i] = glm::length(e);
        folded[i] = 8.0 * std::atan2(e.y, e.x);
        mean += vec2(std::cos(folded[i]), std::sin(folded[i]));
    }
    if (glm::length(mean) < 1e-9) return false;
    const double reference = std::atan2(mean.y, mean.x);
    const double tolerance = 8.0 * 0.5 * M_PI / 180.0;
    std::size_t aligned = 0;
    for (double f : folded)
        aligned += std::abs(std::remainder(f - reference, 2.0 * M_PI)) <= tolerance;
    if (double(aligned) < 0.95 * double(n)) return false;
    const double pixel = *std::min_element(length.begin(), length.end());
    const auto shortest =
        std::count_if(length.begin(), length.end(), [&](double l) { return l <= 1.02 * pixel; });
    if (double(shortest) < 0.25 * double(n)) return false;
    // Edges a few steps long on average (which also bounds the smoothed polygon's points).
    double perimeter = 0.0;
    for (double l : length) perimeter += l;
    if (perimeter > 8.0 * pixel * double(n)) return false;
    return pixel < 0.25 * 2.0 * std::sqrt(std::abs(signed_area(q)) / M_PI);
}

std::vector<vec2> smoothed_staircase(const std::vector<vec2>& polygon) {
    const std::vector<vec2> q = joined(polygon);
    const std::size_t n = q.size();
    if (n < 3) return polygon;
    // The step: the shortest edge along an axis (a pixel, or what a cut corner leaves of it).
    double step = 1e300;
    for (std::size_t i = 0; i < n; ++i) {
        const vec2 e = q[(i + 1) % n] - q[i];
        if (std::min(std::abs(e.x), std::abs(e.y)) <= 1e-3 * glm::length(e))
            step = std::min(step, glm::length(e));
    }
    if (!(step < 1e300)) return polygon;
    // The midpoints, and the corners where two edges of three steps or more meet: a traced
    // smooth curve runs one step at a time in one direction or the other, so such a corner is
    // the contour's own (a cut corner's middle is near its corner already). Then resampled
    // every quarter step along their polygon.
    const auto length_of = [&](std::size_t i) { return glm::length(q[(i + 1) % n] - q[i % n]); };
    std::vector<vec2> mid;
    for (std::size_t i = 0; i < n; ++i) {
        mid.push_back(0.5 * (q[i] + q[(i + 1) % n]));
        if (length_of(i) >= 3.0 * step && length_of(i + 1) >= 3.0 * step)
            mid.push_back(q[(i + 1) % n]);
    }
    const std::size_t nm = mid.size();
    double perimeter = 0.0;
    for (std::size_t i = 0; i < nm; ++i) perimeter += glm::length(mid[(i + 1) % nm] - mid[i]);
    const std::size_t m = std::max<std::size_t>(8, std::size_t(std::ceil(4.0 * perimeter / step)));
    const double h = perimeter / double(m);
    std::vector<vec2> even(m);
    {
        std::size_t e = 0;
        double along = 0.0;  // where edge e begins
        for (std::size_t k = 0; k < m; ++k) {
            const double s = double(k) * h;
            double len = glm::length(mid[(e + 1) % nm] - mid[e]);
            while (along + len < s && e + 1 < nm) {
                along += len;
                ++e;
                len = glm::length(mid[(e + 1) % nm] - mid[e]);
            }
            even[k] = len > 0.0 ? glm::mix(mid[e], mid[(e + 1) % nm],
                                           std::clamp((s - along) / len, 0.0, 1.0))
                                : mid[e];
        }
    }
    // What is left of the steps, smoothed along the contour: a Gaussian of one step (σ), which
    // rounds a true corner by about as much and leaves a straight edge straight.
    const int reach = 12;  // 3σ in quarter steps
    std::vector<double> weight(std::size_t(2 * reach + 1));
    double total = 0.0;
    for (int d = -reach; d <= reach; ++d)
        total += weight[std::size_t(d + reach)] = std::exp(-0.5 * (d / 4.0) * (d / 4.0));
    std::vector<vec2> smooth(m, vec2(0.0));
    const long long count = (long long)m;
    for (long long k = 0; k < count; ++k)
        for (int d = -reach; d <= reach; ++d)
            smooth[std::size_t(k)] += weight[std::size_t(d + reach)] / total *
                                      even[std::size_t(((k + d) % count + count) % count)];
    // One point a step apart is enough (the chord of a 10 mm radius leaves 0.04 mm).
    std::vector<vec2> out;
    for (std::size_t k = 0; k < m; k += 4) out.push_back(smooth[k]);
    // It keeps the traced polygon's area, each vertex moved along its normal by the difference
    // over the perimeter: the area a planning system reports for it, and on average the
    // anatomy's, as each pixel counts whole or not.
    const std::size_t o = out.size();
    const double traced = signed_area(polygon), now = signed_area(out);
    double length = 0.0;
    for (std::size_t i = 0; i < o; ++i) length += glm::length(out[(i + 1) % o] - out[i]);
    if (length > 0.0 && traced * now > 0.0) {
        const double offset = (std::abs(traced) - std::abs(now)) / length;
        const double outward = now > 0.0 ? 1.0 : -1.0;  // counter-clockwise: right of each edge
        std::vector<vec2> moved(o);
        for (std::size_t i = 0; i < o; ++i) {
            const vec2 t = out[(i + 1) % o] - out[(i + o - 1) % o];
            const double len = glm::length(t);
            moved[i] = len > 0.0 ? out[i] + outward * offset * vec2(t.y, -t.x) / len : out[i];
        }
        out.swap(moved);
    }
    return out;
}

int smooth_pixel_staircases(ContourPlane& plane) {
    int smoothed = 0;
    for (std::vector<vec2>& p : plane.polygons)
        if (is_pixel_staircase(p)) {
            p = smoothed_staircase(p);
            ++smoothed;
        }
    return smoothed;
}

}  // namespace isoink
