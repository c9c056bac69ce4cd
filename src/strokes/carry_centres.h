// Stroke centres carried from one frame to the next of an animation whose isovalue (or spacing)
// changes, so the marks stay put on the surface instead of being drawn afresh (Interrante's
// strokes for "static and dynamic images"): each previous centre moves along the gradient onto
// the new isosurface by Newton steps, is dropped where that fails or moves it further than the
// spacing, and the moved centres are tried first, in their order, by the Poisson rule of
// select_centres, which then fills the gaps from the new mesh's triangle centres.
#pragma once

#include "core/math.h"
#include "volume/kernels.h"

#include <cstdint>
#include <vector>

namespace isoink {

// How a frame's centres relate to the previous frame's.
struct CentreCarry {
    std::size_t count = 0;       // this frame's centres
    std::size_t persisted = 0;   // the previous frame's that this frame keeps
    std::size_t added = 0;       // new ones (count − persisted)
    std::size_t dropped = 0;     // previous ones not kept (off the surface, too far, crowded)
    double mean_shift_mm = 0.0;  // how far the persisted ones moved, on average
};

// Moves p onto {f = isovalue} of the probe's field along its gradient: Newton steps
// p ← p − (f − v) ∇f / |∇f|² until |f − v| / |∇f| is below `tolerance_mm`, at most 12 steps.
// False (p left unchanged) when the gradient vanishes (below `gradient_floor`), a step leaves
// the lattice, the steps do not converge, or the total move exceeds `max_shift_mm`.
bool newton_onto_isosurface(const FieldProbe& probe, double isovalue, vec3& p, double max_shift_mm,
                            double gradient_floor, double tolerance_mm);

// The centres of the new surface, carried from `previous`: those that move onto it within
// `d_min_mm` first (in their order), then the new mesh's `candidates` in seeded random order,
// each kept when no kept centre lies within d_min. `probe` reads the volume as the raycaster
// does (trilinear). Deterministic at any thread count.
// `previous_ids` (null: 0, 1, …) name the previous centres; `ids` (when given) receives the
// result's: a carried centre keeps its id, a new one gets the next unused (above every previous).
std::vector<vec3> carry_centres(const std::vector<vec3>& previous, const FieldProbe& probe,
                                double isovalue, double gradient_floor,
                                const std::vector<vec3>& candidates, double d_min_mm,
                                std::uint64_t seed, CentreCarry* carry = nullptr,
                                const std::vector<std::uint64_t>* previous_ids = nullptr,
                                std::vector<std::uint64_t>* ids = nullptr);

// The same measures for two independent sets (a re-seeded frame against the previous one): a
// centre persists when one of the previous frame's lies within `radius_mm` of it (each previous
// centre matched at most once, nearest first in the order of `now`).
CentreCarry match_centres(const std::vector<vec3>& previous, const std::vector<vec3>& now,
                          double radius_mm);

}  // namespace isoink
