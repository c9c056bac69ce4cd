// Marching cubes: the case table is a set of closed loops for every sign pattern; a sphere's
// mesh is closed, faces outward, and has the sphere's area and volume; only active blocks run.
#include "surface/marching_cubes.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace isoink {
namespace {

TEST(MarchingCubes, EveryRandomVolumeGivesAClosedConsistentlyWoundMesh) {
    // Random samples exercise all 256 cases, ambiguous faces included; a border of low values
    // closes every surface inside the volume.
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    Grid g;
    g.dims = ivec3(14, 13, 12);
    Volume v(g, SampleType::float32);
    for (int k = 0; k < 12; ++k)
        for (int j = 0; j < 13; ++j)
            for (int i = 0; i < 14; ++i) {
                const bool border = i == 0 || j == 0 || k == 0 || i == 13 || j == 12 || k == 11;
                v.set_value(i, j, k, border ? -1.0 : u(rng));
            }
    const Macrocells blocks(v);
    const TriangleMesh mesh = marching_cubes(v, blocks, 0.0, nullptr, true);
    EXPECT_GT(mesh.triangle_count(), 1000u);
    EXPECT_EQ(mesh_boundary_edges(mesh), 0u);
    EXPECT_GT(mesh_enclosed_volume(mesh), 0.0);  // outward-facing: positive volume inside
}

TEST(MarchingCubes, SphereIsClosedWithTheSphereAreaAndVolume) {
    const double R = 24.0;
    for (int n : {64, 128}) {
        const Volume v =
            make_phantom("sphere", {{"size", double(n)}, {"extent_mm", 64}, {"radius_mm", R}});
        const Macrocells blocks(v);
        MarchingCubesCounters c;
        const TriangleMesh mesh = marching_cubes(v, blocks, 0.0, &c, true);
        EXPECT_EQ(mesh_boundary_edges(mesh), 0u) << n;
        const double area = mesh_area(mesh), volume = mesh_enclosed_volume(mesh);
        const double true_area = 4 * M_PI * R * R, true_volume = 4.0 / 3 * M_PI * R * R * R;
        // Flat facets cut inside the curved surface. Measured: area −0.056 %, volume −0.107 % at
        // 64³; −0.014 % and −0.026 % at 128³ (second order). Bounds: 1.5× those.
        const double tol_area = n == 64 ? 8.4e-4 : 2.1e-4, tol_volume = n == 64 ? 1.6e-3 : 3.9e-4;
        EXPECT_NEAR(area / true_area, 1.0, tol_area) << n;
        EXPECT_NEAR(volume / true_volume, 1.0, tol_volume) << n;
        EXPECT_LT(c.blocks_active, c.blocks_total / 2) << "blocks away from the sphere are skipped";
        // Every vertex lies on the trilinear surface's edge crossings: within h²/(8R) of radius R.
        double worst = 0;
        for (const fvec3& p : mesh.vertices)
            worst = std::max(worst, std::abs(glm::length(vec3(p)) - R));
        EXPECT_LT(worst, 0.02) << n;
    }
}

TEST(MarchingCubes, RunsTheSameTrianglesEveryTime) {
    const Volume v = make_phantom("torus", {{"size", 48}});
    const Macrocells blocks(v);
    const TriangleMesh a = marching_cubes(v, blocks, 0.0, nullptr, true),
                       b = marching_cubes(v, blocks, 0.0, nullptr, true);
    ASSERT_EQ(a.vertices.size(), b.vertices.size());
    EXPECT_EQ(a.vertex_edges, b.vertex_edges);
}

}  // namespace
}  // namespace isoink
