// A frame's annotations from the scene's `annotations`, the plan's legend texts and what the
// files say (patient position, and name only when asked).
#pragma once

#include "io/annotations.h"
#include "pipeline/frame_plan.h"
#include "pipeline/scene_volumes.h"
#include "scene/scene.h"

#include <string>
#include <vector>

namespace isoink {

// `reached[i]`: whether surface i crosses any cell (a level no dose reaches is listed dimmed);
// `slice_name`: the first slice plane's orientation as drawn ("axial", …; "" without one), for
// "{slice}" in the caption.
Annotations build_annotations(const Scene& scene, const FramePlan& plan, const FigureFacts& facts,
                              const std::vector<bool>& reached, const std::string& slice_name);

}  // namespace isoink
