// A figure's annotations drawn with cairo: a legend (a swatch and a line of text per entry), an
// orientation marker with the patient's axes as the camera sees them, a scale bar in mm, a
// title and a caption. Over a film (composited in linear light, like the lines) or into an
// SVG/PDF page as vector text. Text has a light halo so it reads on dark slices and light
// backgrounds alike.
#pragma once

#include "core/camera.h"
#include "render/film.h"

#include <cairo.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace isoink {

enum class Corner { top_left, top_right, bottom_left, bottom_right };

// How a legend entry's swatch shows the way its surface is drawn.
enum class Swatch {
    fill,     // a shell: the square in its colour
    marks,    // a shell with marks on it (strokes, spots, …): the square with three strokes
    outline,  // its contours alone: a line across the square
    dashed,   // its contours dashed
};

struct LegendItem {
    vec3 color{0.0};  // linear RGB: the surface's colour (an outline's: the line's)
    std::string text;
    bool dimmed = false;  // drawn in grey (e.g. an isodose level no dose reaches)
    Swatch swatch = Swatch::fill;
    vec3 mark_color{0.0};  // Swatch::marks: the marks' colour, linear RGB
};

struct Annotations {
    double font_px = 16.0;
    std::vector<LegendItem> legend;  // empty: no legend
    Corner legend_at = Corner::top_right;
    bool orientation = false;
    Corner orientation_at = Corner::bottom_left;
    std::string orientation_note;  // under the marker, e.g. "HFS"
    bool scale_bar = false;
    Corner scale_bar_at = Corner::bottom_right;
    double scale_bar_mm = 0.0;  // 0: a round length near a fifth of the image's width
    std::string title, caption;
};

// Where things were drawn, in pixels (image coordinates, y down), for tests and reports.
struct AnnotationLayout {
    struct Rect {
        double x = 0, y = 0, w = 0, h = 0;
    };
    struct Label {
        std::string text;
        vec2 at{0.0};  // the label's centre
    };
    std::vector<Rect> swatches;  // one per legend item
    vec2 marker_centre{0.0};
    std::vector<Label> axis_labels;   // the orientation marker's: L, R, A, P, S, I as visible
    vec2 bar_from{0.0}, bar_to{0.0};  // the scale bar's ends
    double bar_mm = 0.0;
    std::string bar_label;
};

// Where the annotations go on a width × height page, before any camera is known: the area the
// title and caption leave (`free`), and the boxes of the legend, the orientation marker and the
// scale bar (at its longest, a fifth of the width) in their corners — so a figure's camera can
// fit its content beside them (pipeline/figure_framing.h).
struct AnnotationBoxes {
    AnnotationLayout::Rect free;
    std::optional<AnnotationLayout::Rect> legend, orientation, scale_bar;
    std::vector<std::string> caption_lines;  // the caption broken to fit the width
};
AnnotationBoxes annotation_boxes(const Annotations& a, int width, int height);

// The scale bar's default: the largest 1, 2 or 5 × 10^k mm not over a fifth of `width_mm`.
double round_scale_length(double width_mm);

// Draws onto `cr` (a page `camera.width()` × `camera.height()` pixels). Colours are given to
// cairo as sRGB.
AnnotationLayout draw_annotations(cairo_t* cr, const Annotations& a, const Camera& camera);

// Draws over the film, composited in linear light.
AnnotationLayout draw_annotations_on_film(const Annotations& a, const Camera& camera, Film& film);

// Runs `draw` on a cairo page the film's size and composites what it drew over the film in
// linear light (colours given to cairo as sRGB). `what` names the drawing in errors.
void draw_on_film(Film& film, const std::function<void(cairo_t*)>& draw, const std::string& what);

// Thin grey frames around rectangles (a sheet's panels), in pixels.
void draw_frames(cairo_t* cr, const std::vector<AnnotationLayout::Rect>& rects, double font_px);

}  // namespace isoink
