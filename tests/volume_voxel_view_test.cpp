// The line functions' derivatives in VoxelView against closed forms: central differences are
// exact for quadratics away from the border, and the trilinear gradient is the interpolant's own.
#include "core/random.h"
#include "volume/kernels.h"
#include "volume/voxel_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace isoink {
namespace {

Volume quadratic(int n) {
    Grid g;
    g.dims = ivec3(n);
    Volume v(g, SampleType::float64);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) v.set_value(i, j, k, i * i + 2.0 * i * j + 3.0 * k * k);
    return v;
}

TEST(VoxelView, HessiansOfAQuadraticAreExactInside) {
    const Volume v = quadratic(8);
    const VoxelView<double> view(v);
    const mat3 truth(2, 2, 0, 2, 0, 0, 0, 0, 6);  // columns; symmetric
    for (int k = 2; k < 6; ++k)
        for (int i = 2; i < 6; ++i) {
            const mat3 h = view.voxel_hessian(i, 3, k);
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) EXPECT_NEAR(h[a][b], truth[a][b], 1e-12);
        }
    const mat3 h = view.hessian(vec3(3.3, 2.7, 4.1));  // interpolated between exact ones
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) EXPECT_NEAR(h[a][b], truth[a][b], 1e-12);
}

TEST(VoxelView, TrilinearGradientIsTheInterpolantsDerivative) {
    const Volume v = quadratic(6);
    const VoxelView<double> view(v);
    const vec3 p(1.3, 2.6, 3.2);
    vec3 g;
    const double f = view.value_and_gradient(p, g);
    EXPECT_DOUBLE_EQ(f, view.value(p));
    const double h = 1e-6;
    for (int a = 0; a < 3; ++a) {
        vec3 lo = p, hi = p;
        lo[a] -= h;
        hi[a] += h;
        EXPECT_NEAR(g[a], (view.value(hi) - view.value(lo)) / (2 * h), 1e-6) << a;
    }
}

// The two trilinear reconstructions (voxel_view.h says which is which): the same value and
// gradient everywhere, on random samples and on an anisotropic rotated grid; the same Hessian
// where both are exact (a quadratic, away from the border).
TEST(VoxelView, AgreesWithTheTrilinearFieldProbe) {
    Grid g;
    g.dims = ivec3(9, 7, 8);
    g.spacing = vec3(0.7, 1.3, 2.5);
    const double c = std::cos(0.4), s = std::sin(0.4);
    g.direction = mat3(vec3(c, s, 0), vec3(-s, c, 0), vec3(0, 0, 1));
    Volume v(g, SampleType::float32);
    std::uint64_t state = 99;
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 7; ++j)
            for (int i = 0; i < 9; ++i) v.set_value(i, j, k, unit_double(splitmix64(state)) * 40);
    const VoxelView<float> view(v);
    const FieldProbe probe(v, Kernel::trilinear);
    for (int n = 0; n < 200; ++n) {
        const vec3 p(unit_double(splitmix64(state)) * 8, unit_double(splitmix64(state)) * 6,
                     unit_double(splitmix64(state)) * 7);
        const Derivatives d = probe.at_index(p);  // index units, as VoxelView's
        EXPECT_NEAR(d.value, view.value(p), 1e-12 * 40) << n;
        const vec3 gi = view.gradient(p);
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(d.gradient[a], gi[a], 1e-12 * 40) << n << " " << a;
        // And in the world, through each one's own mapping.
        const vec3 gw = g.gradient_to_world(gi), pw = probe.at_world(g.index_to_world(p)).gradient;
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(pw[a], gw[a], 1e-9 * 40) << n << " " << a;
    }
    const Volume q = quadratic(8);
    const VoxelView<double> qv(q);
    const FieldProbe qp(q, Kernel::trilinear);
    for (const vec3 p : {vec3(2.3, 3.1, 2.8), vec3(3.5, 4.25, 4.9), vec3(4.0, 3.0, 2.0)}) {
        const mat3 a = qv.hessian(p), b = qp.at_index(p).hessian;
        for (int r = 0; r < 3; ++r)
            for (int col = 0; col < 3; ++col) EXPECT_NEAR(a[col][r], b[col][r], 1e-9) << p.x;
    }
}

// The gradient's interior path (fixed offsets, no clamps) gives the general path's bits, and the
// border path still clamps: random points over the whole lattice, a few on its faces and
// outside, float and integer samples.
template <class T>
void expect_gradient_paths_agree(SampleType type) {
    Grid g;
    g.dims = ivec3(7, 5, 9);
    Volume v(g, type);
    std::uint64_t state = 7;
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i)
                v.set_value(i, j, k, std::floor(1000.0 * unit_double(splitmix64(state))) - 300.0);
    const VoxelView<T> view(v);
    int interior = 0;
    for (int n = 0; n < 4000; ++n) {
        vec3 p;
        for (int a = 0; a < 3; ++a)
            p[a] = -0.5 + (g.dims[a] + 0.0) * unit_double(splitmix64(state));
        if (n % 10 == 0) p.x = std::floor(p.x);  // on a lattice plane
        const vec3 fast = view.gradient(p);
        const vec3 general = view.template interpolate<vec3>(
            p, [&](int i, int j, int k) { return view.voxel_gradient(i, j, k); });
        for (int a = 0; a < 3; ++a) ASSERT_EQ(fast[a], general[a]) << n << " axis " << a;
        interior += p.x > 1 && p.x < 5 && p.y > 1 && p.y < 3 && p.z > 1 && p.z < 7;
    }
    EXPECT_GT(interior, 200);  // both paths were taken
}

TEST(VoxelView, GradientsInsideEqualTheClampedDifferencesBitForBit) {
    expect_gradient_paths_agree<float>(SampleType::float32);
    expect_gradient_paths_agree<std::int16_t>(SampleType::int16);
}

// Trilinear values in SSE2 lanes give the scalar lerps' bits.
TEST(VoxelView, TrilinearLanesGiveTheScalarLerpsBits) {
    std::uint64_t state = 3;
    auto u01 = [&] { return unit_double(splitmix64(state)); };
    for (int n = 0; n < 100000; ++n) {
        double v[8];
        for (double& x : v) x = n % 5 == 0 ? std::floor(16.0 * u01()) - 8.0 : 2.0 * u01() - 1.0;
        const vec3 u(u01(), u01(), n % 7 == 0 ? 0.0 : u01());
        const double x0 = v[0] + (v[1] - v[0]) * u.x, x1 = v[2] + (v[3] - v[2]) * u.x;
        const double x2 = v[4] + (v[5] - v[4]) * u.x, x3 = v[6] + (v[7] - v[6]) * u.x;
        const double y0 = x0 + (x1 - x0) * u.y, y1 = x2 + (x3 - x2) * u.y;
        ASSERT_EQ(VoxelView<float>::trilinear(v, u), y0 + (y1 - y0) * u.z) << n;
    }
}

}  // namespace
}  // namespace isoink
