// Fading and hysteresis on line strength (DeCarlo et al. 2004, "Interactive rendering of
// suggestive contours with temporal coherence"): each piece's strength, made relative to the
// surface's own scale (lines/surface_scale.h), sets its opacity, and a stretch of line is kept
// only when it holds a long enough strong part, as Canny's hysteresis keeps an edge: weak parts
// joined to a strong one stay, speckle goes.
#pragma once

#include "core/camera.h"
#include "lines/line_types.h"

#include <cstdint>
#include <vector>

namespace isoink {

// Strength thresholds of one family, relative (see relative_strength).
struct StrengthRule {
    double low = 0.0;   // pieces weaker than this are dropped
    double high = 0.0;  // pieces at least this strong are strong; opacity ramps low → high
};

struct Hysteresis {
    StrengthRule contour, suggestive;
    double length_px = 0.0;  // a run is kept when a strong stretch of it is this long on screen
    bool fade = true;        // opacity follows strength (else every kept piece is opaque)
};

struct HysteresisCounters {
    std::uint64_t runs = 0, runs_kept = 0;
};

// Divides each contour's and suggestive contour's per-point strength by the surface's scale:
// contours by its curvedness κ (|∇(n̂·v)| / κ), suggestive contours by κ² (D_w s / κ²).
void relative_strength(std::vector<Polyline>& lines, double curvedness);

// Splits every contour and suggestive contour into runs of pieces at least `low` strong (a
// piece's strength: the mean of its ends'), keeps the runs whose longest stretch of strong
// pieces is at least length_px long on screen, and sets each kept point's fade. Lines of other
// families, and lines without strengths, pass unchanged. Deterministic; order kept.
std::vector<Polyline> apply_hysteresis(std::vector<Polyline> lines, const Hysteresis& h,
                                       const Camera& camera,
                                       HysteresisCounters* counters = nullptr);

}  // namespace isoink
