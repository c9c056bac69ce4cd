// What the line stages share: the line families, the second function whose zero set meets the
// isosurface, segments as extracted from cells, and polylines as drawn.
#pragma once

#include "core/camera.h"

#include <cstdint>
#include <vector>

namespace isoink {

// Burns et al. §4.1: contours (n·v = 0), suggestive contours (s = 0 with the derivative test),
// and intersections with cutting planes; and the terminator of a directional light (n·l = 0),
// which parts the lit side of the surface from the unlit.
enum class LineType { contour, suggestive, plane, terminator };
const char* line_type_name(LineType t);  // the family table's name (line_families.h)

// The second function g whose zero set meets f = φ − τ = 0:
//   contour     g = n̂·v, n̂ = −∇φ/|∇φ|, v the unit view vector toward the eye;
//   suggestive  g = s = −wᵀ H w / |∇φ| = κ_r |w|², w = v − (n̂·v) n̂ the view vector in the tangent
//               plane (DeCarlo et al.'s radial curvature), kept where D_w s > ε on front faces and
//               D_w s < −ε on back faces. Burns et al.'s eq. 4, s = ∇(n̂·v)·v, adds the term
//               −(n̂·v) n̂ᵀ H w / |∇φ|, which vanishes only where |∇φ| is constant across the
//               surface (on the demo's convex ellipsoidal target it made 3 false segments where
//               κ_r makes none), so isoink uses the radial curvature itself;
//   plane       g = x·normal − offset.
struct LineFunction {
    LineType kind = LineType::contour;
    const Camera* camera = nullptr;  // contour, suggestive, and s for interior flags
    vec3 normal{0, 0, 1};            // plane: its unit normal; terminator: unit, toward the light
    double offset_mm = 0.0;          // plane
    double epsilon = 0.0;            // suggestive: threshold on |D_w s|, mm⁻²
    bool radial = false;             // contour: also evaluate s at each point (interior flags)
    int plane = -1;                  // plane: its index in the scene, carried to the polylines
    // Where n̂ and s come from: a smooth reconstruction (lines/line_field.h), or, when null, the
    // papers' central differences at the lattice nodes interpolated along the cell edges.
    const class LineField* field = nullptr;
    // contour, with a smoothed field: pieces where |n̂_σ·v| of the smoothed field's normal
    // exceeds this at an end are unconfirmed (strength −1): the rims of bumps finer than the
    // scale. 1: none.
    double confirm = 1.0;
};

// A piece of line inside one cell: its endpoints lie on triangle edges of the cell's
// marching-cubes triangulation, each named by the pair of lattice-edge keys the triangle edge
// joins, so pieces from neighbouring cells meet exactly.
struct LineSegment {
    std::uint64_t key_a[2], key_b[2];
    vec3 a, b;
    float s_a = 0.0f, s_b = 0.0f;  // s at the endpoints when evaluated (LineFunction::radial)
    // The piece's strength (DeCarlo et al. 2004): for suggestive contours D_w s on the piece's
    // triangle, signed so that the derivative test passes where it exceeds ε (mm⁻²); for the
    // other families |∇g| along the triangle (contours: how fast n̂·v turns across the line, mm⁻¹).
    float strength = 0.0f;
    std::uint64_t cell = 0;  // the cell's linear index (of its lowest corner)
    bool rejected = false;   // suggestive: fails the derivative test (kept only for tracing)
};

struct Polyline {
    std::vector<vec3> points;   // world mm
    std::vector<bool> visible;  // per point, filled by the visibility pass (all true before)
    std::vector<float> radial;  // per point s (contours with radial evaluation), else empty
    // Per point: the strength of the piece that reached it (LineSegment::strength), made
    // relative to the surface's scale by the lines stage (lines/hysteresis.h); and the opacity
    // fading gives it (empty: 1).
    std::vector<float> strength;
    std::vector<float> fade;
    bool closed = false;  // a loop: the last point joins the first
    int surface = -1;     // the scene surface it was extracted from (set by the caller)
    LineType type = LineType::contour;
    int plane = -1;  // cutting-plane lines: the plane's index
};

struct LineCounters {
    std::uint64_t cells_visited = 0, segments = 0, open_ends = 0;
    std::uint64_t seed_cells = 0, probes = 0, probe_hits = 0;  // seeded search only
};

// Chains segments into polylines (loops, or open curves whose ends lie on the volume boundary or,
// for suggestive contours, where the derivative test stops them). Deterministic for a given
// segment order.
std::vector<Polyline> chain_segments(const std::vector<LineSegment>& segments,
                                     std::uint64_t* open_ends = nullptr);

}  // namespace isoink
