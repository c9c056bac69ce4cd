// The line functions' derivatives in VoxelView against closed forms: central differences are
// exact for quadratics away from the border, and the trilinear gradient is the interpolant's own.
#include "core/random.h"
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
