// Drawing extracted lines with cairo: anti-aliased over the film (composited in linear light, so
// PNG and EXR agree), or alone as SVG / PDF in the image's pixel coordinates, which stay sharp at
// any size.
#pragma once

#include <string>
#include <vector>

#include "core/camera.h"
#include "lines/line_types.h"
#include "render/film.h"

namespace isoink {

struct LineStroke {
    bool omit = false;
    double width_px = 1.5;
    vec3 color{0.0};                 // linear RGB
    std::vector<double> dash_px;     // empty: solid
};

struct LineStyle {
    LineStroke visible;
    LineStroke hidden{true, 1.0, vec3(0.35), {4.0, 3.0}};
    double min_length_px = 0.0;      // drop polylines shorter than this on screen
};

// Splits each polyline into runs of equal visibility, projects them, and strokes them.
void draw_lines_on_film(const std::vector<Polyline>& lines, const LineStyle& style, const Camera& camera, Film& film);

// Writes the lines alone, atomically; the format follows the extension (.svg or .pdf).
void write_vector_lines(const std::vector<Polyline>& lines, const LineStyle& style, const Camera& camera,
                        const std::string& path);

}  // namespace isoink
