#include "strokes/centres.h"

#include "core/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>

namespace isoink {
namespace {

constexpr int cell_bits = 21;  // per axis: a surface 2²¹ spacings across

// The cells of side d_min that hold candidates, each with the (at most 8) accepted centres in it
// — points d_min apart fit at most 8 in a cube of side d_min — and its 27 neighbours.
struct CellGrid {
    std::vector<std::uint32_t> cell_of;               // per candidate
    std::vector<std::array<std::int32_t, 27>> near;   // per cell: neighbour cells, −1 for none
    std::vector<std::array<std::uint32_t, 8>> slots;  // per cell: accepted centres
    std::vector<std::uint8_t> count;

    CellGrid(const std::vector<vec3>& p, double d_min) : cell_of(p.size()) {
        const std::size_t n = p.size();
        auto cell = [d_min](double x) { return std::int64_t(std::floor(x / d_min)); };
        // The cells' bounds, from the points' (floor is monotonic).
        using Bounds = std::pair<vec3, vec3>;
        const Bounds b = tbb::parallel_reduce(
            tbb::blocked_range<std::size_t>(0, n), Bounds{vec3(1e300), vec3(-1e300)},
            [&](const tbb::blocked_range<std::size_t>& r, Bounds acc) {
                for (std::size_t i = r.begin(); i < r.end(); ++i) {
                    acc.first = glm::min(acc.first, p[i]);
                    acc.second = glm::max(acc.second, p[i]);
                }
                return acc;
            },
            [](const Bounds& x, const Bounds& y) {
                return Bounds{glm::min(x.first, y.first), glm::max(x.second, y.second)};
            });
        std::array<std::int64_t, 3> lo{0, 0, 0};
        for (int a = 0; a < 3 && n; ++a) {
            lo[a] = cell(b.first[a]);
            if (cell(b.second[a]) - lo[a] + 3 >= (std::int64_t(1) << cell_bits))
                throw InputError("stroke spacing " + std::to_string(d_min) +
                                 " mm: the surface spans more than 2^21 spacings; expected a "
                                 "larger spacing");
        }
        // Keys with a margin of one cell, so every neighbour's key is valid too.
        auto key = [&](const vec3& q) {
            return std::uint64_t(cell(q.x) - lo[0] + 1) |
                   std::uint64_t(cell(q.y) - lo[1] + 1) << cell_bits |
                   std::uint64_t(cell(q.z) - lo[2] + 1) << (2 * cell_bits);
        };
        std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(n);
        tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
            sorted[i] = {key(p[i]), std::uint32_t(i)};
        });
        tbb::parallel_sort(sorted.begin(), sorted.end());
        std::vector<std::uint64_t> keys;  // the occupied cells, ascending
        for (std::size_t i = 0; i < n; ++i) {
            if (i == 0 || sorted[i].first != sorted[i - 1].first) keys.push_back(sorted[i].first);
            cell_of[sorted[i].second] = std::uint32_t(keys.size() - 1);
        }
        near.resize(keys.size());
        slots.resize(keys.size());
        count.assign(keys.size(), 0);
        const std::uint64_t mask = (std::uint64_t(1) << cell_bits) - 1;
        tbb::parallel_for(std::size_t(0), keys.size(), [&](std::size_t k) {
            const std::int64_t x = std::int64_t(keys[k] & mask),
                               y = std::int64_t(keys[k] >> cell_bits & mask),
                               z = std::int64_t(keys[k] >> (2 * cell_bits));
            // Its own cell first, then faces, edges and corners: a candidate is most often
            // excluded by a centre in its own cell.
            int m = 0;
            for (int ring = 0; ring <= 3; ++ring)
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            if (std::abs(dx) + std::abs(dy) + std::abs(dz) != ring) continue;
                            const std::uint64_t q = std::uint64_t(x + dx) |
                                                    std::uint64_t(y + dy) << cell_bits |
                                                    std::uint64_t(z + dz) << (2 * cell_bits);
                            const auto it = std::lower_bound(keys.begin(), keys.end(), q);
                            near[k][std::size_t(m++)] =
                                it != keys.end() && *it == q ? std::int32_t(it - keys.begin()) : -1;
                        }
        });
    }

    // Whether an accepted centre lies closer than d_min to p (in p's cell's neighbourhood).
    bool taken(std::uint32_t cell, const vec3& p, double d2,
               const std::vector<vec3>& accepted) const {
        for (std::int32_t k : near[cell]) {
            if (k < 0) continue;
            for (int s = 0; s < count[std::size_t(k)]; ++s) {
                const vec3 d = accepted[slots[std::size_t(k)][std::size_t(s)]] - p;
                if (glm::dot(d, d) < d2) return true;
            }
        }
        return false;
    }
};

}  // namespace

std::vector<vec3> triangle_centres(const TriangleMesh& mesh) {
    std::vector<vec3> out(mesh.vertices.size() / 3);
    tbb::parallel_for(std::size_t(0), out.size(), [&](std::size_t t) {
        const std::size_t i = 3 * t;
        out[t] =
            (vec3(mesh.vertices[i]) + vec3(mesh.vertices[i + 1]) + vec3(mesh.vertices[i + 2])) /
            3.0;
    });
    return out;
}

std::vector<vec3> select_centres(const std::vector<vec3>& candidates, double d_min,
                                 std::uint64_t seed, const std::vector<vec3>& first,
                                 std::size_t* first_kept, const CancelToken* cancel) {
    if (!(d_min > 0.0) || !std::isfinite(d_min))
        throw InputError("stroke spacing must be a positive number of mm, found " +
                         std::to_string(d_min));
    // Fisher–Yates with the project's generator, so the order is the same everywhere; `first`
    // goes before the shuffled candidates, unshuffled.
    const std::size_t nf = first.size(), n = nf + candidates.size();
    std::vector<std::uint32_t> order(candidates.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::uint32_t(i);
    std::uint64_t state = seed;
    for (std::size_t i = order.size(); i > 1; --i)
        std::swap(order[i - 1], order[splitmix64(state) % i]);
    // The points in the order they are tried (the grid is over all of them).
    std::vector<vec3> point(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        point[i] = i < nf ? first[i] : candidates[order[i - nf]];
    });
    CellGrid grid(point, d_min);
    std::vector<vec3> accepted;
    const double d2 = d_min * d_min;
    // The greedy pass in that order, in blocks: first, in parallel, every point of the block
    // that an earlier block's centre already excludes is dropped (the grid is only read); then
    // the rest are taken in order, each against every centre accepted so far. A point is
    // accepted exactly when the serial pass would accept it, so the set is the serial one at any
    // thread count.
    const std::vector<std::uint32_t>& cell_at = grid.cell_of;
    std::size_t kept_of_first = 0;
    const std::size_t block = std::clamp<std::size_t>(n / 64, 1024, 1 << 16);
    std::vector<std::uint8_t> excluded(block);
    for (std::size_t b0 = 0; b0 < n; b0 += block) {
        check_cancel(cancel);
        const std::size_t b1 = std::min(n, b0 + block);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(b0, b1, 256),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i < r.end(); ++i)
                                  excluded[i - b0] = grid.taken(cell_at[i], point[i], d2, accepted);
                          });
        for (std::size_t i = b0; i < b1; ++i) {
            if (excluded[i - b0] || grid.taken(cell_at[i], point[i], d2, accepted)) continue;
            const std::uint32_t cell = cell_at[i];
            ISOINK_CHECK(grid.count[cell] < 8);
            grid.slots[cell][grid.count[cell]++] = std::uint32_t(accepted.size());
            accepted.push_back(point[i]);
            kept_of_first += i < nf;
        }
    }
    if (first_kept) *first_kept = kept_of_first;
    return accepted;
}

}  // namespace isoink
