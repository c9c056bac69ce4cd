// A figure's camera fitted to what it draws (camera "fit": "content", docs/scene.md): the
// projected box of the drawn content — each surface's box, the clipped slice planes — with a
// margin, as large as fits in the page beside its annotations, so the legend, the orientation
// marker and the scale bar sit in space the content leaves and nothing drawn is cut off.
#pragma once

#include "core/camera.h"
#include "io/annotations.h"

#include <vector>

namespace isoink {

// Of the rectangles inside `boxes.free` that meet none of the annotation boxes (their edges
// taken from the free area's and the boxes'), the one that shows a w × h content at the
// largest scale (ties: the larger area). Pixels, y down.
AnnotationLayout::Rect largest_free_rect(const AnnotationBoxes& boxes, double w, double h);

// The largest scale, in pixels per mm, at which the extent [lo, hi] (mm in a view plane), grown
// by `margin` of its size on every side, fits in largest_free_rect. 0 for an empty extent.
double content_scale(vec2 lo, vec2 hi, const AnnotationBoxes& boxes, double margin = 0.04);

// `oriented`: an orthographic camera's orientation (eye, target, up, as resolve_camera gives
// it); [lo, hi]: the content's extent in its view plane, in mm along its image right and up
// from its target. Returns it with its target moved in the view plane and its height_mm set so
// that the extent, grown by `margin`, shows at `pixels_per_mm` (≤ content_scale), placed as
// near the free area's centre as the annotations allow. An empty extent: unchanged.
CameraSpec frame_content(const CameraSpec& oriented, vec2 lo, vec2 hi, const AnnotationBoxes& boxes,
                         int width, int height, double pixels_per_mm, double margin = 0.04);

}  // namespace isoink
