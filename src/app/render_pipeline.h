// A scene turned into an image: plan the stages it needs, load its volumes, build what the
// raycaster walks, render. Each stage is timed in the report; stages the scene does not need
// are listed as skipped.
#pragma once

#include "app/line_stages.h"
#include "app/scene.h"
#include "io/report.h"
#include "render/film.h"
#include "volume/macrocells.h"

#include <map>
#include <memory>
#include <string>

namespace isoink {

struct PipelineOptions {
    bool progress = false;  // a progress bar on stderr (the caller checks it is a terminal)
    bool serial = false;
    bool lines_only = false;               // extract lines but raycast nothing (vector outputs)
    LineSeeds* seeds = nullptr;            // an animation's line seeds, carried frame to frame
    std::uint64_t frame = 0;               // the frame number (varies the line probes)
    LineFrameStats* line_stats = nullptr;  // receives the frame's line counts and recall
};

// A scene's volumes and their macrocells, loaded once for all of an animation's frames.
struct LoadedVolumes {
    std::map<std::string, Volume> volumes;
    std::map<std::string, Macrocells> blocks;
};

struct RenderProducts {
    Film film;                    // 1×1 when lines_only
    std::vector<Polyline> lines;  // with visibility, when the scene draws lines
    Camera camera;
    std::vector<std::vector<Curvature>>
        curvature;  // per surface: at its stroke centres (strokes only)
};

// Throws InputError for missing files, bad volumes or sizes over the memory limit.
RenderProducts render_products(const Scene& scene, Report& report,
                               const PipelineOptions& options = {});
// The stages load and macrocells (checks the image size against the memory limit first).
LoadedVolumes load_volumes(const Scene& scene, Report& report);
// One frame from loaded volumes (the scene's isovalues resolved here).
RenderProducts render_frame(const Scene& scene, const LoadedVolumes& loaded, Report& report,
                            const PipelineOptions& options = {});
// The image alone (lines, if any, drawn over it).
Film render_scene(const Scene& scene, Report& report, const PipelineOptions& options = {});

// The error-relevant settings of a scene as the report states them.
json scene_settings_json(const Scene& scene);

}  // namespace isoink
