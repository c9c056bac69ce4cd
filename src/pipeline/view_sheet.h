// A sheet of views (scene key "sheet", `isoink figure --views`): the scene rendered once per named
// view, the panels laid out in a grid on one page beside one legend, each with its heading and
// orientation marker, all at one scale — every panel's camera fitted to its content at the same
// mm per pixel (the largest at which every panel's content fits), so one scale bar measures
// them all. The volumes load once and the panels share their texture products (strokes sized in
// pixels are the same size in mm at one scale, so they are built once).
#pragma once

#include "io/annotations.h"
#include "pipeline/render_pipeline.h"

#include <string>
#include <vector>

namespace isoink {

struct SheetPanel {
    std::string view;
    AnnotationLayout::Rect rect;  // on the page, pixels (whole numbers)
    RenderProducts products;      // its film, lines, camera and annotations (heading, marker)
};

struct SheetProducts {
    int width = 0, height = 0;
    int columns = 0, rows = 0;
    double pixels_per_mm = 0.0;  // every panel's
    std::vector<SheetPanel> panels;
    Annotations annotations;                 // the page's: legend, scale bar, title and caption
    Camera page_camera{CameraSpec{}, 1, 1};  // the page at the panels' scale (the scale bar's)
    fvec4 background{1.0f};                  // straight linear RGBA, between the panels
};

// The panel grid for `extents` (each view's content in its view plane, mm) on a page whose
// annotations leave `page` free: of the column counts (or the one given, > 0), the one whose
// common scale is largest. `panel_boxes(w, h, i)`: panel i's annotation boxes at that size.
struct SheetLayout {
    int columns = 0, rows = 0;
    double pixels_per_mm = 0.0;
    std::vector<AnnotationLayout::Rect> panels;
};
SheetLayout layout_sheet(const AnnotationLayout::Rect& grid, const std::vector<vec2>& lo,
                         const std::vector<vec2>& hi,
                         const std::function<AnnotationBoxes(int, int, std::size_t)>& panel_boxes,
                         double gap, int columns);

// Renders every panel of `scene.sheet`. `options.overlays_on_film` false: the panels' lines
// and annotations are left for a vector page to draw. Throws InputError when the page is too
// small for its panels.
SheetProducts render_sheet(const Scene& scene, Report& report, const PipelineOptions& options);

// The page as one film: the panels (with their lines and annotations) in their places, their
// frames, and the page's annotations over them (where they went: into `page_layout`).
Film sheet_film(const SheetProducts& sheet, AnnotationLayout* page_layout = nullptr);

// Writes the page: .svg/.pdf as vector text and lines over each panel's image, other formats as
// sheet_film. Atomic.
void write_sheet(const SheetProducts& sheet, const LineStyle& style, const std::string& path);

}  // namespace isoink
