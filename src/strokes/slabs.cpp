#include "strokes/slabs.h"

#include "strokes/centres.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace isoink {

Box Slabs::bounds(std::size_t i) const {
    // Half extent of an oriented box along world axis a: Σ |axis_k[a]| · half_k.
    const vec3 e = glm::abs(axis_l[i]) * half[i].x + glm::abs(axis_w[i]) * half[i].y +
                   glm::abs(axis_h[i]) * half[i].z;
    return Box{centre[i] - e, centre[i] + e};
}

void Slabs::add(const vec3& c, const vec3& l, const vec3& w, const vec3& h, const vec3& extent) {
    centre.push_back(c);
    axis_l.push_back(l);
    axis_w.push_back(w);
    axis_h.push_back(h);
    half.push_back(extent);
}

double robust_kmax(const std::vector<Curvature>& curvatures, double percentile) {
    std::vector<double> k;
    for (const Curvature& c : curvatures)
        if (c.valid) k.push_back(std::abs(c.k1));
    if (k.empty()) return 0.0;
    const std::size_t idx =
        std::min(k.size() - 1, std::size_t(std::llround(percentile / 100.0 * (k.size() - 1))));
    std::nth_element(k.begin(), k.begin() + idx, k.end());
    return k[idx];
}

Slabs curvature_slabs(const std::vector<vec3>& centres, const std::vector<Curvature>& curvatures,
                      const StrokeStyle& style, SlabStats* stats) {
    Slabs s;
    SlabStats st;
    // Curvatures below 1 / (the surface's bounding-box diagonal) are flat for this surface: a
    // sphere that fits in the box curves more. The floor keeps a plane's rounding noise from
    // becoming its own k_max and drawing full-length strokes.
    Box box{vec3(1e300), vec3(-1e300)};
    for (const vec3& p : centres) {
        box.lo = glm::min(box.lo, p);
        box.hi = glm::max(box.hi, p);
    }
    const double k_floor = centres.empty() ? 0.0 : 1.0 / std::max(glm::length(box.extent()), 1e-9);
    st.k_max = std::max(robust_kmax(curvatures, style.kmax_percentile), k_floor);
    const double l0 = 0.5 * style.length_mm, w = 0.5 * style.width_mm;
    double total = 0.0;
    for (std::size_t i = 0; i < centres.size(); ++i) {
        const Curvature& c = curvatures[i];
        if (!c.valid) {
            ++st.skipped_invalid;
            continue;
        }
        st.umbilic += c.umbilic;
        // Strokes longer than l0 where |k1| exceeds the robust maximum are capped at l0.
        const double ratio = st.k_max > 0.0 ? std::min(1.0, std::abs(c.k1) / st.k_max) : 0.0;
        const double l = l0 * ratio;
        const double h = 0.5 * std::abs(c.k1) * l * l + style.height_margin_mm;
        s.add(centres[i], c.e1, c.e2, c.normal, vec3(l, w, h));
        total += 2.0 * l;
    }
    st.mean_length_mm = s.size() ? total / s.size() : 0.0;
    if (stats) *stats = st;
    return s;
}

Slabs random_slabs(const std::vector<vec3>& centres, const std::vector<vec3>& normals,
                   const StrokeStyle& style, std::uint64_t seed,
                   const std::vector<std::uint64_t>* ids) {
    Slabs s;
    const std::uint64_t base = seed ^ 0x5EED5EEDull;
    const double l = 0.25 * style.length_mm, w = 0.5 * style.width_mm;
    // With no curvature to hand, the half-height allows a radius of curvature down to 2l.
    const double h = 0.25 * l + style.height_margin_mm;
    for (std::size_t i = 0; i < centres.size(); ++i) {
        // The id-th value of the generator started at `base` (splitmix64 is a counter).
        const std::uint64_t id = ids ? (*ids)[i] : i;
        const double angle =
            2.0 * std::numbers::pi * unit_double(hash64(base + id * 0x9E3779B97F4A7C15ull));
        if (!(glm::length(normals[i]) > 0.5)) continue;
        vec3 u, v;
        tangent_basis(normals[i], u, v);
        const vec3 d = std::cos(angle) * u + std::sin(angle) * v;
        s.add(centres[i], d, glm::cross(normals[i], d), normals[i], vec3(l, w, h));
    }
    return s;
}

}  // namespace isoink
