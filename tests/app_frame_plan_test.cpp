// The frame plan: which stages run and why the others do not, the frame's resolved values, and
// stage keys that let an animation reuse view-independent products (and only those).
#include "core/error.h"
#include "pipeline/frame_plan.h"
#include "pipeline/render_pipeline.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace isoink {
namespace {

namespace fs = std::filesystem;

json textured_scene(const std::string& texture) {
    json doc = json::parse(R"({
      "volumes": { "t": { "phantom": "torus", "size": 40 } },
      "surfaces": [ { "volume": "t", "isovalue": 0.0, "opacity": 0.4 } ],
      "image": { "width": 48, "height": 40, "samples": 1 } })");
    doc["surfaces"][0]["texture"] = {{"type", texture}};
    return doc;
}

const std::map<std::string, VolumeFacts> facts = {{"t", VolumeFacts{"torus 40", std::nullopt}}};

TEST(FramePlan, StagesFollowWhatTheTexturesAndLinesNeed) {
    const FramePlan contours = plan_frame(parse_scene(textured_scene("contours"), "s", ""), facts);
    for (const char* s : {"marching_cubes", "centres", "curvature", "bvh"}) {
        EXPECT_FALSE(contours.runs(s)) << s;
        EXPECT_EQ(contours.stage(s).reason, "no surface's texture needs it") << s;
    }
    EXPECT_TRUE(contours.runs("raycast"));
    EXPECT_EQ(contours.stage("lines").reason, "the scene draws no lines");
    const FramePlan spots = plan_frame(parse_scene(textured_scene("spots"), "s", ""), facts);
    EXPECT_TRUE(spots.runs("marching_cubes") && spots.runs("centres"));
    EXPECT_FALSE(spots.runs("curvature") || spots.runs("bvh"));
    const FramePlan hatch = plan_frame(parse_scene(textured_scene("hatch"), "s", ""), facts);
    for (const char* s : {"marching_cubes", "centres", "curvature", "bvh", "raycast"})
        EXPECT_TRUE(hatch.runs(s)) << s;
    // A vector output: lines only, no texture, no raycast.
    json doc = textured_scene("strokes");
    doc["lines"] = {{"contours", true}, {"recall", true}};
    const FramePlan svg = plan_frame(parse_scene(doc, "s", ""), facts, 0, /*lines_only=*/true);
    for (const char* s : {"marching_cubes", "curvature", "bvh", "raycast", "composite"}) {
        EXPECT_FALSE(svg.runs(s)) << s;
        EXPECT_EQ(svg.stage(s).reason, "the output holds lines only") << s;
    }
    EXPECT_TRUE(svg.runs("lines") && svg.runs("lines_reference"));
    EXPECT_TRUE(svg.runs("visibility"));  // the default style omits hidden lines
    doc["lines"]["style"] = {
        {"hidden",
         {{"omit", false}, {"width_px", 1.5}, {"color", {0, 0, 0}}, {"dash_px", json::array()}}}};
    const FramePlan alike = plan_frame(parse_scene(doc, "s", ""), facts, 0, true);
    EXPECT_FALSE(alike.runs("visibility"));
    EXPECT_EQ(alike.stage("visibility").reason, "hidden and visible lines are drawn alike");
}

TEST(FramePlan, KeysChangeExactlyWithTheInputsOfTheirStage) {
    json doc = textured_scene("strokes");
    doc["animation"] = {{"frames", 3},
                        {"camera", {{"azimuth_deg", {0, 90}}}},
                        {"surfaces", {{{"isovalue", {0.0, 0.0}}}}}};
    const Scene orbit = parse_scene(doc, "s", "");
    const FramePlan f0 = plan_frame(orbit, facts, 0), f2 = plan_frame(orbit, facts, 2);
    EXPECT_NE(f0.camera.azimuth_deg, f2.camera.azimuth_deg);
    // The camera is not an input of any texture stage.
    EXPECT_EQ(f0.surfaces[0].centres_key, f2.surfaces[0].centres_key);
    EXPECT_EQ(f0.surfaces[0].curvature_key, f2.surfaces[0].curvature_key);
    EXPECT_EQ(f0.surfaces[0].texture_key, f2.surfaces[0].texture_key);
    // A moving isovalue changes every key.
    doc["animation"]["surfaces"][0]["isovalue"] = {-1.0, 1.0};
    const Scene sweep = parse_scene(doc, "s", "");
    const FramePlan s0 = plan_frame(sweep, facts, 0), s1 = plan_frame(sweep, facts, 1);
    EXPECT_NE(s0.surfaces[0].centres_key, s1.surfaces[0].centres_key);
    EXPECT_NE(s0.surfaces[0].texture_key, s1.surfaces[0].texture_key);
    // Another kernel: new curvature and texture, same centres.
    json k = textured_scene("strokes");
    const FramePlan b = plan_frame(parse_scene(k, "s", ""), facts);
    k["surfaces"][0]["texture"]["kernel"] = "catmull-rom";
    const FramePlan c = plan_frame(parse_scene(k, "s", ""), facts);
    EXPECT_EQ(b.surfaces[0].centres_key, c.surfaces[0].centres_key);
    EXPECT_NE(b.surfaces[0].curvature_key, c.surfaces[0].curvature_key);
    EXPECT_NE(b.surfaces[0].texture_key, c.surfaces[0].texture_key);
    // Another volume identity (a changed file): every key.
    const std::map<std::string, VolumeFacts> other = {{"t", VolumeFacts{"torus 41", {}}}};
    EXPECT_NE(plan_frame(parse_scene(k, "s", ""), other).surfaces[0].centres_key,
              c.surfaces[0].centres_key);
    // Strokes and random strokes share centres, not textures.
    json r = textured_scene("random_strokes");
    const FramePlan rp = plan_frame(parse_scene(r, "s", ""), facts);
    EXPECT_EQ(rp.surfaces[0].centres_key, b.surfaces[0].centres_key);
    EXPECT_EQ(rp.surfaces[0].curvature_key, 0u);
    EXPECT_NE(rp.surfaces[0].texture_key, b.surfaces[0].texture_key);
}

TEST(FramePlan, PercentIsovaluesNeedAPrescription) {
    json doc = textured_scene("none");
    doc["surfaces"][0].erase("isovalue");
    doc["surfaces"][0]["isovalue_percent"] = 50.0;
    const Scene s = parse_scene(doc, "scene.json", "");
    try {
        plan_frame(s, facts);
        FAIL() << "no prescription";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("surfaces[0].isovalue_percent"), std::string::npos)
            << e.what();
    }
    const std::map<std::string, VolumeFacts> rx = {{"t", VolumeFacts{"torus 40", 60.0}}};
    EXPECT_DOUBLE_EQ(plan_frame(s, rx).surfaces[0].isovalue, 30.0);
    EXPECT_DOUBLE_EQ(s.surfaces[0].isovalue_percent.value(), 50.0);  // the scene is not modified
}

TEST(FramePlan, TheRtPlanIsReadOnceForEveryFrame) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const std::string dir = test::scratch_dir("plan_rx");
    fs::copy_file(data + "/rt_mcsquare_prostate/Plan.dcm", dir + "/plan.dcm");
    json doc = textured_scene("none");
    doc["volumes"]["t"]["plan"] = "plan.dcm";
    doc["surfaces"][0].erase("isovalue");
    doc["surfaces"][0]["isovalue_percent"] = 50.0;
    doc["animation"] = {{"frames", 3}, {"surfaces", {{{"isovalue_percent", {50.0, 100.0}}}}}};
    doc["output"] = "f_%d.png";
    const Scene s = parse_scene(doc, dir + "/scene.json", dir);
    Report report;
    const LoadedVolumes loaded = load_volumes(s, report);
    ASSERT_EQ(loaded.facts.at("t").prescription_gy.value_or(0), 76.0);
    fs::remove(dir + "/plan.dcm");  // later frames must not need the file
    EXPECT_DOUBLE_EQ(plan_frame(s, loaded.facts, 1).surfaces[0].isovalue, 0.75 * 76.0);
    EXPECT_DOUBLE_EQ(plan_frame(s, loaded.facts, 2).surfaces[0].isovalue, 76.0);
}

TEST(FramePlan, AnOrbitReusesItsTexturesAndGivesTheBitsOfEachStill) {
    const std::string dir = test::scratch_dir("plan_orbit");
    json doc = textured_scene("strokes");
    doc["surfaces"][0]["texture"]["spacing_mm"] = 2.0;
    doc["animation"] = {{"frames", 3}, {"camera", {{"azimuth_deg", {0, 60}}}}};
    doc["output"] = "f_%d.png";
    test::write_text(dir + "/orbit.json", doc.dump());
    auto r = test::run_isoink("render " + dir + "/orbit.json -q --report " + dir + "/r.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(dir + "/r.json");
    const json report = json::parse(in);
    const json& frames = report.at("frames");
    ASSERT_EQ(frames.size(), 3u);
    for (std::size_t f = 0; f < 3; ++f)
        for (const json& st : frames[f].at("stages")) {
            const std::string name = st.at("name");
            if (name != "marching_cubes" && name != "centres" && name != "curvature" &&
                name != "bvh")
                continue;
            EXPECT_EQ(st.value("reused", false), f > 0) << "frame " << f << " " << name;
            EXPECT_FALSE(st.at("skipped").get<bool>()) << name;
        }
    // Frame 1 (azimuth 30°) is the still rendered at 30°, bit for bit.
    doc.erase("animation");
    doc["camera"] = {{"orbit", {{"azimuth_deg", 30.0}}}};
    doc["output"] = "still.png";
    test::write_text(dir + "/still.json", doc.dump());
    r = test::run_isoink("render " + dir + "/still.json -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream a(dir + "/f_1.png", std::ios::binary), b(dir + "/still.png", std::ios::binary);
    const std::string fa((std::istreambuf_iterator<char>(a)), {}),
        fb((std::istreambuf_iterator<char>(b)), {});
    ASSERT_FALSE(fa.empty());
    EXPECT_TRUE(fa == fb) << "frame 1 differs from the still at the same azimuth";
}

}  // namespace
}  // namespace isoink
