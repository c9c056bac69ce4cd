// The reference line search (Burns et al. §3.2, "examine all cells"): every cell of every
// macrocell whose range spans τ (and, for a cutting plane, that the plane crosses) is extracted.
// Blocks run in parallel; their pieces are concatenated in block order, so the result does not
// depend on the thread count.
#pragma once

#include "core/cancel.h"
#include "lines/line_types.h"
#include "volume/macrocells.h"
#include "volume/volume.h"

namespace isoink {

// `cancel` is checked for every macrocell.
std::vector<LineSegment> find_segments_brute(const Volume& volume, const Macrocells& blocks,
                                             double isovalue, const LineFunction& function,
                                             LineCounters* counters = nullptr,
                                             const CancelToken* cancel = nullptr);

// Brute-force search, then chaining; the polylines carry the function's type and plane.
std::vector<Polyline> extract_lines(const Volume& volume, const Macrocells& blocks, double isovalue,
                                    const LineFunction& function, LineCounters* counters = nullptr);
std::vector<Polyline> extract_contours(const Volume& volume, const Macrocells& blocks,
                                       double isovalue, const Camera& camera,
                                       LineCounters* counters = nullptr);

// Chains segments found by any search into typed polylines (counts open ends into counters).
std::vector<Polyline> make_polylines(const std::vector<LineSegment>& segments,
                                     const LineFunction& function,
                                     LineCounters* counters = nullptr);

}  // namespace isoink
