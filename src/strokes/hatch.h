// Cross-hatching: principal-direction strokes along e1 at every centre and, where the second
// curvature is comparable (|k2| ≥ ratio·|k1|, and at umbilics), a second stroke along e2 of length
// l0·|k2|/k_max. Interrante's later work found that strokes in one direction break where the
// principal directions swap (near umbilics); the crossing stroke hides the break.
#pragma once

#include "strokes/slabs.h"

#include <vector>

namespace isoink {

// The slabs of curvature_slabs (same k_max, same e1 strokes, first in the list), then the e2
// strokes. stats->umbilic etc. count centres; stats->mean_length_mm averages every stroke.
Slabs hatch_slabs(const std::vector<vec3>& centres, const std::vector<Curvature>& curvatures,
                  const StrokeStyle& style, double ratio, SlabStats* stats = nullptr);

}  // namespace isoink
