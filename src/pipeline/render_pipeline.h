// A scene turned into an image: load its volumes once, plan each frame (pipeline/frame_plan.h:
// which stages run, with what), build what the raycaster walks, render. Each stage is timed in the
// report; stages the plan leaves out are listed as skipped, with the reason.
#pragma once

#include "io/annotations.h"
#include "io/report.h"
#include "pipeline/build_textures.h"
#include "pipeline/frame_plan.h"
#include "pipeline/line_stages.h"
#include "pipeline/scene_volumes.h"
#include "render/film.h"
#include "scene/scene.h"
#include "volume/macrocells.h"

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace isoink {

class SharedWork;  // pipeline/shared_work.h

struct PipelineOptions {
    bool progress = false;  // a progress bar on stderr (the caller checks it is a terminal)
    bool serial = false;
    bool lines_only = false;                // extract lines but raycast nothing (vector outputs)
    LineSeeds* seeds = nullptr;             // an animation's line seeds, carried frame to frame
    LineFrameStats* line_stats = nullptr;   // receives the frame's line counts and recall
    LineSetupCache* line_setups = nullptr;  // a batch's line setups, by key
    StrokeCarry* strokes = nullptr;         // an animation's stroke centres, frame to frame
    bool textures_only = false;  // stop after the texture stages (an animation's earlier frames)
    // Called before the raycast and after each of its tiles (from worker threads).
    std::function<void(double)> progress_hook;
    // Stops the work when cancelled (the Python module's Ctrl-C, a batch job's time limit): it is
    // checked at every stage boundary, after each tile of the raycast and inside the long loops
    // (marching cubes, centres, curvature, line searches, visibility); the render then throws
    // Cancelled.
    const CancelToken* cancel = nullptr;
    // > 0: a camera that fits its content ("fit": "content") shows it at this scale, not the
    // largest that fits (the panels of a sheet share one scale).
    double pixels_per_mm = 0.0;
    // false: the lines and annotations are made but not drawn on the film (a vector page draws
    // them over it, as paths and text).
    bool overlays_on_film = true;
    // Sizes in pixels (textures') are pixels of an image this many times the frame's size: a
    // viewer's reduced draft resolves them as its full frame does, so both share the strokes.
    double pixel_size_scale = 1.0;
};

struct RenderProducts {
    Film film;                    // 1×1 when the plan raycasts nothing (lines only)
    std::vector<Polyline> lines;  // with visibility, when the scene draws lines
    Camera camera;
    // Per surface: the curvature at its texture's centres (textures that measure it), else empty.
    std::vector<std::vector<Curvature>> curvature;
    std::optional<Annotations> annotations;  // when the plan annotates
    AnnotationLayout annotation_layout;      // where a raster's annotations were drawn
    // The plan as rendered: pixel sizes resolved for the camera, with its stage keys (what an
    // animation or batch keeps). Surfaces whose parameters changed point into `params`.
    FramePlan plan;
    std::vector<TextureParams> params;
};

// A still: load, plan frame 0, render. Throws InputError for missing files, bad volumes or
// sizes over the memory limit. With `shared` (a batch's), volumes and texture products of
// earlier jobs are reused and this job's are kept.
RenderProducts render_products(const Scene& scene, Report& report,
                               const PipelineOptions& options = {}, SharedWork* shared = nullptr);
// One planned frame from loaded volumes. `cache` (may be null) keeps the view-independent
// texture products by key, for later frames and views.
RenderProducts render_frame(const Scene& scene, const LoadedVolumes& loaded, const FramePlan& plan,
                            Report& report, const PipelineOptions& options = {},
                            TextureCache* cache = nullptr);
// How a frame's content shows before its camera is fitted: the resolved camera, the extent of
// what is drawn in its view plane (mm along its image right and up from its target; empty when
// nothing is) and the annotations the frame would draw.
struct ContentView {
    CameraSpec oriented;
    vec2 lo{0.0}, hi{0.0};
    Annotations annotations;
    std::string slice_name;  // the first slice plane's orientation as drawn, "" without one
};
ContentView content_view(const Scene& scene, const LoadedVolumes& loaded, const FramePlan& plan);

// The image alone (lines, if any, drawn over it).
Film render_scene(const Scene& scene, Report& report, const PipelineOptions& options = {});

// The error-relevant settings of a scene, with the frame's resolved isovalues.
json scene_settings_json(const Scene& scene, const FramePlan& plan);

}  // namespace isoink
