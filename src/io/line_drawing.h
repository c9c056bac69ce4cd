// Drawing extracted lines with cairo: anti-aliased over the film (composited in linear light, so
// PNG and EXR agree), or alone as SVG / PDF in the image's pixel coordinates, which stay sharp at
// any size. Each piece of line gets its stroke from the style: the visible or hidden stroke, then
// every rule whose conditions it meets, in order, overriding what that rule sets.
#pragma once

#include "core/camera.h"
#include "lines/line_types.h"
#include "render/film.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace isoink {

struct LineStroke {
    bool omit = false;
    double width_px = 1.5;
    vec3 color{0.0};              // linear RGB
    std::vector<double> dash_px;  // empty: solid
    bool operator==(const LineStroke&) const = default;
};

// A style rule: conditions (unset matches anything) and the stroke keys it overrides.
struct StyleRule {
    std::optional<LineType> type;
    std::optional<int> surface;
    std::optional<bool> interior;  // contours with s < 0 (needs radial evaluation)
    std::optional<bool> visible;
    std::optional<int> plane;       // cutting-plane lines of this plane
    std::optional<int> side_plane;  // with side_positive: which side of a cutting plane
    bool side_positive = true;
    std::optional<double> shorter_than_px;  // polylines shorter than this on screen
    std::optional<bool> omit;
    std::optional<double> width_px;
    std::optional<vec3> color;
    std::optional<std::vector<double>> dash_px;
};

struct LineStyle {
    LineStroke visible;
    LineStroke hidden{true, 1.0, vec3(0.35), {4.0, 3.0}};
    double min_length_px = 0.0;  // drop polylines shorter than this on screen
    std::vector<StyleRule> rules;
    std::vector<std::pair<vec3, double>> planes;  // the scene's cutting planes, for side rules

    // Whether any rule asks about interior contours (then s must be evaluated on contours).
    bool uses_interior() const;
    // Whether hidden and visible pieces can be drawn differently (else visibility is not needed).
    bool uses_visibility() const;
};

// Splits each polyline into runs of equal stroke, projects them, and strokes them.
void draw_lines_on_film(const std::vector<Polyline>& lines, const LineStyle& style,
                        const Camera& camera, Film& film);

// Writes the lines alone, atomically; the format follows the extension (.svg or .pdf).
void write_vector_lines(const std::vector<Polyline>& lines, const LineStyle& style,
                        const Camera& camera, const std::string& path);

}  // namespace isoink
