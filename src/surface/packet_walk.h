// The exact walk of IsoTracer::find_crossings for many rays at once, in SIMD lanes: each lane a
// ray (the next in the list when its own is done), all lanes stepping together — over macrocells (a
// leap over a cube of empty ones, or a visit), then over the cells of a spanning one (its mask, or
// the corners' roots, whose cubics for every lane in a mixed cell are solved together by
// packet_cell_roots) — each lane with its own mask of where it is, until every ray has left its
// grid or filled its hits. Every plane time, sign and root is the one-ray walk's (the same DDA,
// surface/dda.h, and roots equal to the bit), so the crossings are find_crossings' exactly.
#pragma once

#include "surface/crossings.h"

namespace isoink {

class SkipMap;

struct PacketWalkInput {
    const Volume* volume = nullptr;
    const Macrocells* blocks = nullptr;
    const SkipMap* skip = nullptr;  // required: the walk uses its leaps and cell masks
    double isovalue = 0.0;
    mat3 world_to_index{1.0};
};

// Any number of queries, through Lanes(double) lanes (2, 4 or 8); each query's `found` is set.
void walk_packet(const PacketWalkInput& in, std::span<RayQuery> rays, CrossingCounters& counters);

}  // namespace isoink
