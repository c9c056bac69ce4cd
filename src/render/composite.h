// What a ray's crossings make, in two halves around the shading: `plan` puts them in ray order
// (coincident ones in surface order) up to the opaque one that ends the ray, keeps those it
// composites until early termination — each surface crossing's normal found and its shading
// queued, each texture's coverage asked —, and `finish` composites them front to back over the
// background. Between them a ShadeQueue shades every queued point: one ray's points one by one,
// or a packet's in SIMD lanes, to the same bits.
#pragma once

#include "render/render.h"
#include "render/shade_queue.h"

#include <vector>

namespace isoink {

// Crossings of different surfaces closer than this along a ray (mm) are one place: two
// structures that share a face (the shared water phantom's cubes share their caps) cross it at
// depths that differ only by rounding in their own grids (roots are refined to 1e-6 of a cell),
// and which is nearer must not be decided by that rounding, pixel by pixel — a speckle. Within
// it the lower surface index is in front, as for equal depths.
constexpr double coincident_mm = 1e-5;

// Where an opaque surface ends a ray, what lies within the two surfaces' resolution of it is
// in the same place: a quarter of the coarser grid's largest spacing. A dose level along a
// target's face (the shared water phantom's) crosses the ray a little before or after the face
// as the dose's noise and the two grids' reconstructions decide, pixel by pixel; so a
// transparent crossing that close behind the face is drawn in front of it (the level shows
// on the whole face, evenly), and of opaque crossings that close the lower surface index is
// in front (two targets sharing a face).
constexpr double resolution_fraction = 0.25;

// What compositing needs of a surface's grid, once per render.
struct SurfaceGrid {
    double resolution_mm = 0.0;   // resolution_fraction × the largest spacing
    mat3 gradient_to_world{1.0};  // Grid::gradient_to_world's matrix
};
SurfaceGrid surface_grid(const Volume& volume);

struct SampleResult {
    vec4 rgba{0.0};  // premultiplied
    double depth = -1.0;
    int id = -1;
};

// One crossing composited: a plane's grey (color) or a queued shading (slot), and its opacity.
struct Layer {
    long slot = -1;  // the ShadeQueue's, or −1 for a plane
    vec3 color{0.0};
    double opacity = 0.0;
};

class Compositor {
public:
    // `reach`: how far past the nearest opaque crossing the searches looked (the largest
    // resolution_mm). All are the caller's and outlive the compositor.
    Compositor(const std::vector<SurfaceLayer>& surfaces, const std::vector<SurfaceGrid>& grids,
               const std::vector<PlaneLayer>& planes, double reach, const RenderSettings& settings)
        : surfaces_(surfaces), grids_(grids), planes_(planes), reach_(reach), settings_(settings) {}

    // A ray's crossings (`merged`: surfaces' and planes', any order; reordered) into `layers`
    // (cleared), their shading pushed to `queue`; the result's id and depth. `order`: scratch.
    void plan(const Ray& ray, std::vector<SurfaceHit>& merged, std::vector<SurfaceHit>& order,
              std::vector<Layer>& layers, ShadeQueue& queue, SampleResult& result,
              RenderCounters& counters) const;

    // Front to back over the layers, shaded by `queue`, then the background: the result's rgba.
    void finish(const std::vector<Layer>& layers, const ShadeQueue& queue,
                SampleResult& result) const;

private:
    vec3 normal(const SurfaceHit& h, const Ray& ray, RenderCounters& counters) const;

    const std::vector<SurfaceLayer>& surfaces_;
    const std::vector<SurfaceGrid>& grids_;
    const std::vector<PlaneLayer>& planes_;
    double reach_;
    const RenderSettings& settings_;
};

}  // namespace isoink
