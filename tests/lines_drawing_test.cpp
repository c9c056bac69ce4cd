// The line-drawing machinery for real scans (issue: smooth reconstruction, scale-free
// thresholds, fading and hysteresis, metrics) against brute force and analytic truth.
#include "lines/brute_force.h"
#include "lines/cell_lines.h"
#include "lines/hysteresis.h"
#include "lines/line_field.h"
#include "lines/surface_scale.h"
#include "metrics/line_drawing_metrics.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene.h"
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
    const vec3 sigma(1.3, 0.7, 2.1);  // mm along each axis
    const ivec3 lo(2, 0, 4), hi(15, 9, 10);
    const Volume c = gaussian_crop(v, lo, hi, sigma);
    ASSERT_EQ(c.dims(), hi - lo + 1);
    EXPECT_NEAR(glm::length(c.grid().origin - v.grid().index_to_world(vec3(lo))), 0.0, 1e-12);
    auto weights = [&](int axis) {
        const double s = sigma[axis] / v.grid().spacing[axis];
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

// A sphere with bumps finer than the scale: each has a little silhouette of its own on the
// front face.
TEST(LineField, ConfirmationDropsTheRimsOfBumpsAndKeepsTheSilhouette) {
    Volume v = make_phantom("sphere", {{"size", 64}, {"radius_mm", 25}});
    // Bumps 4 voxels across, 4 mm high: steep enough to fold toward the viewer after the
    // B-spline (which passes 0.28 of them), gone at the one-voxel scale of the confirmation.
    const double k = 2.0 * 3.14159265358979 / 4.0;
    for (int z = 0; z < 64; ++z)
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x)
                v.set_value(x, y, z,
                            v.value(x, y, z) + 4.0 * std::sin(k * x + 0.7) * std::sin(k * y + 0.7) *
                                                   std::sin(k * z + 0.7));
    const Macrocells blocks(v);
    const LineField field(v, LineReconstruction{}, ivec3(0), v.dims() - 1);  // one voxel
    ASSERT_TRUE(field.smoothed());
    CameraSpec cs;
    cs.projection = Projection::orthographic;
    cs.eye = vec3(0, -300, 0);
    cs.height_mm = 70;
    const Camera cam(cs, 300, 300);
    const vec3 view(0, -1, 0);
    auto count = [&](double confirm, std::size_t& rim, std::size_t& front) {
        LineFunction fn;
        fn.camera = &cam;
        fn.field = &field;
        fn.confirm = confirm;
        rim = front = 0;
        for (const Polyline& l : extract_lines(v, blocks, 0.0, fn)) {
            for (std::size_t i = 0; i + 1 < l.points.size(); ++i) {
                if (l.strength[i + 1] < 0.0f) continue;  // unconfirmed: hysteresis drops it
                const vec3 p = l.points[i + 1];
                const double height = glm::dot(p, view);  // toward the eye
                if (std::abs(height) < 2.0) ++rim;
                if (height > 0.6 * 25.0) ++front;  // well inside the disc the viewer sees
            }
        }
    };
    std::size_t rim_all, front_all, rim_kept, front_kept;
    count(1.0, rim_all, front_all);
    count(0.5, rim_kept, front_kept);
    EXPECT_GT(front_all, 50u);                   // the noise draws bumps' rims on the front face
    EXPECT_LT(front_kept, front_all / 10);       // confirmation drops nearly all of them
    EXPECT_GT(rim_kept, 0.9 * double(rim_all));  // and keeps the silhouette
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

json torus_lines_scene() {
    return json::parse(R"({
      "volumes": { "t": { "phantom": "torus", "size": 64 } },
      "surfaces": [ { "volume": "t", "isovalue": 0.0, "opacity": 1.0 } ],
      "lines": { "suggestive": true, "coherence": true },
      "camera": { "orbit": { "azimuth_deg": 30, "elevation_deg": 40 } },
      "image": { "width": 160, "height": 160, "samples": 1 } })");
}

TEST(LineStages, ReportInkCoherenceAboveChanceAndTheSurfaceScale) {
    const Scene scene = parse_scene(torus_lines_scene(), "scene.json", "");
    Report report;
    render_products(scene, report);
    const json j = report.to_json();
    ASSERT_TRUE(j.contains("line_drawing"));
    EXPECT_GT(j["line_drawing"]["ink"].get<double>(), 0.0);
    EXPECT_LT(j["line_drawing"]["ink"].get<double>(), 0.2);
    json lines, coh;
    for (const auto& st : j["stages"]) {
        if (st["name"] == "lines") lines = st;
        if (st["name"] == "line_coherence") coh = st;
    }
    ASSERT_FALSE(coh.is_null());
    const double c = coh["coherence"].get<double>(), chance = coh["chance"].get<double>();
    EXPECT_GT(c, 0.8);  // a smooth torus turned 1°: its lines barely move
    EXPECT_LT(chance, 0.5 * c);
    ASSERT_EQ(lines["surface_scale"].size(), 1u);
    EXPECT_GT(lines["surface_scale"][0]["curvedness_per_mm"].get<double>(), 0.0);
    EXPECT_GT(lines["smoothed_bytes"].get<std::uint64_t>(), 0u);  // suggestive contours read s

    // When no family reads the smoothed field (contours unconfirmed, no suggestive contours)
    // nothing is smoothed, and without the key no coherence runs.
    json d = torus_lines_scene();
    d["lines"] = {{"contours", true}, {"contour_confirm", 1.0}};
    Report plain;
    render_products(parse_scene(d, "scene.json", ""), plain);
    bool skipped = false;
    EXPECT_TRUE(plain.has_stage("line_coherence", &skipped));
    EXPECT_TRUE(skipped);
    const json pj = plain.to_json();  // (a temporary's member would dangle in the loop)
    int lines_stages = 0;
    for (const auto& st : pj["stages"])
        if (st["name"] == "lines") {
            ++lines_stages;
            EXPECT_EQ(st["smoothed_bytes"].get<std::uint64_t>(), 0u);
        }
    EXPECT_EQ(lines_stages, 1);
}

TEST(LineStages, AnAnimationReusesItsSetupWhileTheIsovalueHolds) {
    json d = torus_lines_scene();
    d["lines"].erase("coherence");
    d["animation"] = {{"frames", 3}, {"camera", {{"azimuth_deg", {0, 20}}}}};
    const Scene scene = parse_scene(d, "scene.json", "");
    Report load_report;
    const LoadedVolumes loaded = load_volumes(scene, load_report);
    // Twice: reusing each frame's setup, and rebuilding it every frame (the cells carried alike).
    std::vector<std::uint64_t> reused;
    std::vector<std::vector<Polyline>> frames[2];
    for (int pass = 0; pass < 2; ++pass) {
        LineSeeds seeds;
        for (int f = 0; f < 3; ++f) {
            if (pass == 1) seeds.setups.clear();
            Report r;
            PipelineOptions o;
            o.seeds = &seeds;
            frames[pass].push_back(
                render_frame(scene, loaded, plan_frame(scene, loaded.facts, f), r, o).lines);
            const json j = r.to_json();
            for (const auto& st : j["stages"])
                if (st["name"] == "lines" && pass == 0)
                    reused.push_back(st["setups_reused"].get<std::uint64_t>());
        }
    }
    EXPECT_EQ(reused, std::vector<std::uint64_t>({0, 1, 1}));
    for (int f = 0; f < 3; ++f) {
        ASSERT_EQ(frames[0][f].size(), frames[1][f].size()) << f;
        EXPECT_FALSE(frames[0][f].empty());
        for (std::size_t i = 0; i < frames[0][f].size(); ++i)
            EXPECT_EQ(frames[0][f][i].points, frames[1][f][i].points) << f;
    }
}

}  // namespace
}  // namespace isoink
