// Where a gauge-figure study asks its questions: probe pixels on the first visible crossing of a
// transparent surface — seen directly or through other transparent layers, never behind an
// opaque surface or a CT plane — (or on an opaque target seen through it), each with the exact
// normal in view space and the principal curvatures there. A probe keeps clear of the image's
// edges, of silhouettes and occlusion edges (every point of a ring around it sees the same
// surface, its depth continuous with the probe's), of a figure's annotations, of steep slants and
// of other probes; the probes are spread over the surface's curvature range (round robin over
// quantile bins of the curvedness).
#pragma once

#include "core/camera.h"
#include "io/annotations.h"
#include "pipeline/frame_plan.h"
#include "pipeline/scene_volumes.h"
#include "render/film.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace isoink {

struct GaugeProbe {
    int pixel_x = 0, pixel_y = 0;  // the pixel at whose centre it lies
    vec3 world{0.0};               // the crossing, mm
    vec3 normal_view{0.0};         // unit; x right, y up, z toward the eye
    double k1 = 0.0, k2 = 0.0;     // 1/mm, |k1| ≥ |k2|, positive where it bends away from the eye
    bool on_target = false;        // on the opaque target behind the transparent surface
};

struct ProbeOptions {
    int count = 12;        // probes asked for (fewer when the surface has no room for them)
    int surface = 0;       // the plan's index of the transparent surface
    int target = -1;       // the plan's index of an opaque target to probe too, or −1
    int target_count = 0;  // of `count`, how many on the target
    std::uint64_t seed = 1;
    double edge_px = 0.0;     // 0: 6 % of the image's smaller side
    double ring_px = 0.0;     // 0: 3 % of it, at least 12 px (silhouettes, occlusion edges)
    double spacing_px = 0.0;  // 0: 9 % of it between probes, less (≥ 2 rings) on a small surface
    double max_slant_deg = 72.0;
    std::vector<GaugeProbe> avoid;  // probes already chosen (kept clear of, not returned)
    // A figure's annotations: probes stay inside `free` (what the title and caption leave) and
    // out of the boxes (legend, orientation marker, scale bar), each by the ring's radius.
    std::optional<AnnotationLayout::Rect> free;
    std::vector<AnnotationLayout::Rect> keep_out;
};

// `film` is a render of `plan` through `camera` (its surface ids say which layer is in front).
// Throws InputError when the surfaces named are not in the plan.
std::vector<GaugeProbe> choose_probes(const LoadedVolumes& loaded, const FramePlan& plan,
                                      const Camera& camera, const Film& film,
                                      const ProbeOptions& options);

// The view-space coordinates (x right, y up, z toward the eye) of a world direction.
vec3 to_view(const Camera& camera, const vec3& world_direction);

}  // namespace isoink
