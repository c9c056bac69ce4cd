// Visibility of line vertices (Burns et al. §4.3): from each vertex, march toward the eye through
// the cells of every drawn surface's volume; a crossing of any isosurface on the way means the
// vertex is hidden. The march is the raycaster's exact walk (DDA + trilinear roots), started a
// small depth offset from the vertex. Stride k tests every k-th vertex and all the vertices
// between two tested ones that disagree.
#pragma once

#include <cstdint>
#include <vector>

#include "core/camera.h"
#include "lines/contours.h"
#include "volume/macrocells.h"

namespace isoink {

struct Occluder {
    const Volume* volume;
    const Macrocells* blocks;
    double isovalue;
};

struct VisibilityCounters {
    std::uint64_t vertices = 0, tested = 0, hidden = 0;
};

// Fills every polyline's `visible`. offset_mm: how far toward the eye the march starts.
void compute_visibility(std::vector<Polyline>& lines, const std::vector<Occluder>& occluders, const Camera& camera,
                        int stride, double offset_mm, VisibilityCounters* counters = nullptr);

}  // namespace isoink
