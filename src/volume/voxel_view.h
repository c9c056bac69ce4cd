// Typed, non-owning access to a volume's samples for hot loops: corner values of a cell,
// trilinear values, central-difference gradients and Hessians in index space (the line
// functions' derivatives; FieldProbe in kernels.h has the smooth kernels).
// Which is which: FieldProbe with Kernel::trilinear and VoxelView define the same value and
// gradient (trilinear interpolation of the samples and of their central differences; the
// raycaster's normals); they differ only in the Hessian, on purpose. VoxelView interpolates the
// voxels' central-difference Hessians (continuous across cells, which the suggestive contours'
// D_w s test needs), FieldProbe differentiates its interpolated gradient (what a probe of
// "trilinear" curvature reports, as gage's tent kernel does). Both are exact for quadratics
// away from the border (VoxelView.AgreesWithTheTrilinearFieldProbe).
#pragma once

#include "volume/volume.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace isoink {

// Corner order of a cell: bit 0 → +i, bit 1 → +j, bit 2 → +k.
template <class T>
class VoxelView {
public:
    explicit VoxelView(const Volume& v)
        : s_(v.samples<T>()), d_(v.dims()), sy_(std::size_t(d_.x)), sz_(std::size_t(d_.x) * d_.y) {}

    const ivec3& dims() const { return d_; }
    double at(int i, int j, int k) const { return double(s_[i + sy_ * j + sz_ * k]); }

    // The 8 corner samples of cell c (0 ≤ c < dims − 1).
    void cell(const ivec3& c, double v[8]) const {
        const T* p = s_ + c.x + sy_ * c.y + sz_ * c.z;
        v[0] = double(p[0]);
        v[1] = double(p[1]);
        v[2] = double(p[sy_]);
        v[3] = double(p[sy_ + 1]);
        v[4] = double(p[sz_]);
        v[5] = double(p[sz_ + 1]);
        v[6] = double(p[sz_ + sy_]);
        v[7] = double(p[sz_ + sy_ + 1]);
    }

    // The cell holding an index-space point, clamped to the volume; `local` gets the point's
    // coordinates in that cell, in [0, 1]. Requires dims ≥ 2 on every axis.
    ivec3 locate(const vec3& p_index, vec3& local) const {
        ivec3 c;
        for (int a = 0; a < 3; ++a) {
            // Comparisons, not fmin/fmax (library calls without -ffast-math); NaN goes to 0.
            const double lo = p_index[a] > 0.0 ? p_index[a] : 0.0, top = double(d_[a] - 1);
            const double x = lo < top ? lo : top;
            c[a] = std::min(int(x), d_[a] - 2);
            local[a] = x - c[a];
        }
        return c;
    }

    // Trilinear value at an index-space point (clamped to the volume).
    double value(const vec3& p_index) const {
        vec3 u;
        double v[8];
        cell(locate(p_index, u), v);
        return trilinear(v, u);
    }

    // Central-difference gradient at a voxel (one-sided at the border), index units.
    vec3 voxel_gradient(int i, int j, int k) const {
        auto diff = [&](int a) {
            ivec3 lo(i, j, k), hi(i, j, k);
            lo[a] = std::max(lo[a] - 1, 0);
            hi[a] = std::min(hi[a] + 1, d_[a] - 1);
            if (hi[a] == lo[a]) return 0.0;
            return (at(hi.x, hi.y, hi.z) - at(lo.x, lo.y, lo.z)) / double(hi[a] - lo[a]);
        };
        return vec3(diff(0), diff(1), diff(2));
    }

    // Central-difference gradients at the 8 corners, interpolated trilinearly (index units).
    vec3 gradient(const vec3& p_index) const {
        vec3 u;
        const ivec3 c = locate(p_index, u);
        auto at_voxel = [&](int i, int j, int k) { return voxel_gradient(i, j, k); };
        bool interior = true;
        for (int a = 0; a < 3; ++a) interior = interior && c[a] >= 1 && c[a] + 3 <= d_[a];
        if (!interior) return interpolate_cell<vec3>(c, u, at_voxel);
        // No corner's differences reach the border: fixed offsets, the same arithmetic as
        // voxel_gradient's (hence the same bits), without its clamps.
        const T* p0 = s_ + c.x + sy_ * c.y + sz_ * c.z;
        const std::ptrdiff_t y = std::ptrdiff_t(sy_), z = std::ptrdiff_t(sz_);
        return interpolate_cell<vec3>(c, u, [&](int i, int j, int k) {
            const T* q = p0 + (i - c.x) + y * (j - c.y) + z * (k - c.z);
            return vec3((double(q[1]) - double(q[-1])) / 2.0, (double(q[y]) - double(q[-y])) / 2.0,
                        (double(q[z]) - double(q[-z])) / 2.0);
        });
    }

    // Σ w_n f(corner n) over the corners of the cell holding p_index, with trilinear weights.
    template <class R, class F>
    R interpolate(const vec3& p_index, F f) const {
        vec3 u;
        const ivec3 c = locate(p_index, u);
        return interpolate_cell<R>(c, u, f);
    }

    // The same over cell c at local coordinates u.
    template <class R, class F>
    R interpolate_cell(const ivec3& c, const vec3& u, F f) const {
        R sum(0.0);
        for (int n = 0; n < 8; ++n) {
            const double w = ((n & 1) ? u.x : 1.0 - u.x) * ((n & 2) ? u.y : 1.0 - u.y) *
                             ((n & 4) ? u.z : 1.0 - u.z);
            sum += w * f(c.x + (n & 1), c.y + ((n >> 1) & 1), c.z + ((n >> 2) & 1));
        }
        return sum;
    }

    // The trilinear value at an index-space point and its exact gradient (index units): the
    // interpolant's own derivative, for walks that must agree with the value.
    double value_and_gradient(const vec3& p_index, vec3& g) const {
        vec3 u;
        double v[8];
        cell(locate(p_index, u), v);
        const double x00 = v[0] + (v[1] - v[0]) * u.x, x10 = v[2] + (v[3] - v[2]) * u.x;
        const double x01 = v[4] + (v[5] - v[4]) * u.x, x11 = v[6] + (v[7] - v[6]) * u.x;
        const double y0 = x00 + (x10 - x00) * u.y, y1 = x01 + (x11 - x01) * u.y;
        const double dx00 = v[1] - v[0], dx10 = v[3] - v[2], dx01 = v[5] - v[4], dx11 = v[7] - v[6];
        const double dx0 = dx00 + (dx10 - dx00) * u.y, dx1 = dx01 + (dx11 - dx01) * u.y;
        g.x = dx0 + (dx1 - dx0) * u.z;
        g.y = (x10 - x00) + ((x11 - x01) - (x10 - x00)) * u.z;
        g.z = y1 - y0;
        return y0 + (y1 - y0) * u.z;
    }

    // Central differences of the central-difference gradients at a voxel (one-sided at the
    // border), symmetrised; index units.
    mat3 voxel_hessian(int i, int j, int k) const {
        mat3 h(0.0);
        for (int a = 0; a < 3; ++a) {
            ivec3 lo(i, j, k), hi(i, j, k);
            lo[a] = std::max(lo[a] - 1, 0);
            hi[a] = std::min(hi[a] + 1, d_[a] - 1);
            if (hi[a] == lo[a]) continue;
            h[a] = (voxel_gradient(hi.x, hi.y, hi.z) - voxel_gradient(lo.x, lo.y, lo.z)) /
                   double(hi[a] - lo[a]);
        }
        return 0.5 * (h + glm::transpose(h));  // column a = ∂g/∂x_a
    }

    // Voxel Hessians interpolated trilinearly at an index-space point (index units), so two
    // cells sharing a face agree on it.
    mat3 hessian(const vec3& p_index) const {
        return interpolate<mat3>(p_index,
                                 [&](int i, int j, int k) { return voxel_hessian(i, j, k); });
    }

    // Trilinear interpolation of corner values v at local coordinates u ∈ [0, 1]³, written as a
    // convex combination so that one-signed corners give a value of the same sign.
    // Two SSE2 lanes, (x0, x2) then (x1, x3), each with the scalar lerps' operations:
    //   x0 = v0 + (v1 − v0) u_x, x1 = v2 + (v3 − v2) u_x, x2 = v4 + …, x3 = v6 + …,
    //   y0 = x0 + (x1 − x0) u_y, y1 = x2 + (x3 − x2) u_y, value = y0 + (y1 − y0) u_z.
    static double trilinear(const double v[8], const vec3& u) {
        using pair = double __attribute__((vector_size(16)));
        const pair a = {v[0], v[4]}, b = {v[1], v[5]}, c = {v[2], v[6]}, d = {v[3], v[7]};
        const pair x02 = a + (b - a) * u.x, x13 = c + (d - c) * u.x;
        const pair y = x02 + (x13 - x02) * u.y;
        return y[0] + (y[1] - y[0]) * u.z;
    }

private:
    const T* s_;
    ivec3 d_;
    std::size_t sy_, sz_;
};

}  // namespace isoink
