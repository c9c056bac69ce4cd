// Every line family described once: its name (in scenes, style rules and reports), the second
// function g whose zero set meets the isosurface f = φ − τ = 0, what g needs (the view, the
// radial curvature), whether it can be traced from seeds, and its default style. Marching lines
// (cell_lines), the searches, the scene parser and docs/scene.md read this table.
#pragma once

#include "core/math.h"
#include "lines/line_types.h"

#include <string>
#include <string_view>
#include <vector>

namespace isoink {

// The fields at a point of the isosurface from which a family's g is computed.
struct LinePoint {
    vec3 p{0.0};     // world mm
    vec3 n{0.0};     // unit normal n̂ = −∇φ/|∇φ| (families that need it)
    vec3 v{0.0};     // unit view vector toward the eye (families with a camera)
    double s = 0.0;  // s = κ_r |w|² = −wᵀHw/|∇φ| (families that need the radial curvature)
};

struct LineFamily {
    LineType type;
    const char* name;      // "contour", …: style rules' `type`, reports
    const char* enabled;   // the `lines` key that draws it
    const char* g_text;    // g, for the docs
    bool needs_normal;     // g uses n̂ (where ∇φ = 0, g is 0: no line)
    bool needs_camera;     // g uses the view vector
    bool needs_radial;     // g uses s (second derivatives at every vertex)
    bool derivative_test;  // pieces are kept only where DeCarlo's D_w s test passes
    bool seedable;         // traced from seeds in animations (else brute force every frame)
    const char* style;     // its default style, for the docs
    double (*g)(const LinePoint&, const LineFunction&);
};

const std::vector<LineFamily>& line_families();
const LineFamily& line_family(LineType t);
const LineFamily* find_line_family(std::string_view name);
// "\"contour\", \"suggestive\" or \"plane\"": the names for error messages.
std::string line_family_names();
// The family table of docs/scene.md.
std::string line_families_markdown();

}  // namespace isoink
