#include "strokes/carry_centres.h"

#include "strokes/centres.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace isoink {

bool newton_onto_isosurface(const FieldProbe& probe, double isovalue, vec3& p, double max_shift_mm,
                            double gradient_floor, double tolerance_mm) {
    const Grid& grid = probe.volume().grid();
    const vec3 hi = vec3(grid.dims - 1);
    auto inside = [&](const vec3& q) {
        const vec3 i = grid.world_to_index(q);
        return i.x >= 0 && i.y >= 0 && i.z >= 0 && i.x <= hi.x && i.y <= hi.y && i.z <= hi.z;
    };
    vec3 q = p;
    for (int step = 0; step < 12; ++step) {
        const Derivatives d = probe.at_world(q);
        const double g2 = glm::dot(d.gradient, d.gradient);
        if (!(g2 > gradient_floor * gradient_floor) || !std::isfinite(d.value)) return false;
        const double off = d.value - isovalue;
        if (std::abs(off) < tolerance_mm * std::sqrt(g2)) {
            if (glm::length(q - p) > max_shift_mm) return false;
            p = q;
            return true;
        }
        q -= off / g2 * d.gradient;
        if (!inside(q) || glm::length(q - p) > 2.0 * max_shift_mm) return false;
    }
    return false;
}

std::vector<vec3> carry_centres(const std::vector<vec3>& previous, const FieldProbe& probe,
                                double isovalue, double gradient_floor,
                                const std::vector<vec3>& candidates, double d_min_mm,
                                std::uint64_t seed, CentreCarry* carry,
                                const std::vector<std::uint64_t>* previous_ids,
                                std::vector<std::uint64_t>* ids) {
    // A hundredth of the smallest voxel side: well inside any stroke's half-height.
    const vec3 s = probe.volume().grid().spacing;
    const double tolerance = 0.01 * std::min({s.x, s.y, s.z});
    std::vector<vec3> moved_all(previous);
    std::vector<std::uint8_t> ok(previous.size());
    tbb::parallel_for(std::size_t(0), previous.size(), [&](std::size_t i) {
        ok[i] = newton_onto_isosurface(probe, isovalue, moved_all[i], d_min_mm, gradient_floor,
                                       tolerance);
    });
    std::vector<vec3> moved, from;
    std::vector<std::uint64_t> moved_ids;
    std::uint64_t next_id = 0;
    for (std::size_t i = 0; i < previous.size(); ++i) {
        const std::uint64_t id = previous_ids ? (*previous_ids)[i] : i;
        next_id = std::max(next_id, id + 1);
        if (!ok[i]) continue;
        moved.push_back(moved_all[i]);
        from.push_back(previous[i]);
        moved_ids.push_back(id);
    }
    std::size_t kept = 0;
    std::vector<vec3> out = select_centres(candidates, d_min_mm, seed, moved, &kept);
    // The kept moved centres are a prefix of `out` and a subsequence of `moved`.
    double shift = 0.0;
    if (ids) ids->resize(out.size());
    for (std::size_t k = 0, j = 0; k < kept; ++k, ++j) {
        while (moved[j] != out[k]) ++j;
        shift += glm::length(out[k] - from[j]);
        if (ids) (*ids)[k] = moved_ids[j];
    }
    if (ids)
        for (std::size_t k = kept; k < out.size(); ++k) (*ids)[k] = next_id++;
    if (carry)
        *carry = CentreCarry{out.size(), kept, out.size() - kept, previous.size() - kept,
                             kept ? shift / double(kept) : 0.0};
    return out;
}

CentreCarry match_centres(const std::vector<vec3>& previous, const std::vector<vec3>& now,
                          double radius_mm) {
    CentreCarry c;
    c.count = now.size();
    if (!(radius_mm > 0.0)) return c;
    auto cell = [&](const vec3& p, int dx, int dy, int dz) {
        const auto k = [&](double x, int d) {
            return std::uint64_t(std::int64_t(std::floor(x / radius_mm)) + d + (1 << 20)) &
                   0x1fffff;
        };
        return k(p.x, dx) | k(p.y, dy) << 21 | k(p.z, dz) << 42;
    };
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
    for (std::size_t i = 0; i < previous.size(); ++i)
        grid[cell(previous[i], 0, 0, 0)].push_back(std::uint32_t(i));
    std::vector<std::uint8_t> used(previous.size(), 0);
    double shift = 0.0;
    for (const vec3& p : now) {
        double best = radius_mm * radius_mm;
        std::int64_t at = -1;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const auto it = grid.find(cell(p, dx, dy, dz));
                    if (it == grid.end()) continue;
                    for (std::uint32_t i : it->second) {
                        const vec3 d = previous[i] - p;
                        const double d2 = glm::dot(d, d);
                        if (!used[i] && d2 <= best) best = d2, at = i;
                    }
                }
        if (at < 0) continue;
        used[std::size_t(at)] = 1;
        ++c.persisted;
        shift += std::sqrt(best);
    }
    c.added = c.count - c.persisted;
    c.dropped = previous.size() - c.persisted;
    c.mean_shift_mm = c.persisted ? shift / double(c.persisted) : 0.0;
    return c;
}

}  // namespace isoink
