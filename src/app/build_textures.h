// The texture stages of a render, run only for the surfaces whose texture needs them:
// marching_cubes (strokes, random strokes, spots), centres, curvature (strokes), bvh (strokes,
// random strokes). Each is timed in the report; a stage no texture needs is listed as skipped.
#pragma once

#include "app/scene.h"
#include "io/report.h"
#include "render/render.h"

#include <memory>
#include <vector>

namespace isoink {

// One entry per surface (null where the texture is none or a texture needs no preprocessing
// is still returned, e.g. contours). `layers` gives each surface's volume and macrocells.
std::vector<std::unique_ptr<SurfaceTexture>> build_textures(const Scene& scene,
                                                            const std::vector<SurfaceLayer>& layers,
                                                            Report& report);

}  // namespace isoink
