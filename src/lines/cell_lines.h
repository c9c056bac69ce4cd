// Marching lines in one cell (Burns et al. §3.1): the zero set of f = φ − τ in the cell is its
// marching-cubes triangulation; the second function g (contour, suggestive or plane) is evaluated
// at the triangle vertices, and its zero crossings on the triangle edges give the line's pieces.
// Gradients and Hessians come from the function's smooth reconstruction (lines/line_field.h) at
// the vertex, or, without one, from central differences at the lattice nodes and central
// differences of those (volume/voxel_view.h) interpolated along the lattice edge; either way a
// function of the vertex alone, so two cells sharing an edge agree and their pieces join.
#pragma once

#include "lines/line_types.h"
#include "volume/volume.h"

#include <memory>
#include <vector>

namespace isoink {

class CellLines {
public:
    // The volume and the function's camera must outlive this. Requires dims ≥ 2 on every axis.
    CellLines(const Volume& volume, double isovalue, const LineFunction& function);
    ~CellLines();
    CellLines(CellLines&&) noexcept;

    // Appends the pieces of line in cell c (0 ≤ c < dims − 1); returns how many. Suggestive
    // pieces failing the derivative test are left out, or appended marked `rejected` when
    // `with_rejected` (a trace walks through them to reach the next kept stretch).
    int segments(const ivec3& cell, std::vector<LineSegment>& out,
                 bool with_rejected = false) const;
    // Whether f changes sign over the cell's corners (the cheap first test).
    bool crosses(const ivec3& cell) const;

    // Point evaluations for the gradient-descent probes, in index space: f = φ − τ (trilinear,
    // with the interpolated central-difference gradient) and g (its gradient by central
    // differences of half a cell). Both return 0 gradients where they are undefined.
    double f_at(const vec3& p_index, vec3& gradient_index) const;
    double g_at(const vec3& p_index, vec3& gradient_index) const;
    // The world gradient and Hessian the line functions read at an index-space point (clamped
    // to the lattice): the function's LineField, or interpolated central differences.
    void derivatives(const vec3& p_index, vec3& gradient, mat3& hessian) const;

    const Volume& volume() const { return volume_; }
    const LineFunction& function() const { return function_; }

    class Impl;

private:
    const Volume& volume_;
    LineFunction function_;
    std::unique_ptr<Impl> impl_;
};

// The cells (linear indices of their lowest corners) other than `cell` that hold the triangle
// edge named by the lattice-edge keys k[0], k[1]: the next cells along a line through that point.
int cells_sharing(const std::uint64_t k[2], const ivec3& dims, std::uint64_t cell,
                  std::uint64_t out[2]);

}  // namespace isoink
