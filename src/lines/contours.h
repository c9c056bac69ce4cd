// Contours of an isosurface extracted from the volume (Burns, Klawe, Rusinkiewicz, Finkelstein,
// DeCarlo 2005): the intersection of f = φ − τ = 0 with c = n·v = 0, traced through the cells of
// the volume. In each cell the zero set of f is the marching-cubes triangulation; c is evaluated at
// its vertices (the normal from central-difference gradients interpolated along the lattice edge,
// the view vector from the camera) and its zero crossings on the triangle edges give the line's
// vertices. A vertex is named by its triangle edge, a pair of lattice edges, so pieces found in
// neighbouring cells join exactly and loops close.
#pragma once

#include <cstdint>
#include <vector>

#include "core/camera.h"
#include "volume/macrocells.h"
#include "volume/volume.h"

namespace isoink {

struct Polyline {
    std::vector<vec3> points;    // world mm
    std::vector<bool> visible;   // per point, filled by the visibility pass (all true before)
    bool closed = false;         // a loop: the last point joins the first
    int surface = -1;            // the scene surface it was extracted from (set by the caller)
};

// The second function whose zero set meets the isosurface: the contour function n·v, or a
// cutting plane x·normal − offset (exact on the mesh, which is linear on each triangle).
struct LineFunction {
    enum class Kind { contour, plane } kind = Kind::contour;
    const Camera* camera = nullptr;  // contour
    vec3 normal{0, 0, 1};            // plane, unit
    double offset_mm = 0.0;          // plane
};

struct LineCounters {
    std::uint64_t cells_visited = 0, segments = 0, open_ends = 0;
};

// Brute force over every cell in a macrocell that spans τ: the reference.
std::vector<Polyline> extract_lines(const Volume& volume, const Macrocells& blocks, double isovalue,
                                    const LineFunction& function, LineCounters* counters = nullptr);
std::vector<Polyline> extract_contours(const Volume& volume, const Macrocells& blocks, double isovalue,
                                       const Camera& camera, LineCounters* counters = nullptr);

// Chains segments (pairs of endpoint keys with positions) into polylines; exposed for tests.
struct LineSegment {
    std::uint64_t key_a[2], key_b[2];
    vec3 a, b;
};
std::vector<Polyline> chain_segments(const std::vector<LineSegment>& segments, std::uint64_t* open_ends = nullptr);

}  // namespace isoink
