// A surface's texture as the renderer sees it: at a crossing, how much of the point is covered
// (0…1) and in what colour. Slab textures answer through the Embree BVH, the others through
// their TextureCoverage (spots: a hash grid; contour lines: analytic planes). The renderer never
// knows which; texture_table.h says which texture is built how.
#pragma once

#include "core/math.h"
#include "strokes/slab_bvh.h"
#include "strokes/texture_table.h"
#include "surface/curvature.h"

#include <memory>
#include <vector>

namespace isoink {

struct SurfaceTexture {
    const TextureKind* kind = nullptr;
    vec3 color{0.1};
    std::shared_ptr<const Slabs> slabs;                // slab textures
    std::shared_ptr<const SlabBvh> bvh;                // over `slabs`
    std::shared_ptr<const TextureCoverage> cover;      // the others that mark the surface
    std::shared_ptr<const std::vector<vec3>> centres;  // world mm, when the texture has centres
    std::shared_ptr<const std::vector<Curvature>> curvature;  // at each centre, when measured

    // Whether any point can be covered (false for `none`: the renderer skips the query).
    bool marks() const { return bvh || cover; }
    // Coverage in [0, 1] at a surface point, world mm. Thread-safe.
    double coverage(const vec3& p) const {
        if (bvh) return bvh->find(p) >= 0 ? 1.0 : 0.0;
        return cover ? cover->at(p) : 0.0;
    }
};

}  // namespace isoink
