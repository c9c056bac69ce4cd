#include "strokes/hatch.h"

#include <algorithm>
#include <cmath>

namespace isoink {

Slabs hatch_slabs(const std::vector<vec3>& centres, const std::vector<Curvature>& curvatures,
                  const StrokeStyle& style, double ratio, SlabStats* stats) {
    SlabStats st;
    Slabs s = curvature_slabs(centres, curvatures, style, &st);
    const std::size_t first = s.size();
    double total = st.mean_length_mm * double(first);
    const double l0 = 0.5 * style.length_mm, w = 0.5 * style.width_mm;
    for (std::size_t i = 0; i < centres.size(); ++i) {
        const Curvature& c = curvatures[i];
        const double k2 = std::abs(c.k2);
        // Umbilics always cross: their e1 is arbitrary, the break the second stroke hides.
        if (!c.valid || !(k2 > 0.0) || (k2 < ratio * std::abs(c.k1) && !c.umbilic)) continue;
        const double l = l0 * (st.k_max > 0.0 ? std::min(1.0, k2 / st.k_max) : 0.0);
        const double h = 0.5 * k2 * l * l + style.height_margin_mm;
        s.add(centres[i], c.e2, c.e1, c.normal, vec3(l, w, h));
        total += 2.0 * l;
    }
    st.mean_length_mm = s.size() ? total / double(s.size()) : 0.0;
    if (stats) *stats = st;
    return s;
}

}  // namespace isoink
