// The spot texture (Interrante et al.'s comparison): Gaussian opacity around the same
// Poisson-spaced centres the strokes use, looked up in a hash grid of cell 3σ.
#pragma once

#include "core/math.h"

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace isoink {

// Gaussian spots: opacity exp(−d²/2σ²) around each centre, cut off at 3σ.
class SpotGrid {
public:
    SpotGrid(std::vector<vec3> centres, double sigma_mm);
    // The largest spot opacity at p (world mm). Thread-safe.
    double coverage(const vec3& p) const;
    std::size_t size() const { return centres_.size(); }

private:
    std::int64_t key(const ivec3& c) const;
    std::vector<vec3> centres_;
    double sigma_, cell_;
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid_;
};

}  // namespace isoink
