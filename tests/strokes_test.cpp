// Stroke centres are maximal and d_min apart; the slab BVH agrees with a brute-force point-in-box
// test; strokes on a torus follow its tube and stay short where the surface is flat.
#include "strokes/centres.h"
#include "strokes/embree_device.h"
#include "strokes/slab_bvh.h"
#include "strokes/slabs.h"
#include "surface/curvature.h"
#include "surface/marching_cubes.h"
#include "volume/kernels.h"
#include "volume/phantoms.h"

#include <embree3/rtcore.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <random>

namespace isoink {
namespace {

TEST(Centres, AreMaximalAndRespectTheMinimumDistance) {
    const Volume v = make_phantom("torus", {{"size", 64}});
    const Macrocells b(v);
    const std::vector<vec3> candidates = triangle_centres(marching_cubes(v, b, 0.0));
    const double d_min = 3.0;
    const std::vector<vec3> c = select_centres(candidates, d_min, 7);
    ASSERT_GT(c.size(), 100u);
    for (std::size_t i = 0; i < c.size(); ++i)
        for (std::size_t j = i + 1; j < c.size(); ++j) ASSERT_GE(glm::length(c[i] - c[j]), d_min);
    for (const vec3& p : candidates) {
        double nearest = 1e9;
        for (const vec3& q : c) nearest = std::min(nearest, glm::length(p - q));
        ASSERT_LT(nearest, d_min);
    }
    EXPECT_EQ(select_centres(candidates, d_min, 7), c);  // same seed, same centres
    EXPECT_NE(select_centres(candidates, d_min, 8), c);
}

// The greedy pass written plainly: candidates in the same shuffled order, each kept when no kept
// one is closer than d_min (all pairs compared).
std::vector<vec3> brute_force_centres(const std::vector<vec3>& c, double d_min,
                                      std::uint64_t seed) {
    std::vector<std::uint32_t> order(c.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::uint32_t(i);
    std::uint64_t state = seed;
    for (std::size_t i = order.size(); i > 1; --i)
        std::swap(order[i - 1], order[splitmix64(state) % i]);
    std::vector<vec3> out;
    for (std::uint32_t i : order) {
        bool free = true;
        for (const vec3& q : out) free = free && glm::dot(q - c[i], q - c[i]) >= d_min * d_min;
        if (free) out.push_back(c[i]);
    }
    return out;
}

// The blocked parallel pass accepts exactly what the plain serial pass does, at any thread count:
// on a mesh's triangle centres, on a dense random cloud (many candidates per cell, most of a
// block excluded by earlier blocks), and on a lattice exactly d_min apart (the boundary case).
TEST(Centres, AreTheSerialPassesAtAnyThreadCount) {
    const Volume v = make_phantom("torus", {{"size", 80}});
    const Macrocells b(v);
    std::vector<std::vector<vec3>> clouds{triangle_centres(marching_cubes(v, b, 0.0))};
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-20, 20);
    clouds.emplace_back();
    for (int i = 0; i < 60000; ++i) clouds.back().push_back(vec3(u(rng), u(rng), 0.3 * u(rng)));
    clouds.emplace_back();
    for (int z = 0; z < 12; ++z)
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 12; ++x) clouds.back().push_back(2.0 * vec3(x, y, z) - 7.0);
    for (std::size_t k = 0; k < clouds.size(); ++k) {
        const double d_min = 2.0;
        const std::vector<vec3> expected = brute_force_centres(clouds[k], d_min, 3);
        for (int threads : {1, 2}) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
            EXPECT_EQ(select_centres(clouds[k], d_min, 3), expected)
                << "cloud " << k << ", " << threads << " threads";
        }
        ASSERT_GT(expected.size(), 20u);
    }
}

TEST(SlabBvh, AgreesWithBruteForceOnRandomPoints) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    Slabs s;
    for (int i = 0; i < 2000; ++i) {
        const vec3 n = glm::normalize(vec3(u(rng), u(rng), u(rng)));
        vec3 a, b;
        tangent_basis(n, a, b);
        const double t = 3.14159 * u(rng);
        const vec3 l = std::cos(t) * a + std::sin(t) * b;
        s.add(30.0 * vec3(u(rng), u(rng), u(rng)), l, glm::cross(n, l), n,
              vec3(0.5 + 2.5 * std::abs(u(rng)), 0.3, 0.2 + 0.5 * std::abs(u(rng))));
    }
    const SlabBvh bvh(s);
    int inside = 0;
    for (int k = 0; k < 200000; ++k) {
        // Half the points near a slab's face, where a float mistake would show.
        vec3 p = 31.0 * vec3(u(rng), u(rng), u(rng));
        if (k % 2) {
            const std::size_t i = std::size_t(std::abs(u(rng)) * (s.size() - 1));
            p = s.centre[i] + s.axis_l[i] * (s.half[i].x * u(rng)) +
                s.axis_w[i] * (s.half[i].y * u(rng)) +
                s.axis_h[i] * (s.half[i].z * (k % 4 == 1 ? (1.0 + 1e-7 * u(rng)) : u(rng)));
        }
        int truth = -1;
        for (std::size_t i = 0; i < s.size() && truth < 0; ++i)
            if (s.contains(i, p)) truth = int(i);
        ASSERT_EQ(bvh.find(p), truth) << "point " << k;
        inside += truth >= 0;
    }
    EXPECT_GT(inside, 40000);
}

TEST(Strokes, FollowTheTorusTubeAndStayShortWhereFlat) {
    // Torus R = 18, r = 7: |k1| = 1/r everywhere (around the tube); k2 runs from 1/25 to −1/11.
    const Volume v =
        make_phantom("torus", {{"size", 96}, {"extent_mm", 64}, {"major_mm", 18}, {"minor_mm", 7}});
    const Macrocells b(v);
    const std::vector<vec3> centres =
        select_centres(triangle_centres(marching_cubes(v, b, 0.0)), 2.5, 1);
    const FieldProbe probe(v, Kernel::bspline3);
    std::vector<Curvature> curv;
    for (const vec3& p : centres) {
        const Derivatives d = probe.at_world(p);
        curv.push_back(curvature_from_derivatives(d.gradient, d.hessian, 1e-9));
    }
    SlabStats st;
    const Slabs s = curvature_slabs(centres, curv, StrokeStyle{}, &st);
    ASSERT_EQ(s.size(), centres.size());
    EXPECT_NEAR(st.k_max, 1.0 / 7, 0.002);
    double worst = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const vec3 p = s.centre[i];
        const double u = std::atan2(p.y, p.x), rho = std::hypot(p.x, p.y) - 18.0,
                     vv = std::atan2(p.z, rho);
        const vec3 tube(-std::sin(vv) * std::cos(u), -std::sin(vv) * std::sin(u), std::cos(vv));
        worst = std::max(
            worst, glm::degrees(std::acos(std::min(1.0, std::abs(glm::dot(s.axis_l[i], tube))))));
    }
    EXPECT_LT(worst, 1.0);  // degrees; the tube direction is the analytic e1
    // A plane has no curvature: its strokes have zero length (and still a defined frame).
    Grid g;
    g.dims = ivec3(16);
    Volume plane(g, SampleType::float32);
    for (int k = 0; k < 16; ++k)
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 16; ++i) plane.set_value(i, j, k, 7.5 - k + 0.0 * i);
    const Macrocells pb(plane);
    const auto pc = select_centres(triangle_centres(marching_cubes(plane, pb, 0.0)), 2.0, 1);
    const FieldProbe pp(plane, Kernel::bspline3);
    std::vector<Curvature> pcurv;
    for (const vec3& p : pc) {
        const Derivatives d = pp.at_world(p);
        pcurv.push_back(curvature_from_derivatives(d.gradient, d.hessian, 1e-9));
    }
    const Slabs ps = curvature_slabs(pc, pcurv, StrokeStyle{});
    for (std::size_t i = 0; i < ps.size(); ++i) EXPECT_LT(ps.half[i].x, 1e-6);
}

}  // namespace
}  // namespace isoink

namespace isoink {
namespace {

TEST(EmbreeDevice, ErrorsBecomeExceptionsWithEmbreesMessageOnce) {
    RTCDevice device = embree_device();
    ASSERT_EQ(embree_device(), device);  // one device per process
    EXPECT_NO_THROW(check_embree("nothing"));
    EXPECT_EQ(rtcNewGeometry(device, RTCGeometryType(999)), nullptr);
    try {
        check_embree("a bad geometry type");
        ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("a bad geometry type failed"), std::string::npos) << what;
        EXPECT_NE(what.find("invalid geometry type"), std::string::npos) << what;  // Embree's
    }
    EXPECT_NO_THROW(check_embree("the next call"));
}

}  // namespace
}  // namespace isoink
