// Whole-ray crossings: the DDA over macrocells and cells against a dense march of the same
// trilinear field, on random volumes and anisotropic rotated grids; the sphere phantom's known
// radius; the marcher's error as its step grows.
#include "surface/crossings.h"
#include "test_util.h"
#include "volume/phantoms.h"
#include "volume/voxel_view.h"

#include <gtest/gtest.h>

#include <random>

namespace isoink {
namespace {

// Crossings of the trilinear field along the clipped ray by dense sampling in index space.
std::vector<double> dense_crossings(const Volume& v, double iso, const Ray& ray, double t0,
                                    double t1, int n) {
    const VoxelView<float> view(v);
    const mat3 w2i = glm::inverse(v.grid().index_to_world_linear());
    const vec3 o = w2i * (ray.origin - v.grid().origin), d = w2i * ray.dir;
    if (!clip_ray_to_box(Ray{o, d}, Box{vec3(0), vec3(v.dims() - 1)}, t0, t1)) return {};
    auto f = [&](double t) { return view.value(o + t * d) - iso; };
    std::vector<double> out;
    double prev_t = t0;
    bool prev = f(t0) >= 0;
    for (int i = 1; i <= n; ++i) {
        const double t = t0 + (t1 - t0) * i / n;
        const bool pos = f(t) >= 0;
        if (pos != prev) {
            double lo = prev_t, hi = t;
            for (int k = 0; k < 80; ++k) {
                const double mid = 0.5 * (lo + hi);
                ((f(mid) >= 0) == prev ? lo : hi) = mid;
            }
            out.push_back(0.5 * (lo + hi));
        }
        prev = pos;
        prev_t = t;
    }
    return out;
}

Volume random_volume(std::uint64_t seed, ivec3 dims, const Grid& base) {
    Grid g = base;
    g.dims = dims;
    Volume v(g, SampleType::float32);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // Smooth-ish random field: a few random plane waves, so cells have 0–3 roots but few tiny gaps.
    double a[6][4];
    for (auto& w : a)
        for (double& x : w) x = u(rng);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) {
                double s = 0;
                for (auto& w : a) s += std::sin(0.6 * (w[0] * i + w[1] * j + w[2] * k) + 3 * w[3]);
                v.set_value(i, j, k, s);
            }
    return v;
}

TEST(Crossings, DdaMatchesDenseMarchOnRandomVolumes) {
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Grid iso_grid;
    const Grid odd_grid = test::odd_grid();  // anisotropic and rotated
    const Grid* bases[] = {&iso_grid, &odd_grid};
    int total = 0;
    for (const Grid* base : bases) {
        const Volume v = random_volume(5, ivec3(19, 13, 21), *base);  // not multiples of 8
        const Macrocells blocks(v);
        const Box box = v.grid().world_bounds();
        for (int trial = 0; trial < 300; ++trial) {
            const double iso = 0.4 * u(rng);
            const IsoTracer tracer(v, blocks, iso);
            const vec3 target = box.center() + 0.5 * box.extent() * vec3(u(rng), u(rng), u(rng));
            vec3 dir = glm::normalize(vec3(u(rng), u(rng), u(rng)));
            if (trial % 5 == 0) dir = vec3(trial % 2 ? 1.0 : -1.0, 0.0, 0.0);  // along a world axis
            const Ray ray{target - 100.0 * dir, dir};
            SurfaceHit hits[64];
            CrossingCounters cc;
            const int n = tracer.find_crossings(ray, 0.0, 1e9, hits, cc);
            const auto truth = dense_crossings(v, iso, ray, 0.0, 1e9, 400000);
            ASSERT_EQ(std::size_t(n), truth.size()) << "trial " << trial;
            for (int i = 0; i < n; ++i)
                EXPECT_NEAR(hits[i].t_world, truth[i], 1e-6) << "trial " << trial;
            total += n;
        }
    }
    EXPECT_GT(total, 800);  // many crossings were compared
}

TEST(Crossings, RaysAlongGridLinesAndFacesOfAVolume) {
    const Volume v = random_volume(11, ivec3(17, 17, 17), Grid{});
    const Macrocells blocks(v);
    const IsoTracer tracer(v, blocks, 0.1);
    int total = 0;
    for (int j = 0; j <= 16; j += 4)
        for (int k = 0; k <= 16; k += 8) {
            // Exactly along the grid line (j, k): every cell boundary is an edge of four cells.
            const Ray ray{vec3(-5, j, k), vec3(1, 0, 0)};
            SurfaceHit hits[64];
            CrossingCounters cc;
            const int n = tracer.find_crossings(ray, 0.0, 1e9, hits, cc);
            const auto truth = dense_crossings(v, 0.1, ray, 0.0, 1e9, 200000);
            ASSERT_EQ(std::size_t(n), truth.size()) << j << "," << k;
            for (int i = 0; i < n; ++i) EXPECT_NEAR(hits[i].t_world, truth[i], 1e-6);
            total += n;
        }
    EXPECT_GT(total, 5);
}

TEST(Crossings, SphereIsEnteredAndLeftAtItsRadius) {
    const Volume grid =
        make_phantom("sphere", {{"size", 64}, {"extent_mm", 64}, {"radius_mm", 20}});
    const Macrocells blocks(grid);
    const IsoTracer tracer(grid, blocks, 0.0);
    const Ray ray{vec3(-40, 0.3, -0.2), vec3(1, 0, 0)};
    SurfaceHit hits[4];
    CrossingCounters cc;
    ASSERT_EQ(tracer.find_crossings(ray, 0.0, 100.0, hits, cc), 2);
    // Trilinear interpolation of R − |p| on a 1.016 mm grid bends the surface inward by at most
    // h²/(8R) per axis ≈ 0.02 mm.
    const double chord = std::sqrt(20.0 * 20.0 - 0.3 * 0.3 - 0.2 * 0.2);
    EXPECT_NEAR(hits[0].t_world, 40.0 - chord, 0.02);
    EXPECT_NEAR(hits[1].t_world, 40.0 + chord, 0.02);
    EXPECT_TRUE(hits[0].rising);
    EXPECT_FALSE(hits[1].rising);
    EXPECT_GT(cc.blocks_skipped, 0u);  // the corners of the grid lie outside the sphere
}

TEST(Crossings, MarcherConvergesToExactAndMissesThinShellsWithBigSteps) {
    // A shell between radii 19.2 and 20.8 mm: isovalue 0 of 0.8 − |20 − |p||. It is thicker
    // than the 1.016 mm spacing, so a sample lands inside it along every axis-parallel ray.
    Grid g;
    g.dims = ivec3(64);
    g.spacing = vec3(64.0 / 63);
    g.origin = vec3(-32);
    Volume v(g, SampleType::float32);
    for (int k = 0; k < 64; ++k)
        for (int j = 0; j < 64; ++j)
            for (int i = 0; i < 64; ++i)
                v.set_value(i, j, k,
                            0.8 - std::abs(20.0 - glm::length(g.index_to_world(vec3(i, j, k)))));
    const Macrocells blocks(v);
    const IsoTracer tracer(v, blocks, 0.0);
    int exact_total = 0, fine_total = 0, coarse_total = 0;
    for (int r = 0; r < 40; ++r) {
        const Ray ray{vec3(-50, 0.37 * r - 7.0, 0.21 * r - 4.0), vec3(1, 0, 0)};
        SurfaceHit exact[8], marched[8];
        CrossingCounters cc;
        const int n = tracer.find_crossings(ray, 0.0, 200.0, exact, cc);
        ASSERT_EQ(n, 4) << "ray " << r;
        const int fine = tracer.march_crossings(ray, 0.0, 200.0, 0.05, marched, cc);
        ASSERT_EQ(fine, 4) << "ray " << r;
        for (int i = 0; i < 4; ++i) EXPECT_NEAR(marched[i].t_world, exact[i].t_world, 1e-6);
        exact_total += n;
        fine_total += fine;
        // A 5 mm step usually straddles the walls, which are under 2 mm thick along these rays.
        coarse_total += tracer.march_crossings(ray, 0.0, 200.0, 5.0, marched, cc);
    }
    EXPECT_EQ(fine_total, exact_total);
    EXPECT_LT(coarse_total, exact_total / 2);
}

TEST(Crossings, DegenerateVolumesHaveNoCrossings) {
    Grid g;
    g.dims = ivec3(8, 8, 1);  // a single slice: no cells
    Volume v(g, SampleType::uint8);
    const Macrocells blocks(v);
    const IsoTracer tracer(v, blocks, 0.5);
    SurfaceHit hits[4];
    CrossingCounters cc;
    EXPECT_EQ(tracer.find_crossings(Ray{vec3(-1, 3, 0), vec3(1, 0, 0)}, 0, 100, hits, cc), 0);
}

}  // namespace
}  // namespace isoink
