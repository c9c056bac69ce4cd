// The line-drawing machinery for real scans (issue: smooth reconstruction, scale-free
// thresholds, fading and hysteresis, metrics) against brute force and analytic truth.
#include "lines/brute_force.h"
#include "lines/cell_lines.h"
#include "lines/hysteresis.h"
#include "lines/line_field.h"
#include "lines/surface_scale.h"
#include "metrics/line_drawing_metrics.h"
#include "volume/gaussian_crop.h"
#include "volume/macrocells.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>

#include <cmath>

namespace isoink {
namespace {

Volume random_volume(const ivec3& dims, const vec3& spacing) {
    Grid g;
    g.dims = dims;
    g.spacing = spacing;
    g.origin = vec3(-3.0, 1.0, 2.0);
    Volume v(g, SampleType::uint16);
    std::uint64_t s = 7;
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) {
                s = s * 6364136223846793005ull + 1442695040888963407ull;
                v.set_value(i, j, k, double(s >> 52));
            }
    return v;
}

TEST(GaussianCrop, EqualsTheTripleSumWithEdgeSamplesRepeated) {
    const Volume v = random_volume(ivec3(19, 14, 11), vec3(0.8, 1.1, 2.0));
    const double sigma = 1.3;
    const ivec3 lo(2, 0, 4), hi(15, 9, 10);
    const Volume c = gaussian_crop(v, lo, hi, sigma);
    ASSERT_EQ(c.dims(), hi - lo + 1);
    EXPECT_NEAR(glm::length(c.grid().origin - v.grid().index_to_world(vec3(lo))), 0.0, 1e-12);
    auto weights = [&](int axis) {
        const double s = sigma / v.grid().spacing[axis];
        const int r = std::max(1, int(std::ceil(3.0 * s)));
        std::vector<double> w;
        double sum = 0.0;
        for (int k = -r; k <= r; ++k) sum += w.emplace_back(std::exp(-0.5 * k * k / (s * s)));
        for (double& x : w) x /= sum;
        return w;
    };
    const std::vector<double> w[3] = {weights(0), weights(1), weights(2)};
    const ivec3 r(int(w[0].size() / 2), int(w[1].size() / 2), int(w[2].size() / 2));
    const ivec3 d = v.dims();
    double worst = 0.0;
    for (int k = lo.z; k <= hi.z; ++k)
        for (int j = lo.y; j <= hi.y; ++j)
            for (int i = lo.x; i <= hi.x; ++i) {
                double sum = 0.0;
                for (int c2 = -r.z; c2 <= r.z; ++c2)
                    for (int b = -r.y; b <= r.y; ++b)
                        for (int a = -r.x; a <= r.x; ++a)
                            sum += w[0][a + r.x] * w[1][b + r.y] * w[2][c2 + r.z] *
                                   v.value(std::clamp(i + a, 0, d.x - 1),
                                           std::clamp(j + b, 0, d.y - 1),
                                           std::clamp(k + c2, 0, d.z - 1));
                const double got = c.value(i - lo.x, j - lo.y, k - lo.z);
                worst = std::max(worst, std::abs(got - sum) / 4096.0);
            }
    EXPECT_LT(worst, 1e-6);  // float32 rounding of values up to 4095
}

TEST(SurfaceScale, MedianCurvednessOfASphereIsOneOverItsRadius) {
    for (double radius : {20.0, 40.0}) {
        const Volume v = make_phantom("sphere", {{"size", 96}, {"radius_mm", radius}});
        const Macrocells blocks(v);
        LineReconstruction r;
        r.scale_mm = 0.0;
        const LineField field(v, r, ivec3(0), v.dims() - 1);
        LineFunction fn;
        fn.kind = LineType::suggestive;
        fn.field = &field;
        const CellLines cells(v, 0.0, fn);
        const SurfaceScale s = surface_scale(cells, blocks, 0.0, 2000, 3);
        EXPECT_EQ(s.samples, 2000);
        EXPECT_FALSE(s.fallback);
        EXPECT_NEAR(s.curvedness * radius, 1.0, 0.03) << radius;
        // The points lie on the sphere.
        for (const vec3& p : s.points) EXPECT_NEAR(glm::length(p), radius, 0.2);
    }
}

TEST(LineField, SmoothContoursOfASphereCloseOnTheTrilinearSurfaceAtTheSilhouette) {
    const Volume v = make_phantom("sphere", {{"size", 64}, {"radius_mm", 30}});
    const Macrocells blocks(v);
    LineReconstruction r;  // bspline3, scale auto: one voxel
    const LineField field(v, r, ivec3(0), v.dims() - 1);
    EXPECT_GT(field.smoothed_bytes(), 0u);
    CameraSpec cs;
    cs.projection = Projection::orthographic;
    cs.eye = vec3(200, -300, 120);
    cs.height_mm = 80;
    const Camera cam(cs, 200, 200);
    LineFunction fn;
    fn.camera = &cam;
    fn.field = &field;
    LineCounters c;
    const std::vector<Polyline> lines = extract_lines(v, blocks, 0.0, fn, &c);
    ASSERT_FALSE(lines.empty());
    EXPECT_EQ(c.open_ends, 0u);  // neighbouring cells agree: every piece joins
    const CellLines cells(v, 0.0, fn);
    const mat3 to_index = glm::inverse(v.grid().index_to_world_linear());
    const vec3 view = glm::normalize(cs.eye - cs.target);
    double worst_f = 0.0, worst_plane = 0.0;
    std::size_t n = 0;
    for (const Polyline& l : lines) {
        EXPECT_TRUE(l.closed);
        for (const vec3& p : l.points) {
            vec3 g;
            worst_f = std::max(worst_f, std::abs(cells.f_at(to_index * (p - v.grid().origin), g)));
            worst_plane = std::max(worst_plane, std::abs(glm::dot(p, view)));
            ++n;
        }
    }
    EXPECT_GT(n, 100u);
    // On the trilinear surface: vertices on lattice edges exactly, between them on the marching-
    // cubes triangle (a fraction of a voxel); at the silhouette great circle within 0.2 voxel.
    EXPECT_LT(worst_f, 0.05);
    EXPECT_LT(worst_plane, 0.2 * glm::length(v.grid().spacing) / std::sqrt(3.0));
}

TEST(SurfaceScale, AFlatSurfaceFallsBackToItsBox) {
    Grid g;
    g.dims = ivec3(12);
    Volume v(g, SampleType::float32);
    for (int k = 0; k < 12; ++k)
        for (int j = 0; j < 12; ++j)
            for (int i = 0; i < 12; ++i) v.set_value(i, j, k, double(i));
    const Macrocells blocks(v);
    LineFunction fn;
    fn.kind = LineType::suggestive;
    const CellLines cells(v, 5.5, fn);
    const SurfaceScale s = surface_scale(cells, blocks, 5.5, 500, 1);
    EXPECT_TRUE(s.fallback);
    // 2 / the diagonal of the sampled points' box, which lies within the plane's 11 × 11 mm.
    EXPECT_GE(s.curvedness, 2.0 / std::sqrt(2.0 * 11.0 * 11.0));
    EXPECT_LE(s.curvedness, 2.0 / std::sqrt(2.0 * 9.0 * 9.0));
}

// A straight open line of n points 1 mm apart along x, with the given strengths.
Polyline line_of(const std::vector<float>& strength, LineType type = LineType::suggestive) {
    Polyline l;
    l.type = type;
    for (std::size_t i = 0; i < strength.size(); ++i) l.points.push_back(vec3(double(i), 0, 0));
    l.visible.assign(strength.size(), true);
    l.strength = strength;
    return l;
}

Camera one_px_per_mm() {
    CameraSpec s;
    s.projection = Projection::orthographic;
    s.eye = vec3(0, -100, 0);
    s.target = vec3(0.0);
    s.height_mm = 100.0;
    return Camera(s, 100, 100);
}

TEST(Hysteresis, KeepsRunsWithALongEnoughStrongStretchAndTheirWeakParts) {
    const Camera cam = one_px_per_mm();
    Hysteresis h;
    h.suggestive = {0.1, 1.0};
    h.length_px = 3.0;
    // Run A: weak 0.5 … strong (6 pieces ≥ 1) … weak; a gap (0.0); run B: 2 strong pieces.
    const std::vector<float> s = {0.5f, 0.5f, 2, 2, 2, 2, 2, 0.5f, 0.0f, 0.0f, 2, 0.5f};
    HysteresisCounters c;
    const std::vector<Polyline> out = apply_hysteresis({line_of(s)}, h, cam, &c);
    EXPECT_EQ(c.runs, 2u);
    EXPECT_EQ(c.runs_kept, 1u);
    ASSERT_EQ(out.size(), 1u);
    // Pieces 0 … 7 pass (the mean of 0.5 and 0 is 0.25 ≥ 0.1, so piece 7–8 too): points 0 … 8.
    EXPECT_EQ(out[0].points.size(), 9u);
    EXPECT_EQ(out[0].points.front().x, 0.0);
    // Fading: a smoothstep from low to high; strong points opaque.
    ASSERT_EQ(out[0].fade.size(), 9u);
    EXPECT_FLOAT_EQ(out[0].fade[3], 1.0f);
    const double x = (0.5 - 0.1) / 0.9;
    EXPECT_NEAR(out[0].fade[0], x * x * (3 - 2 * x), 1e-6);
    EXPECT_EQ(out[0].fade[8], 0.0f);
    // Without a length, both runs stay.
    h.length_px = 0.0;
    EXPECT_EQ(apply_hysteresis({line_of(s)}, h, cam).size(), 2u);
}

TEST(Hysteresis, ALoopThatPassesEverywhereStaysALoopAndOtherFamiliesPass) {
    const Camera cam = one_px_per_mm();
    Hysteresis h;
    h.contour = {0.0, 0.5};
    h.length_px = 2.0;
    Polyline loop = line_of({1, 1, 1, 1}, LineType::contour);
    loop.closed = true;
    Polyline plane = line_of({0, 0, 0}, LineType::plane);
    const std::vector<Polyline> out = apply_hysteresis({loop, plane}, h, cam);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_TRUE(out[0].closed);
    EXPECT_EQ(out[0].points.size(), 4u);
    EXPECT_EQ(out[1].type, LineType::plane);
    EXPECT_TRUE(out[1].fade.empty());
    // Speckle: a short strong loop goes.
    h.length_px = 10.0;
    EXPECT_EQ(apply_hysteresis({loop}, h, cam).size(), 0u);
}

TEST(Hysteresis, StrengthIsMadeRelativeToTheSurfaceScale) {
    std::vector<Polyline> l = {line_of({4, 8}, LineType::contour), line_of({4, 8})};
    relative_strength(l, 2.0);
    EXPECT_EQ(l[0].strength, std::vector<float>({2, 4}));  // ÷ κ
    EXPECT_EQ(l[1].strength, std::vector<float>({1, 2}));  // ÷ κ²
}

TEST(DrawingMetrics, InkAndShortShareOfKnownLines) {
    const Camera cam = one_px_per_mm();
    LineStyle style;
    style.visible.width_px = 2.0;
    // A 30 px line and a 4 px line (x from −20 to 10 and 20 to 24 on screen).
    Polyline a, b;
    for (int i = 0; i <= 30; ++i) a.points.push_back(vec3(-20.0 + i, 0, 0));
    for (int i = 0; i <= 4; ++i) b.points.push_back(vec3(20.0 + i, 0, 0));
    a.visible.assign(a.points.size(), true);
    b.visible.assign(b.points.size(), true);
    const DrawingMetrics m = drawing_metrics({a, b}, style, cam, 10.0);
    EXPECT_NEAR(m.drawn_length_px, 34.0, 1e-9);
    EXPECT_NEAR(m.ink, 34.0 * 2.0 / 10000.0, 1e-12);
    EXPECT_EQ(m.runs, 2u);
    EXPECT_EQ(m.short_runs, 1u);
    EXPECT_NEAR(m.short_share, 4.0 / 34.0, 1e-12);
}

TEST(DrawingMetrics, CoherenceOfALineWithItselfShiftedAndChance) {
    std::vector<std::pair<vec3, vec3>> a, b;
    for (int i = 0; i < 100; ++i) {
        a.emplace_back(vec3(i, 0, 0), vec3(i + 1, 0, 0));
        b.emplace_back(vec3(i, 0.4, 0), vec3(i + 1, 0.4, 0));  // 0.4 mm away
    }
    std::vector<vec3> surface;  // points on the plane z = 0, 100 × 20 mm, one per mm²
    for (int x = 0; x < 100; ++x)
        for (int y = -10; y < 10; ++y) surface.push_back(vec3(x + 0.5, y + 0.5, 0));
    const Coherence near = coherence(a, b, surface, 0.5);
    EXPECT_DOUBLE_EQ(near.share, 1.0);
    // Chance: the band |y| ≤ 0.5 around a holds the 100 points at y = ±0.5 (one row of 20).
    EXPECT_NEAR(near.chance, 0.5 * (200.0 / 2000.0 + 100.0 / 2000.0), 1e-12);
    const Coherence far = coherence(a, b, surface, 0.3);
    EXPECT_DOUBLE_EQ(far.share, 0.0);
}

}  // namespace
}  // namespace isoink
