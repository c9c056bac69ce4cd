// The line functions' derivatives in VoxelView against closed forms: central differences are
// exact for quadratics away from the border, and the trilinear gradient is the interpolant's own.
#include "volume/voxel_view.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace isoink
