// A frame's annotations from the scene's `annotations`, the plan's legend texts and what the
// files say (patient position, and name only when asked).
#pragma once

#include "io/annotations.h"
#include "pipeline/frame_plan.h"
#include "pipeline/scene_volumes.h"
#include "scene/scene.h"

#include <vector>

namespace isoink {

// `reached[i]`: whether surface i crosses any cell (a level no dose reaches is listed dimmed).
Annotations build_annotations(const Scene& scene, const FramePlan& plan, const FigureFacts& facts,
                              const std::vector<bool>& reached);

}  // namespace isoink
