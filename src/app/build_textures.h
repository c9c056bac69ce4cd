// The texture stages of a frame, as its plan says: marching_cubes and centres (textures with
// centres), curvature (strokes, hatch), bvh (slab textures); the texture table says what each
// texture needs. Products are kept by their stage keys, so a later frame or view whose keys did
// not change takes them from the cache and the report lists the stage as reused.
#pragma once

#include "app/frame_plan.h"
#include "io/report.h"
#include "render/render.h"
#include "strokes/texture.h"

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

namespace isoink {

// View-independent texture products by key (FramePlan's centres, curvature and texture keys).
struct TextureCache {
    std::map<std::uint64_t, std::shared_ptr<const std::vector<vec3>>> centres;
    std::map<std::uint64_t, std::shared_ptr<const std::vector<Curvature>>> curvature;
    std::map<std::uint64_t, std::shared_ptr<const SurfaceTexture>> textures;
    // Drops every entry the plan does not name: an animation holds one frame's products.
    void keep_only(const FramePlan& plan);
};

// One entry per planned surface (null where the texture marks nothing). layers[i] gives surface
// i's volume and macrocells.
std::vector<std::shared_ptr<const SurfaceTexture>> build_textures(
    const FramePlan& plan, const std::vector<SurfaceLayer>& layers, TextureCache& cache,
    Report& report);

}  // namespace isoink
