// Stiff cases for the stroke pipeline, end to end through a scene: plateaus at the isovalue
// (zero gradients), umbilics (a sphere), one-voxel tubes and uint8 terraces with an isovalue equal
// to sample values. Each must give a finite image, strokes where the surface is defined, and a
// report that accounts for every centre.
#include "pipeline/render_pipeline.h"
#include "scene/scene.h"
#include "test_util.h"
#include "volume/load_volume.h"

#include <gtest/gtest.h>

#include <functional>
#include <map>

namespace isoink {
namespace {

struct Outcome {
    bool finite = false;
    double centres = 0, strokes = 0, zero_gradient = 0, covered = 0;
};

Outcome render_textured(const Volume& v, double iso, const std::string& name) {
    const std::string dir = test::scratch_dir(name);
    write_nrrd(v, dir + "/v.nrrd");
    const json doc = {
        {"volumes", {{"v", {{"file", dir + "/v.nrrd"}}}}},
        {"surfaces",
         {{{"volume", "v"},
           {"isovalue", iso},
           {"opacity", 0.3},
           {"texture", {{"type", "strokes"}, {"spacing_mm", 1.5}, {"length_mm", 3.0}}}}}},
        {"image", {{"width", 64}, {"height", 64}, {"samples", 2}}}};
    Report report;
    const Film film = render_scene(parse_scene(doc, name, ""), report);
    Outcome o;
    o.finite = test::film_is_finite(film);
    const json j = report.to_json();
    for (const auto& s : j["stages"]) {
        if (s["name"] == "centres") o.centres = s["centres"].get<double>();
        if (s["name"] == "bvh") {
            o.strokes = s["strokes"].get<double>();
            o.zero_gradient = s["skipped_zero_gradient"].get<double>();
        }
        if (s["name"] == "raycast") o.covered = s["texture_covered"].get<double>();
    }
    return o;
}

Volume filled(ivec3 dims, SampleType type, const std::function<double(int, int, int)>& f) {
    Grid g;
    g.dims = dims;
    Volume v(g, type);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) v.set_value(i, j, k, f(i, j, k));
    return v;
}

TEST(StrokesStiff, PlateauAtTheIsovalueSkipsOnlyUndefinedCentres) {
    // A cube of 100 inside a shell exactly at the isovalue 50, in a 0 background: the surface
    // touches a plateau whose gradient is zero.
    const Volume v = filled(ivec3(24), SampleType::uint8, [](int i, int j, int k) {
        const int d = std::max({std::abs(i - 12), std::abs(j - 12), std::abs(k - 12)});
        return d < 4 ? 100.0 : (d < 8 ? 50.0 : 0.0);
    });
    const Outcome o = render_textured(v, 50.0, "plateau");
    EXPECT_TRUE(o.finite);
    EXPECT_GT(o.centres, 10);
    EXPECT_EQ(o.strokes + o.zero_gradient, o.centres);  // every centre is a stroke or accounted for
}

TEST(StrokesStiff, UmbilicSphereGetsAStrokeAtEveryCentre) {
    const Volume v = filled(ivec3(33), SampleType::float32, [](int i, int j, int k) {
        return 12.0 - glm::length(vec3(i, j, k) - vec3(16));
    });
    const Outcome o = render_textured(v, 0.0, "umbilic");
    EXPECT_TRUE(o.finite);
    EXPECT_GT(o.strokes, 50);
    EXPECT_EQ(o.strokes, o.centres);
    EXPECT_GT(o.covered, 0);
}

TEST(StrokesStiff, OneVoxelTubeAndTerracesStayFinite) {
    const Volume tube = filled(ivec3(20, 12, 12), SampleType::uint8, [](int i, int j, int k) {
        return (j == 6 && k == 6 && i > 2 && i < 17) ? 255.0 : 0.0;
    });
    const Outcome a = render_textured(tube, 128.0, "tube");
    EXPECT_TRUE(a.finite);
    EXPECT_GT(a.centres, 0);
    EXPECT_EQ(a.strokes + a.zero_gradient, a.centres);
    const Volume terraces = filled(ivec3(24), SampleType::uint8, [](int i, int j, int k) {
        return 40.0 * ((i + j / 3 + k / 5) / 6);
    });
    const Outcome b = render_textured(terraces, 80.0, "terraces");  // equal to sample values
    EXPECT_TRUE(b.finite);
    EXPECT_GT(b.strokes, 0);
    EXPECT_EQ(b.strokes + b.zero_gradient, b.centres);
}

}  // namespace
}  // namespace isoink
