// Crossings of one isovalue of one volume along a world-space ray: a 3D DDA (Amanatides & Woo)
// over macrocells that skips blocks whose range excludes the isovalue — leaving a whole cube of
// them in one step where the skip map says none near spans it — then over the cells of each
// spanning block, reading the corners only of cells whose mask says they straddle the isovalue,
// with the exact trilinear roots of each. A fixed-step marcher with bisection is the baseline it
// is measured against. Every way of skipping gives the crossings of the walk over every cell.
#pragma once

#include "core/math.h"
#include "volume/macrocells.h"
#include "volume/volume.h"

#include <cstdint>
#include <memory>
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
    std::uint64_t cells_skipped = 0;   // cells passed by their mask, corners unread
    std::uint64_t leaps = 0;           // steps over a whole cube of empty macrocells
};

// How the exact walk skips empty space (each can be turned off, to measure it or to check that
// the answers do not change).
struct WalkOptions {
    bool macrocells = true;  // false: every cell of the lattice, the reference walk
    bool leaps = true;       // leave a cube of empty macrocells in one step (SkipMap distance)
    bool cell_masks = true;  // in a spanning macrocell, read only cells with mixed corners
};

enum class IntersectMethod { exact, march };

// One ray of a packet: its crossings with t in [t_min, t_max] go to `hits` (nearest first, at
// most hits.size()), their number to `found`.
struct RayQuery {
    Ray ray;
    double t_min = 0.0, t_max = 0.0;
    std::span<SurfaceHit> hits;
    int found = 0;
};

constexpr int packet_rays = 8;  // the most SIMD lanes of double (AVX-512's)

class SkipMap;

class IsoTracer {
public:
    // Both must outlive the tracer. Volumes with fewer than 2 samples on an axis have no cells
    // and so no crossings.
    IsoTracer(const Volume& volume, const Macrocells& blocks, double isovalue,
              const WalkOptions& options = {});

    // Writes the crossings with t in [t_min, t_max], nearest first; returns how many (at most
    // hits.size(): the walk stops when the span is full).
    int find_crossings(const Ray& ray_world, double t_min, double t_max, std::span<SurfaceHit> hits,
                       CrossingCounters& counters) const;

    // The same crossings for many rays at once (each query's `found` and hits as find_crossings
    // gives them): walked in SIMD lanes, each lane taking the next ray when its own is done, when
    // the options are the defaults (the lanes need the leaps and the cell masks); else ray by ray.
    void find_crossings_packet(std::span<RayQuery> rays, CrossingCounters& counters) const;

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
    WalkOptions options_;
    std::shared_ptr<const SkipMap> skip_;  // when leaps or cell masks are on
    mat3 world_to_index_;
};

}  // namespace isoink
