// Min/max of the samples over blocks of cells, so ray walks skip blocks whose value range
// excludes the isovalue. A block of B³ cells spans (B+1)³ samples (shared faces included).
#pragma once

#include "volume/volume.h"

#include <vector>

namespace isoink {

class Macrocells {
public:
    static constexpr int block_cells = 8;

    Macrocells() = default;
    explicit Macrocells(const Volume& volume);

    const ivec3& blocks() const { return blocks_; }
    // True when block b's range contains `iso` (min ≤ iso ≤ max).
    bool spans(const ivec3& b, double iso) const {
        const std::size_t n = index(b);
        return lo_[n] <= iso && iso <= hi_[n];
    }
    // World bounds of the lattice edges the isovalue crosses (searched in the blocks that span
    // it), so a camera can frame the surface itself; false when no edge is crossed.
    bool surface_bounds(const Volume& volume, double iso, Box& world) const;
    // The extent of the crossed lattice edges' ends projected on the directions u and v from
    // `origin` (world mm): where the surface shows in a view, to a cell, for a figure's
    // framing; false when no edge is crossed.
    bool surface_extent(const Volume& volume, double iso, const vec3& origin, const vec3& u,
                        const vec3& v, vec2& lo, vec2& hi) const;
    // Every block that spans `iso`, in x-fastest order.
    std::vector<ivec3> spanning(double iso) const;
    double lo(const ivec3& b) const { return lo_[index(b)]; }
    double hi(const ivec3& b) const { return hi_[index(b)]; }

private:
    std::size_t index(const ivec3& b) const {
        return std::size_t(b.x) +
               std::size_t(blocks_.x) * (std::size_t(b.y) + std::size_t(blocks_.y) * b.z);
    }
    ivec3 blocks_{0};
    std::vector<double> lo_, hi_;
};

}  // namespace isoink
