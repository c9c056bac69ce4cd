// Drawing extracted lines with cairo: anti-aliased over the film (composited in linear light, so
// PNG and EXR agree), or alone as SVG / PDF in the image's pixel coordinates, which stay sharp at
// any size. Each piece of line gets its stroke from lines/style.h.
#pragma once

#include "core/camera.h"
#include "io/annotations.h"
#include "lines/line_types.h"
#include "lines/style.h"
#include "render/film.h"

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

}  // namespace isoink
