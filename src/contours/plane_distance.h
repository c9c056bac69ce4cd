// The signed distance to one plane's contours on the field grid's lattice: positive inside by the
// even–odd rule, exact within a band of the edges and ± the band beyond. Edges a contour runs
// along twice in opposite directions — the cut of a keyhole contour that touches itself — part
// nothing and are left out of the distance (the crossings of the two cancel).
#pragma once

#include "contours/planar_contours.h"

#include <vector>

namespace isoink {

// nx × ny samples, x fastest, at (i·sx, j·sy) in the plane's coordinates.
std::vector<float> plane_distance_image(const ContourPlane& plane, int nx, int ny, double sx,
                                        double sy, double band);

}  // namespace isoink
