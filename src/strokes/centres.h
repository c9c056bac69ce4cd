// Stroke centres (Interrante, Fuchs, Pizer 1997, §7.2): triangle centres of the isosurface mesh
// visited in a seeded random order, each accepted when no accepted centre lies within d_min.
// A grid of cell d_min keeps it linear; blocks of candidates are first checked in parallel
// against the centres of earlier blocks, and only the rest are taken in order, so the set is the
// serial pass's at any thread count. The result is maximal: every candidate lies within d_min of
// an accepted centre.
#pragma once

#include "core/cancel.h"
#include "core/math.h"
#include "core/random.h"
#include "surface/marching_cubes.h"

#include <cstdint>
#include <vector>

namespace isoink {

// Centres of the mesh's triangles, world mm.
std::vector<vec3> triangle_centres(const TriangleMesh& mesh);

// The accepted subset of `candidates`, in acceptance order. Throws InputError when d_min ≤ 0.
// `first` (an earlier frame's centres carried onto this surface) are tried before the candidates,
// in their own order and unshuffled, by the same rule: the accepted ones among them come first in
// the result, and `first_kept` (when given) receives how many. With `first` empty the result is
// the still's.
// `cancel` is checked for every block of candidates (1024 … 65536 of them).
std::vector<vec3> select_centres(const std::vector<vec3>& candidates, double d_min_mm,
                                 std::uint64_t seed, const std::vector<vec3>& first = {},
                                 std::size_t* first_kept = nullptr,
                                 const CancelToken* cancel = nullptr);

}  // namespace isoink
