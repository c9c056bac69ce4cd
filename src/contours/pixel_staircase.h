// Contours traced along the edges of image pixels. A planning system that rasterises a ROI and
// exports its pixels' boundary (the shared MCsquare prostate's bladder, on its CT's 1.8 mm
// pixels) gives polygons whose every edge runs along one of two perpendicular directions, a
// whole number of pixels long: a staircase. Reconstructed as drawn, the steps of every plane
// stand on the surface as a waffle. The anatomy's boundary passes through the middles of those
// edges — on a run of equal steps exactly, the straight line the steps approximate — so such a
// polygon is replaced by the polygon through its edges' midpoints (collinear edges joined
// first, so a tread of several pixels is one edge; where two edges of three steps or more meet,
// the corner is the contour's own and kept), then smoothed along its length by a Gaussian of
// one step, which removes what is left of the steps and rounds a true corner by about as much,
// and moved along its normals to keep the traced area. A polygon drawn by hand or from a smooth
// surface, a rectangle (a few long edges) and a keyhole contour (it touches itself) are left as
// drawn (docs/structures.md).
#pragma once

#include "contours/planar_contours.h"

#include <vector>

namespace isoink {

// True when `polygon` (closed, first point not repeated) is a pixel staircase: at least 12
// edges once collinear ones are joined, 95 % of them within 0.5° of a lattice's axes or its
// diagonals (some exports cut each outer corner), a quarter of them as short as the shortest
// (within 2 %: one step), the edges 8 steps long or less on average, that step under a quarter
// of the polygon's equivalent diameter, and the polygon not touching itself.
bool is_pixel_staircase(const std::vector<vec2>& polygon);

// The polygon through the middles of its edges and its own corners, smoothed, with the traced
// polygon's area; a point every step.
std::vector<vec2> smoothed_staircase(const std::vector<vec2>& polygon);

// Replaces each pixel staircase of the plane by smoothed_staircase; returns how many.
int smooth_pixel_staircases(ContourPlane& plane);

}  // namespace isoink
