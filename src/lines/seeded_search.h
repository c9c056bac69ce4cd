// The output-sensitive line search (Burns et al. §3.2–3.4): lines are traced cell to cell from
// seed cells, so the work grows with the lines' length, not the volume. Seeds are the cells that
// held lines in the previous frame, and random probes walked toward the line by alternating
// Newton steps on f = φ − τ and on g (p ← p − f ∇f/|∇f|², likewise for g), testing the cell after
// each step, for at most `descent_iterations` rounds. Probes start in random macrocells that span τ
// (a probe elsewhere cannot reach the surface in a few steps), at seeded random points.
#pragma once

#include "core/cancel.h"
#include "lines/line_types.h"
#include "volume/macrocells.h"
#include "volume/volume.h"

namespace isoink {

struct SeedingOptions {
    const std::vector<std::uint64_t>* previous_cells = nullptr;  // sorted cell indices, or none
    int probes = 0;                                              // random probes
    std::uint64_t seed = 1;      // the probes' random sequence (mix in the frame number)
    int descent_iterations = 5;  // rounds of (f step, g step)
    int previous_descent_stride =
        4;  // every k-th previous cell that lost its line also starts a descent
    const CancelToken* cancel = nullptr;  // checked every 256 seeds and at every probe
};

std::vector<LineSegment> find_segments_seeded(const Volume& volume, const Macrocells& blocks,
                                              double isovalue, const LineFunction& function,
                                              const SeedingOptions& options,
                                              LineCounters* counters = nullptr);

// The distinct cells that hold segments, sorted: next frame's seeds.
std::vector<std::uint64_t> segment_cells(const std::vector<LineSegment>& segments);

}  // namespace isoink
