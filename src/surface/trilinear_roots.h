// Exact crossings of the trilinear interpolant of one cell along a ray segment. Along the ray the
// interpolant is a cubic in t; splitting the segment at the roots of its derivative leaves
// monotone pieces, each holding at most one root, which is bracketed and refined
// (Marmitt, Kleer, Wald, Friedrich, Slusallek, "Fast and accurate ray-voxel intersection
// techniques for iso-surface ray tracing", 2004).
#pragma once

#include "core/math.h"

namespace isoink {

// A cell's corner values less the isovalue (corner order: bit 0 → +i, bit 1 → +j, bit 2 → +k),
// and a ray segment in the cell's local coordinates: u(s) = entry + s·dir, s ∈ [0, s_max].
struct CellSegment {
    double v[8];
    vec3 entry;
    vec3 dir;
    double s_max;
};

// Coefficients of f(s) = c[0] + c[1] s + c[2] s² + c[3] s³, the interpolant along the segment.
void cell_cubic(const CellSegment& seg, double c[4]);

// Finds the sign changes of f along the segment, nearest first. `positive` holds the sign
// (f ≥ 0) at s = 0 on entry, carried from the previous cell so no crossing on a shared face is
// lost or counted twice, and the sign at s_max on return. Writes up to 3 roots (s values) and
// returns how many; `rising` (optional) tells whether f goes from negative to non-negative.
// Signs come from the convex-combination form of the interpolant, so a cell whose corners are
// all on one side never reports a root inside it; when the sign carried in is the other side (the
// previous cell's rounding at a shared face whose samples are exactly the isovalue), it reports
// the crossing at s = 0, so that no crossing is lost between two cells. Refinement is bracketed
// with a fixed iteration bound.
int cell_roots(const CellSegment& seg, bool& positive, double roots[3], bool rising[3] = nullptr);

}  // namespace isoink
