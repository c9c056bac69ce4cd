// Drawing extracted lines with cairo: anti-aliased over the film (composited in linear light, so
// PNG and EXR agree), or alone as SVG / PDF in the image's pixel coordinates, which stay sharp at
// any size. Each piece of line gets its stroke from lines/style.h.
#pragma once

#include "core/camera.h"
#include "io/annotations.h"
#include "lines/line_types.h"
#include "lines/style.h"
#include "render/film.h"

#include <cairo.h>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace isoink {

// Splits each polyline into runs of equal stroke, projects them, and strokes them.
void draw_lines_on_film(const std::vector<Polyline>& lines, const LineStyle& style,
                        const Camera& camera, Film& film);

// Writes the lines, atomically; the format follows the extension (.svg or .pdf). `raster` (may
// be null) is embedded beneath them as an sRGB image; `annotations` (may be null) are drawn on
// top as vector text.
void write_vector_lines(const std::vector<Polyline>& lines, const LineStyle& style,
                        const Camera& camera, const std::string& path, const Film* raster = nullptr,
                        const Annotations* annotations = nullptr);

// A view placed on a vector page: its image, lines and annotations in its camera's pixels, drawn
// at `offset` and clipped to the camera's width × height. Pointers may be null (nothing drawn).
struct VectorPanel {
    const Camera* camera = nullptr;
    vec2 offset{0.0};
    const Film* raster = nullptr;
    const std::vector<Polyline>* lines = nullptr;
    const LineStyle* style = nullptr;
    const Annotations* annotations = nullptr;
};

// A width × height page of panels, then `overlay` (may be empty) over them in page pixels;
// written atomically as .svg or .pdf.
void write_vector_page(const std::string& path, int width, int height,
                       const std::vector<VectorPanel>& panels,
                       const std::function<void(cairo_t*)>& overlay = {});

}  // namespace isoink
