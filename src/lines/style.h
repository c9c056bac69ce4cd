// Line style: each piece of line (between two consecutive polyline points) gets a stroke — the
// visible or hidden stroke of the style, then every rule whose conditions all hold, in order,
// each overriding the stroke keys it sets (so the last matching rule wins a key). Conditions
// and their meaning are in docs/scene.md (`lines.style.rules`).
#pragma once

#include "core/math.h"
#include "lines/line_types.h"

#include <optional>
#include <utility>
#include <vector>

namespace isoink {

struct LineStroke {
    bool omit = false;
    double width_px = 1.5;
    vec3 color{0.0};              // linear RGB
    std::vector<double> dash_px;  // empty: solid
    double opacity = 1.0;         // the piece's fade (Polyline::fade), in eighths
    bool operator==(const LineStroke&) const = default;
};

// A style rule: conditions (unset matches anything) and the stroke keys it overrides.
struct StyleRule {
    std::optional<LineType> type;
    std::optional<int> surface;
    std::optional<bool> interior;  // contours with s < 0 at both ends (needs radial evaluation)
    std::optional<bool> visible;
    std::optional<int> plane;       // cutting-plane lines of this plane
    std::optional<int> side_plane;  // with side_positive: which side of a cutting plane
    bool side_positive = true;
    std::optional<double> shorter_than_px;  // pieces of polylines shorter than this on screen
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

// The piece of polyline from point i to point j (j = i + 1, or 0 closing a loop), with the
// on-screen length of its whole polyline.
struct StylePiece {
    const Polyline* line = nullptr;
    std::size_t i = 0, j = 1;
    double length_px = 0.0;
    // A piece whose ends disagree counts as visible (a line is not cut short at the change).
    bool visible() const { return line->visible[i] || line->visible[j]; }
};

// The polyline's length on screen, pixels.
double screen_length(const Polyline& line, const Camera& camera);

// Whether every condition of the rule holds for the piece.
bool rule_matches(const StyleRule& rule, const StylePiece& piece, const LineStyle& style);
// The piece's stroke: visible or hidden, then each matching rule in order; its opacity is the
// mean fade of the piece's ends rounded up to eighths (so few distinct strokes are drawn).
LineStroke stroke_for(const StylePiece& piece, const LineStyle& style);

// Calls f(piece, stroke) for every piece of every polyline the style draws at all (two points or
// more, not shorter on screen than min_length_px), in order; the stroke may still be omitted.
template <class F>
void for_each_piece(const std::vector<Polyline>& lines, const LineStyle& style,
                    const Camera& camera, F&& f) {
    for (const Polyline& l : lines) {
        const std::size_t n = l.points.size();
        if (n < 2) continue;
        const double length = screen_length(l, camera);
        if (length < style.min_length_px) continue;
        const std::size_t pieces = l.closed ? n : n - 1;
        for (std::size_t i = 0; i < pieces; ++i) {
            const StylePiece p{&l, i, (i + 1) % n, length};
            f(p, stroke_for(p, style));
        }
    }
}

}  // namespace isoink
