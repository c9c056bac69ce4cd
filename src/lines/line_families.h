// Every line family described once: its name (in scenes, style rules and reports), the second
// function g whose zero set meets the isosurface f = φ − τ = 0, what g needs (the view, the
// radial curvature), whether it can be traced from seeds, its default style, and its keys in the
// scene's `lines` object: how they are read, when they draw the family, and the line functions
// they make. Adding a family is its row, its g and its test: marching lines (cell_lines), the
// searches, the scene parser, the pipeline's line stages and docs/scene.md read this table.
#pragma once

#include "core/math.h"
#include "lines/line_family_options.h"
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

// One of a family's keys in the scene's `lines` object, for docs/scene.md.
struct LineFamilyKey {
    const char* name;
    const char* type;
    const char* fallback;  // its default
    const char* meaning;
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
    // Its keys: described, read from the scene's `lines` object, and whether they draw it.
    std::vector<LineFamilyKey> keys;
    void (*read)(LineKeyReader&, LineFamilyOptions&);
    bool (*drawn)(const LineFamilyOptions&);
    // Its strengths are relative to the surface's scale (lines/surface_scale.h), which the line
    // setup then measures.
    bool relative;
    // Appends its line functions for one surface and view (the camera, the scale).
    void (*make)(const LineFamilyOptions&, const LineFamilyContext&, std::vector<LineFunction>&);
};

const std::vector<LineFamily>& line_families();
const LineFamily& line_family(LineType t);
const LineFamily* find_line_family(std::string_view name);
// "\"contour\", \"suggestive\" or \"plane\"": the names for error messages.
std::string line_family_names();
// The family table of docs/scene.md, and the table of the families' keys.
std::string line_families_markdown();
std::string line_family_keys_markdown();

// Over every row: read the families' keys; whether any family is drawn; their line functions,
// in table order (a family's functions in its own order: cutting planes by index).
void read_line_families(LineKeyReader& keys, LineFamilyOptions& out);
bool any_line_family_drawn(const LineFamilyOptions& o);
std::vector<LineFunction> line_functions(const LineFamilyOptions& o, const LineFamilyContext& c);
// What a surface's line setup must provide whatever the view: the surface's scale, when a drawn
// family's strengths are relative to it; the smoothed field's second derivatives and normal, when
// a function reads them (suggestive contours, interior flags on contours, contour confirmation).
bool line_families_need_scale(const LineFamilyOptions& o);
bool line_functions_read_smoothed(const LineFamilyOptions& o, bool interior);

}  // namespace isoink
