#include "lines/surface_scale.h"

#include "core/random.h"
#include "surface/cube_cases.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace isoink {

SurfaceScale surface_scale(const CellLines& cells, const Macrocells& blocks, double iso,
                           int samples, std::uint64_t seed) {
    SurfaceScale out;
    const Volume& volume = cells.volume();
    const ivec3 d = volume.dims();
    if (d.x < 2 || d.y < 2 || d.z < 2 || samples <= 0) return out;
    const std::vector<ivec3> active = blocks.spanning(iso);
    if (active.empty()) return out;
    std::uint64_t state = seed ^ 0x5CA1E5CA1Eull;
    std::vector<double> values;
    vec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    const CubeEdges& edges = cube_edges();
    const std::uint64_t tries = 64 * std::uint64_t(samples);
    for (std::uint64_t t = 0; t < tries && int(values.size()) < samples; ++t) {
        const ivec3 b = active[splitmix64(state) % active.size()];
        ivec3 c;
        for (int a = 0; a < 3; ++a) {
            const int lo = b[a] * Macrocells::block_cells;
            const int n = std::max(1, std::min(Macrocells::block_cells, d[a] - 1 - lo));
            c[a] = lo + int(splitmix64(state) % std::uint64_t(n));
        }
        if (!cells.crosses(c)) continue;
        // The cell's first crossed edge.
        for (int e = 0; e < 12; ++e) {
            const vec3 pa = vec3(c) + corner_pos(edges.a[e]), pb = vec3(c) + corner_pos(edges.b[e]);
            vec3 unused;
            const double fa = cells.f_at(pa, unused), fb = cells.f_at(pb, unused);
            if ((fa >= 0.0) == (fb >= 0.0)) continue;
            const vec3 p = pa + (fa / (fa - fb)) * (pb - pa);
            const vec3 w = volume.grid().index_to_world(p);
            out.points.push_back(w);
            lo = glm::min(lo, w);
            hi = glm::max(hi, w);
            vec3 g;
            mat3 h;
            cells.derivatives(p, g, h);
            const double len = glm::length(g);
            if (!(len > 0.0)) break;
            const vec3 n = g / len;
            const mat3 proj = mat3(1.0) - glm::outerProduct(n, n);
            const mat3 k = proj * h * proj / len;
            double f2 = 0.0;
            for (int i = 0; i < 3; ++i) f2 += glm::dot(k[i], k[i]);
            const double curvedness = std::sqrt(0.5 * f2);
            if (std::isfinite(curvedness)) values.push_back(curvedness);
            break;
        }
    }
    out.samples = int(values.size());
    if (!values.empty()) {
        const auto mid = values.begin() + std::ptrdiff_t(values.size() / 2);
        std::nth_element(values.begin(), mid, values.end());
        out.curvedness = *mid;
    }
    if (!(out.curvedness > 0.0)) {
        const double diag = hi.x >= lo.x ? glm::length(hi - lo) : 0.0;
        const double world = glm::length(volume.grid().world_bounds().extent());
        out.curvedness = 2.0 / (diag > 0.0 ? diag : std::max(world, 1e-9));
        out.fallback = true;
    }
    return out;
}

}  // namespace isoink
