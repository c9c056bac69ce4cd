// Stroke slabs (Interrante, Fuchs, Pizer 1997, §7.2): an oriented box at each centre with axes
// (e1, e2, n), half-length l = l0·|k1|/k_max along the first principal direction, a thin
// half-width, and a half-height that holds the surface's sagitta over the stroke. Also the
// paper's control: strokes of random tangent direction and constant length.
#pragma once

#include "core/math.h"
#include "surface/curvature.h"

#include <cstdint>
#include <vector>

namespace isoink {

struct StrokeStyle {
    double length_mm = 6.0;         // the longest stroke (full length, 2·l0)
    double width_mm = 0.6;          // full width
    double height_margin_mm = 0.5;  // added to the sagitta in the half-height
    double kmax_percentile = 95.0;  // k_max: this percentile of |k1| over the centres
};

// Oriented boxes as separate arrays: centre, axes (unit, orthogonal) and half extents.
struct Slabs {
    std::vector<vec3> centre, axis_l, axis_w, axis_h;
    std::vector<vec3> half;  // (l, w, h) in mm
    std::size_t size() const { return centre.size(); }
    bool contains(std::size_t i, const vec3& p) const {
        const vec3 d = p - centre[i];
        return std::abs(glm::dot(d, axis_l[i])) <= half[i].x &&
               std::abs(glm::dot(d, axis_w[i])) <= half[i].y &&
               std::abs(glm::dot(d, axis_h[i])) <= half[i].z;
    }
    Box bounds(std::size_t i) const;  // axis-aligned, conservative
    void add(const vec3& c, const vec3& l, const vec3& w, const vec3& h, const vec3& extent);
};

struct SlabStats {
    double k_max = 0.0;               // 1/mm; at least 1 / (bounding-box diagonal of the centres)
    std::size_t skipped_invalid = 0;  // centres with no defined curvature (zero gradient)
    std::size_t umbilic = 0;          // centres at umbilics (direction chosen by rule)
    double mean_length_mm = 0.0;      // mean full length of the strokes made
};

// k_max: the given percentile of |k1| over the valid curvatures (so one noisy voxel cannot
// shrink every stroke); 0 when none is valid.
double robust_kmax(const std::vector<Curvature>& curvatures, double percentile);

// Curvature-directed slabs at the centres. Centres whose curvature is invalid get no slab.
Slabs curvature_slabs(const std::vector<vec3>& centres, const std::vector<Curvature>& curvatures,
                      const StrokeStyle& style, SlabStats* stats = nullptr);

// The control texture: a seeded random tangent direction and a constant full length of
// length_mm / 2 at each centre with a defined normal (zero normals get no slab). Each centre's
// angle is a function of the seed and its id (ids[i], or i when `ids` is null), so a centre an
// animation carries to the next frame keeps its direction.
Slabs random_slabs(const std::vector<vec3>& centres, const std::vector<vec3>& normals,
                   const StrokeStyle& style, std::uint64_t seed,
                   const std::vector<std::uint64_t>* ids = nullptr);

}  // namespace isoink
