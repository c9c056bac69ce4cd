// The isosurface's own scale, which makes line thresholds free of units and of the grid: the
// median curvedness √((κ1² + κ2²)/2) (Koenderink) at points sampled on the surface, read from
// the same reconstruction as the line functions. Scaling a shape by a factor scales every
// strength (|∇(n̂·v)| by 1/factor, D_w s by 1/factor²) and this median alike, so thresholds
// relative to it serve a phantom, a CT and an MR.
#pragma once

#include "lines/cell_lines.h"
#include "volume/macrocells.h"

#include <cstdint>
#include <vector>

namespace isoink {

struct SurfaceScale {
    double curvedness = 0.0;   // mm⁻¹; the fallback when no sample has curvature (see below)
    int samples = 0;           // points measured
    bool fallback = false;     // no curved sample: curvedness = 2 / the surface box's diagonal
    std::vector<vec3> points;  // the sampled points, world mm (spread over the surface)
};

// Up to `samples` points: marching-cubes vertices (trilinear crossings of lattice edges) of
// cells drawn uniformly from the blocks that span the isovalue, with the seed's sequence
// (deterministic at any thread count). At each, with n̂ = ∇φ/|∇φ| and P = I − n̂n̂ᵀ, the shape
// operator is P H P / |∇φ|, and the curvedness its Frobenius norm over √2 (no eigenvectors).
SurfaceScale surface_scale(const CellLines& cells, const Macrocells& blocks, double isovalue,
                           int samples = 4096, std::uint64_t seed = 1);

}  // namespace isoink
