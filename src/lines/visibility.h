// Visibility of line vertices (Burns et al. §4.3): from each vertex, march toward the eye through
// the cells of every drawn surface's volume; a crossing of any isosurface on the way means the
// vertex is hidden. The march is the raycaster's exact walk (DDA + trilinear roots), started a
// small depth offset from the vertex. Stride k tests every k-th vertex and all the vertices
// between two tested ones that disagree.
#pragma once

#include "core/camera.h"
#include "core/cancel.h"
#include "lines/line_types.h"
#include "volume/macrocells.h"

#include <cstdint>
#include <vector>

namespace isoink {

// A surface that can hide lines: every line when opaque, otherwise only its own lines (a
// transparent surface shows what lies behind it, but a line on its far side is behind its own
// near sheet).
struct Occluder {
    const Volume* volume;
    const Macrocells* blocks;
    double isovalue;
    bool opaque = true;
    int surface = -1;
};

struct VisibilityCounters {
    std::uint64_t vertices = 0, tested = 0, hidden = 0;
};

// Fills every polyline's `visible`. offset_mm: how far toward the eye the march starts.
// `cancel` is checked for every polyline.
void compute_visibility(std::vector<Polyline>& lines, const std::vector<Occluder>& occluders,
                        const Camera& camera, int stride, double offset_mm,
                        VisibilityCounters* counters = nullptr,
                        const CancelToken* cancel = nullptr);

}  // namespace isoink
