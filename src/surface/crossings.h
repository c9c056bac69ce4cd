// Crossings of one isovalue of one volume along a world-space ray: a 3D DDA (Amanatides & Woo)
// over macrocells that skips blocks whose range excludes the isovalue, then over the cells of
// each remaining block, with the exact trilinear roots of each cell. A fixed-step marcher with
// bisection is the baseline it is measured against.
#pragma once

#include "core/math.h"
#include "volume/macrocells.h"
#include "volume/volume.h"

#include <cstdint>
#include <span>

namespace isoink {

// One crossing of an isovalue along a ray.
struct SurfaceHit {
    double t_world = 0.0;  // ray parameter, millimetres
    vec3 p_index{0.0};     // the crossing in the volume's index space
    bool rising = false;   // the field goes from below to at-or-above the isovalue
    int surface = -1;      // index into the scene's surfaces (set by the caller)
};

struct CrossingCounters {
    std::uint64_t cells = 0;           // cells whose corners were examined
    std::uint64_t blocks = 0;          // macrocells entered
    std::uint64_t blocks_skipped = 0;  // macrocells skipped by their range
    std::uint64_t samples = 0;         // marcher: field samples taken
};

enum class IntersectMethod { exact, march };

class IsoTracer {
public:
    // Both must outlive the tracer. Volumes with fewer than 2 samples on an axis have no cells
    // and so no crossings.
    IsoTracer(const Volume& volume, const Macrocells& blocks, double isovalue);

    // Writes the crossings with t in [t_min, t_max], nearest first; returns how many (at most
    // hits.size(): the walk stops when the span is full).
    int find_crossings(const Ray& ray_world, double t_min, double t_max, std::span<SurfaceHit> hits,
                       CrossingCounters& counters) const;

    // The baseline: samples every step_mm along the ray (on a grid fixed in t, so neighbouring
    // pixels agree), bisects each sign change. Misses pairs of crossings closer than a step.
    int march_crossings(const Ray& ray_world, double t_min, double t_max, double step_mm,
                        std::span<SurfaceHit> hits, CrossingCounters& counters) const;

    double isovalue() const { return iso_; }
    const Volume& volume() const { return volume_; }

private:
    const Volume& volume_;
    const Macrocells& blocks_;
    double iso_;
    mat3 world_to_index_;
};

}  // namespace isoink
