// How a line drawing reads, measured on what is drawn (after style rules, min_length_px and
// visibility): ink, the share of short pieces, and coherence under a small turn of the camera.
#pragma once

#include "core/camera.h"
#include "lines/line_types.h"
#include "lines/style.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace isoink {

struct DrawingMetrics {
    double drawn_length_px = 0.0;
    // Σ length × width × opacity over drawn pieces, over the image's area: the share of the
    // image the lines cover (overlaps counted twice).
    double ink = 0.0;
    std::uint64_t runs = 0;        // maximal runs of consecutive drawn pieces of a polyline
    std::uint64_t short_runs = 0;  // runs shorter than short_px on screen
    double short_share = 0.0;      // share of the drawn length in those runs
};

DrawingMetrics drawing_metrics(const std::vector<Polyline>& lines, const LineStyle& style,
                               const Camera& camera, double short_px = 10.0);

// The drawn pieces of lines, as world-space segments.
std::vector<std::pair<vec3, vec3>> drawn_segments(const std::vector<Polyline>& lines,
                                                  const LineStyle& style, const Camera& camera);

// The share of `points` within radius_mm of some segment (object space).
double share_near(const std::vector<vec3>& points,
                  const std::vector<std::pair<vec3, vec3>>& segments, double radius_mm);

struct Coherence {
    double share = 0.0;   // drawn vertices of either frame near a drawn line of the other
    double chance = 0.0;  // the same share for points spread over the surface instead
    std::uint64_t vertices = 0;
    double radius_mm = 0.0;
};

// Coherence between two frames' drawn segments: the share of the ends of each frame's drawn
// segments within radius_mm of the other frame's, both ways pooled; chance: the mean share of
// `surface_points` (spread over the surface) near either frame's segments.
Coherence coherence(const std::vector<std::pair<vec3, vec3>>& a,
                    const std::vector<std::pair<vec3, vec3>>& b,
                    const std::vector<vec3>& surface_points, double radius_mm);

}  // namespace isoink
