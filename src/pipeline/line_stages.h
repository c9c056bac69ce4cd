// The lines stage (every listed surface's contours, suggestive contours and cutting-plane lines,
// by brute force or traced from seeds), the optional brute-force reference for recall, and the
// visibility stage; each skipped when the scene does not need it.
#pragma once

#include "core/cancel.h"
#include "io/report.h"
#include "lines/line_types.h"
#include "metrics/line_agreement.h"
#include "metrics/line_drawing_metrics.h"
#include "pipeline/frame_plan.h"
#include "render/render.h"
#include "scene/scene.h"

#include <map>
#include <memory>
#include <utility>
#include <vector>

namespace isoink {

// What one frame's search leaves for the next: per (surface, line function), the cells that held
// lines, and the frame's recall figures when the scene asks for them.
struct SurfaceLineSetup;  // a surface's reconstruction and scale (line_stages.cpp)
struct LineSeeds {
    std::map<std::pair<int, int>, std::vector<std::uint64_t>> cells;
    // The previous frame's setups (what a surface's lines read whatever the view), by the plan's
    // lines_key: kept while the surface's isovalue and the line settings are unchanged.
    std::map<std::uint64_t, std::shared_ptr<const SurfaceLineSetup>> setups;
};

// A batch's line setups by the plan's lines_key, for every view of the same surface. A setup
// reads its volume: drop them before the volume goes.
struct LineSetupCache {
    std::map<std::uint64_t, std::shared_ptr<const SurfaceLineSetup>> setups;
};
// The bytes a setup holds (its smoothed field).
std::uint64_t setup_bytes(const SurfaceLineSetup& setup);

struct LineFrameStats {
    std::uint64_t segments = 0, reference_segments = 0;
    LineAgreement agreement;  // line vertices against brute force (metrics/line_agreement.h)
    double lines_seconds = 0.0, reference_seconds = 0.0;
    bool reference = false;  // the reference was run
    Coherence coherence;     // with lines.coherence (stage line_coherence)
};

// The lines, lines_reference and visibility stages as the plan says, for plan.line_surfaces.
// `seeds` (may be null) carries the previous frame's cells in and this frame's out; the plan's
// frame number varies the probes' random sequence. `shared` (may be null) gives and keeps setups
// by key; the lines are the same bits with or without it. `cancel` is checked between the stages
// and inside the searches and the visibility test.
std::vector<Polyline> run_line_stages(const LinesEntry& lines, const FramePlan& plan,
                                      const std::vector<SurfaceLayer>& layers, const Camera& camera,
                                      Report& report, LineSeeds* seeds,
                                      LineFrameStats* stats = nullptr,
                                      LineSetupCache* shared = nullptr,
                                      const CancelToken* cancel = nullptr);

}  // namespace isoink
