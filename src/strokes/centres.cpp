#include "strokes/centres.h"

#include "core/error.h"

#include <cmath>
#include <unordered_map>

namespace isoink {
namespace {

struct CellKey {
    std::int64_t x, y, z;
    bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
    std::size_t operator()(const CellKey& k) const {
        return std::size_t(k.x * 73856093ll ^ k.y * 19349663ll ^ k.z * 83492791ll);
    }
};

}  // namespace

std::vector<vec3> triangle_centres(const TriangleMesh& mesh) {
    std::vector<vec3> out;
    out.reserve(mesh.triangle_count());
    for (std::size_t i = 0; i + 2 < mesh.vertices.size(); i += 3)
        out.push_back(
            (vec3(mesh.vertices[i]) + vec3(mesh.vertices[i + 1]) + vec3(mesh.vertices[i + 2])) /
            3.0);
    return out;
}

std::vector<vec3> select_centres(const std::vector<vec3>& candidates, double d_min,
                                 std::uint64_t seed) {
    if (!(d_min > 0.0) || !std::isfinite(d_min))
        throw InputError("stroke spacing must be a positive number of mm, found " +
                         std::to_string(d_min));
    // Fisher–Yates with the project's generator, so the order is the same everywhere.
    std::vector<std::uint32_t> order(candidates.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::uint32_t(i);
    std::uint64_t state = seed;
    for (std::size_t i = order.size(); i > 1; --i)
        std::swap(order[i - 1], order[splitmix64(state) % i]);
    std::unordered_map<CellKey, std::vector<std::uint32_t>, CellHash> grid;
    std::vector<vec3> accepted;
    const double d2 = d_min * d_min;
    for (std::uint32_t idx : order) {
        const vec3& p = candidates[idx];
        const CellKey k{std::int64_t(std::floor(p.x / d_min)),
                        std::int64_t(std::floor(p.y / d_min)),
                        std::int64_t(std::floor(p.z / d_min))};
        bool free = true;
        for (int dz = -1; dz <= 1 && free; ++dz)
            for (int dy = -1; dy <= 1 && free; ++dy)
                for (int dx = -1; dx <= 1 && free; ++dx) {
                    const auto it = grid.find(CellKey{k.x + dx, k.y + dy, k.z + dz});
                    if (it == grid.end()) continue;
                    for (std::uint32_t a : it->second)
                        if (glm::dot(accepted[a] - p, accepted[a] - p) < d2) {
                            free = false;
                            break;
                        }
                }
        if (!free) continue;
        grid[k].push_back(std::uint32_t(accepted.size()));
        accepted.push_back(p);
    }
    return accepted;
}

}  // namespace isoink
