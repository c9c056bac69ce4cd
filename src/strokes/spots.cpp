#include "strokes/spots.h"

#include <algorithm>
#include <cmath>

namespace isoink {

SpotGrid::SpotGrid(std::vector<vec3> centres, double sigma_mm)
    : centres_(std::move(centres)), sigma_(sigma_mm), cell_(3.0 * sigma_mm) {
    for (std::size_t i = 0; i < centres_.size(); ++i)
        grid_[key(ivec3(glm::floor(centres_[i] / cell_)))].push_back(std::uint32_t(i));
}

std::int64_t SpotGrid::key(const ivec3& c) const {
    return (std::int64_t(c.x) & 0x1FFFFF) | ((std::int64_t(c.y) & 0x1FFFFF) << 21) |
           ((std::int64_t(c.z) & 0x1FFFFF) << 42);
}

double SpotGrid::coverage(const vec3& p) const {
    const ivec3 c(glm::floor(p / cell_));
    double best = 0.0;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const auto it = grid_.find(key(c + ivec3(dx, dy, dz)));
                if (it == grid_.end()) continue;
                for (std::uint32_t i : it->second) {
                    const double d2 = glm::dot(p - centres_[i], p - centres_[i]);
                    if (d2 < cell_ * cell_)
                        best = std::max(best, std::exp(-0.5 * d2 / (sigma_ * sigma_)));
                }
            }
    return best;
}

}  // namespace isoink
