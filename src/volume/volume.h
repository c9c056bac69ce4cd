// A scalar volume on a regular grid: samples in their native type, placed in world space (mm) by
// origin + direction · (spacing ⊙ index). Voxel (i, j, k) holds sample φ(i, j, k); i is fastest.
#pragma once

#include "core/math.h"
#include "volume/sample_type.h"

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>

namespace isoink {

struct Grid {
    ivec3 dims{0};
    vec3 spacing{1.0};    // mm between samples along each index axis, > 0
    vec3 origin{0.0};     // world position of voxel (0, 0, 0), mm
    mat3 direction{1.0};  // columns: unit world directions of the i, j, k axes

    // The cap on a volume's size: 2^36 voxels (64 Gi; 512 GiB of doubles), beyond any memory
    // limit, so that below it every voxel count, byte count and linear index fits in 64 bits.
    static constexpr std::uint64_t max_voxels = std::uint64_t(1) << 36;

    // The product of dims, unchecked: for grids that checked_voxel_count has passed (every
    // Volume's grid has).
    std::uint64_t voxel_count() const {
        return std::uint64_t(dims.x) * std::uint64_t(dims.y) * std::uint64_t(dims.z);
    }
    // The voxel count, checked: every axis at least 1 sample and the product at most max_voxels,
    // else InputError naming `what`. Never wraps.
    std::uint64_t checked_voxel_count(const std::string& what) const;
    // checked_voxel_count() samples of `type` in bytes: the one byte count that readers,
    // allocations and derived volumes use.
    std::uint64_t byte_count(SampleType type, const std::string& what) const;
    // The linear part of index → world: direction · diag(spacing).
    mat3 index_to_world_linear() const;
    vec3 index_to_world(const vec3& p_index) const;
    vec3 world_to_index(const vec3& p_world) const;
    // Maps an index-space gradient to world space: ∇_world = (D S)^{-T} ∇_index.
    vec3 gradient_to_world(const vec3& g_index) const;
    // World-space axis-aligned bounds of the sample lattice (the eight corner voxels).
    Box world_bounds() const;
};

class Volume {
public:
    Volume() = default;
    // Every constructor checks the grid's byte count (Grid::byte_count), so byte_count() below
    // never wraps.
    // Allocates dims voxels of `type`, zeroed; checks the memory limit first (names `what`).
    Volume(const Grid& grid, SampleType type, const std::string& what = "volume");
    // Takes ownership of malloc'd samples (a reader's buffer), freed with std::free.
    Volume(const Grid& grid, SampleType type, void* malloced_samples);
    // Shares samples someone else owns (a numpy array's, kept alive by the pointer's deleter):
    // voxel_count() samples of `type`, x fastest, aligned for the type.
    Volume(const Grid& grid, SampleType type, std::shared_ptr<void> samples);
    Volume(Volume&&) = default;
    Volume& operator=(Volume&&) = default;

    const Grid& grid() const { return grid_; }
    Grid& grid() { return grid_; }
    const ivec3& dims() const { return grid_.dims; }
    SampleType type() const { return type_; }
    std::uint64_t byte_count() const {
        return grid_.voxel_count() * sample_size(type_);
    }  // checked

    const void* data() const { return storage_.get(); }
    void* data() { return storage_.get(); }
    template <class T>
    const T* samples() const {
        return static_cast<const T*>(storage_.get());
    }
    template <class T>
    T* samples() {
        return static_cast<T*>(storage_.get());
    }

    std::uint64_t linear_index(int i, int j, int k) const {
        return std::uint64_t(i) +
               std::uint64_t(grid_.dims.x) * (std::uint64_t(j) + std::uint64_t(grid_.dims.y) * k);
    }
    // Another Volume over the same samples (no copy).
    Volume share() const;
    // Whether the samples are shared with another Volume or an owner outside isoink.
    bool shared() const { return storage_.use_count() > 1; }

    // The sample at a voxel converted to double. Not for hot loops (switches on type).
    double value(int i, int j, int k) const;
    void set_value(int i, int j, int k, double v);

    // Where the samples came from, for messages ("headsq.nhdr").
    std::string source;
    // Set by a reader that tested every sample for NaN and infinity as it read them and found
    // none, so the NaN policy has nothing to scan; cleared by set_value. False otherwise.
    bool known_finite = false;

private:
    Grid grid_;
    SampleType type_ = SampleType::float32;
    std::shared_ptr<void> storage_;  // allocate_zeroed's, a reader's malloc'd buffer, or shared
};

}  // namespace isoink
