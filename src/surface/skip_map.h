// What a ray walk needs to cross the empty space of one isovalue quickly, built from the
// macrocells when a tracer is made: each macrocell's chessboard distance (in macrocells) to the
// nearest one that spans the isovalue, so a ray leaves a whole cube of empty macrocells in one
// step; and, inside each spanning macrocell, one bit per cell telling whether its 8 corners lie
// on both sides of the isovalue (only those cells can hold a crossing) and, for the others,
// which side they lie on (the sign a walk carries across them); for the walk in SIMD lanes, how
// large a cube of such cells lies around each, to be crossed in one step.
#pragma once

#include "volume/macrocells.h"
#include "volume/volume.h"

#include <cstdint>
#include <vector>

namespace isoink {

class SkipMap {
public:
    static constexpr int B = Macrocells::block_cells;
    static_assert(B == 8, "a cell mask is 8 words of 64 bits");

    SkipMap() = default;
    // Corner signs are those of double(sample) − isovalue ≥ 0, exactly as the cell roots test
    // them, so the walk's answers do not change when it reads the map instead of the corners.
    SkipMap(const Volume& volume, const Macrocells& blocks, double isovalue);

    // 0 for a macrocell spanning the isovalue; else the chessboard distance to the nearest one
    // (capped at 255; 255 too when none spans).
    int distance(const ivec3& b) const { return distance_[index(b)]; }
    // The cells of a spanning macrocell: for the cell at local coordinates l ∈ [0, 8)³, whether
    // its corners lie on both sides of the isovalue; else whether all are at or above it.
    struct CellMask {
        std::uint64_t mixed_bits[B], positive_bits[B];  // word: local z; bit: x + 8 y
        bool mixed(const ivec3& l) const { return (mixed_bits[l.z] >> (l.x + B * l.y)) & 1u; }
        bool positive(const ivec3& l) const { return (positive_bits[l.z] >> (l.x + B * l.y)) & 1u; }
    };
    // The mask of macrocell b, or null when b does not span the isovalue.
    const CellMask* cell_mask(const ivec3& b) const {
        const std::int32_t m = mask_of_[index(b)];
        return m < 0 ? nullptr : &masks_[std::size_t(m)];
    }
    std::size_t spanning_blocks() const { return masks_.size(); }
    // Every mask again, for lookups gathered in SIMD lanes, with how far a walk may leap: four
    // bits per cell in one word. Mask m is 4 B words from 4 B m; the cell at local (x, y, z) is in
    // word 4 B m + 4 z + y / 2, from bit 4 (8 (y mod 2) + x): whether its corners are mixed,
    // whether all are at or above the isovalue, then (2 bits) the largest r ≤ 3 such that the
    // cube of cells [l − r, l + r] (within the macrocell) holds no mixed cell, 0 for a mixed
    // cell. Such a cube's cells all lie on one side (neighbours share four corners). Null when
    // no macrocell spans the isovalue.
    const std::uint64_t* lane_mask_words() const {
        return lane_masks_.empty() ? nullptr : lane_masks_.data();
    }
    // The index m of macrocell b's mask (as mask_words counts them), or −1.
    int mask_index(const ivec3& b) const { return mask_of_[index(b)]; }
    // One word per macrocell (x fastest), for lookups gathered in SIMD lanes: bits 0–7 its
    // distance, bit 8 whether its samples all lie above the isovalue (min > isovalue: the side a
    // walk carries across it when it does not span), bits 32–63 its mask index (0 when none).
    const std::uint64_t* block_words() const { return block_words_.data(); }
    std::size_t bytes() const {
        return distance_.size() + mask_of_.size() * sizeof(std::int32_t) +
               masks_.size() * sizeof(CellMask) +
               (block_words_.size() + lane_masks_.size()) * sizeof(std::uint64_t);
    }

private:
    std::size_t index(const ivec3& b) const {
        return std::size_t(b.x) +
               std::size_t(blocks_.x) * (std::size_t(b.y) + std::size_t(blocks_.y) * b.z);
    }
    ivec3 blocks_{0};
    std::vector<std::uint8_t> distance_;
    std::vector<std::int32_t> mask_of_;  // per macrocell: its mask, or −1
    std::vector<CellMask> masks_;
    std::vector<std::uint64_t> block_words_;
    std::vector<std::uint64_t> lane_masks_;
};

// The chessboard distance of every cell of a grid (x fastest) to the nearest `true` one (0 on
// them), capped at 255: two raster passes over the 26 neighbours, exact for this metric.
std::vector<std::uint8_t> chessboard_distance(const std::vector<bool>& on, const ivec3& dims);

}  // namespace isoink
