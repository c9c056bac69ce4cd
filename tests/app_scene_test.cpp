// Scene files: every key checked, errors that name the JSON path, overrides, the skipped stages
// the report lists.
#include "core/error.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene.h"
#include "scene/scene_overrides.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <map>

namespace isoink {
namespace {

json small_scene() {
    return json::parse(R"({
      "volumes": { "s": { "phantom": "sphere", "size": 24, "extent_mm": 24, "radius_mm": 8 } },
      "surfaces": [ { "volume": "s", "isovalue": 0.0, "opacity": 0.5, "color": [1, 0.5, 0.2] },
                    { "volume": "s", "isovalue": 4.0 } ],
      "camera": { "orbit": { "azimuth_deg": 10, "elevation_deg": 5 }, "fov_deg": 25 },
      "image": { "width": 40, "height": 30, "samples": 2 },
      "output": "out.png"
    })");
}

std::string error_of(const json& doc) {
    try {
        parse_scene(doc, "scene.json", "/base");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

TEST(Scene, ParsesTheDesignShape) {
    const Scene s = parse_scene(small_scene(), "scene.json", "/base");
    ASSERT_EQ(s.surfaces.size(), 2u);
    EXPECT_EQ(s.surfaces[0].opacity, 0.5);
    EXPECT_EQ(s.surfaces[1].opacity, 1.0);
    EXPECT_EQ(s.image.width, 40);
    EXPECT_EQ(s.render.samples, 2);
    EXPECT_EQ(s.output, "/base/out.png");
    EXPECT_EQ(s.volumes[0].phantom, "sphere");
    EXPECT_EQ(s.volumes[0].phantom_params.at("radius_mm"), 8.0);
}

TEST(Scene, UnknownKeysAreRejectedWithTheirPath) {
    json d = small_scene();
    d["surfaces"][1]["colr"] = {1, 0, 0};
    const std::string m = error_of(d);
    EXPECT_NE(m.find("scene.json: surfaces[1].colr: unknown key"), std::string::npos) << m;
    EXPECT_NE(m.find("color"), std::string::npos) << "lists the known keys: " << m;
    d = small_scene();
    d["camera"]["orbit"]["azimuth"] = 3;
    EXPECT_NE(error_of(d).find("camera.orbit.azimuth: unknown key"), std::string::npos)
        << error_of(d);
    d = small_scene();
    d["extra"] = 1;
    EXPECT_NE(error_of(d).find("extra: unknown key"), std::string::npos);
}

TEST(Scene, WrongTypesAndRangesNameThePathAndWhatWasExpected) {
    json d = small_scene();
    d["surfaces"][0]["isovalue"] = "high";
    EXPECT_NE(error_of(d).find("surfaces[0].isovalue: expected a number, found a string \"high\""),
              std::string::npos)
        << error_of(d);
    d = small_scene();
    d["surfaces"][0]["opacity"] = 1.5;
    EXPECT_NE(error_of(d).find("surfaces[0].opacity: expected a number in [0"), std::string::npos)
        << error_of(d);
    d = small_scene();
    d["surfaces"][0]["volume"] = "dose";
    EXPECT_NE(error_of(d).find("the name of a volume"), std::string::npos) << error_of(d);
    d = small_scene();
    d["image"]["width"] = 0;
    EXPECT_NE(error_of(d).find("image.width: expected an integer in [1, 32768]"), std::string::npos)
        << error_of(d);
    d = small_scene();
    d["volumes"]["s"]["radius"] = 3;  // a phantom parameter that does not exist
    Scene s = parse_scene(d, "scene.json", "");
    Report report;
    try {
        render_scene(s, report);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("unknown parameter 'radius'"), std::string::npos)
            << e.what();
    }
}

TEST(Scene, MissingVolumeFileNamesIt) {
    json d = small_scene();
    d["volumes"]["s"] = {{"file", "nope.nrrd"}};
    const Scene s = parse_scene(d, "scene.json", "/tmp/nowhere");
    Report report;
    try {
        render_scene(s, report);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/tmp/nowhere/nope.nrrd: no such file"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Scene, OverridesSetKeysByPath) {
    json d = small_scene();
    apply_override(d, "camera.fov_deg=12.5");
    apply_override(d, "surfaces[1].isovalue=3");
    apply_override(d, "surfaces.0.color=[0,0,1]");
    apply_override(d, "render.method=march");
    const Scene s = parse_scene(d, "scene.json", "");
    EXPECT_EQ(s.camera.fov_deg, 12.5);
    EXPECT_EQ(s.surfaces[1].isovalue, 3.0);
    EXPECT_EQ(s.surfaces[0].color, vec3(0, 0, 1));
    EXPECT_EQ(s.render.method, IntersectMethod::march);
    EXPECT_THROW(apply_override(d, "surfaces[5].isovalue=1"), UsageError);
    EXPECT_THROW(apply_override(d, "novalue"), UsageError);
    // null removes a key, so the other of a pair can take its place; absent keys stay absent.
    apply_override(d, "camera.fov_deg=null");
    EXPECT_FALSE(d["camera"].contains("fov_deg"));
    apply_override(d, "camera.nothing.deeper=null");
    EXPECT_FALSE(d["camera"].contains("nothing"));
    EXPECT_NE(parse_scene(d, "scene.json", "").camera.fov_deg, 12.5);
}

TEST(Scene, ReportListsSkippedStagesAndSettings) {
    const Scene s = parse_scene(small_scene(), "scene.json", "");
    Report report;
    const Film film = render_scene(s, report);
    EXPECT_TRUE(test::film_is_finite(film));
    const json j = report.to_json();
    for (const char* stage :
         {"marching_cubes", "curvature", "centres", "bvh", "lines", "visibility"}) {  // untextured
        bool skipped = false;
        EXPECT_TRUE(report.has_stage(stage, &skipped)) << stage;
        EXPECT_TRUE(skipped) << stage;
    }
    bool skipped = true;
    EXPECT_TRUE(report.has_stage("raycast", &skipped));
    EXPECT_FALSE(skipped);
    EXPECT_EQ(j["settings"]["samples"], 2);
    EXPECT_EQ(j["settings"]["intersection"], "exact");
    for (const auto& st : j["stages"])
        if (st["name"] == "raycast") EXPECT_EQ(st["rays"].get<std::uint64_t>(), 40u * 30u * 2u);
    EXPECT_GT(j["peak_rss_mb"].get<double>(), 0.0);
}

std::map<std::string, json> stages_of(const Report& report) {
    std::map<std::string, json> out;
    const json j = report.to_json();
    for (const auto& s : j["stages"]) out[s["name"].get<std::string>()] = s;
    return out;
}

TEST(Scene, AContourSceneRunsNoMeshCurvatureOrBvhAndAStrokeSceneRunsAll) {
    json d = small_scene();
    d["surfaces"][0]["texture"] = {{"type", "contours"},
                                   {"contour_spacing_mm", 2.0},
                                   {"contour_width_mm", 0.5},
                                   {"contour_axes", "xz"}};
    Report contours;
    render_scene(parse_scene(d, "scene.json", ""), contours);
    auto st = stages_of(contours);
    for (const char* s : {"marching_cubes", "curvature", "centres", "bvh"})
        EXPECT_TRUE(st[s]["skipped"].get<bool>()) << s;
    EXPECT_GT(st["raycast"]["texture_covered"].get<double>(), 0.0);

    d["surfaces"][0]["texture"] = {{"type", "strokes"}, {"spacing_mm", 2.0}, {"length_mm", 4.0}};
    Report strokes;
    render_scene(parse_scene(d, "scene.json", ""), strokes);
    st = stages_of(strokes);
    for (const char* s : {"marching_cubes", "curvature", "centres", "bvh"})
        EXPECT_FALSE(st[s]["skipped"].get<bool>()) << s;
    EXPECT_GT(st["marching_cubes"]["triangles"].get<double>(), 100.0);
    EXPECT_GT(st["bvh"]["strokes"].get<double>(), 50.0);
    EXPECT_EQ(st["bvh"]["strokes"], st["centres"]["centres"]);
    EXPECT_GT(st["raycast"]["texture_covered"].get<double>(), 0.0);

    // Spots need centres but no curvature or BVH; random strokes need a BVH but no curvature.
    d["surfaces"][0]["texture"] = {{"type", "spots"}, {"spacing_mm", 2.0}, {"radius_mm", 0.8}};
    Report spots;
    render_scene(parse_scene(d, "scene.json", ""), spots);
    st = stages_of(spots);
    EXPECT_FALSE(st["centres"]["skipped"].get<bool>());
    EXPECT_TRUE(st["curvature"]["skipped"].get<bool>());
    EXPECT_TRUE(st["bvh"]["skipped"].get<bool>());
    d["surfaces"][0]["texture"] = {{"type", "random_strokes"}, {"spacing_mm", 2.0}};
    Report random;
    render_scene(parse_scene(d, "scene.json", ""), random);
    st = stages_of(random);
    EXPECT_TRUE(st["curvature"]["skipped"].get<bool>());
    EXPECT_FALSE(st["bvh"]["skipped"].get<bool>());
}

TEST(Scene, TextureKeysAreChecked) {
    json d = small_scene();
    d["surfaces"][0]["texture"] = {{"type", "contours"}, {"lenght_mm", 3}};
    EXPECT_NE(error_of(d).find("surfaces[0].texture.lenght_mm: unknown key"), std::string::npos)
        << error_of(d);
    d["surfaces"][0]["texture"] = {{"type", "contours"}, {"contour_axes", "xw"}};
    EXPECT_NE(error_of(d).find("letters from xyz"), std::string::npos) << error_of(d);
    d["surfaces"][0]["texture"] = {{"type", "hatching"}};
    EXPECT_NE(error_of(d).find("one of none, strokes, random_strokes, spots, contours, hatch"),
              std::string::npos)
        << error_of(d);
    d["surfaces"][0]["texture"] = {{"type", "strokes"}, {"kernel", "cubic"}};
    EXPECT_NE(error_of(d).find("texture.kernel: expected one of trilinear, catmull-rom, bspline3"),
              std::string::npos);
}

TEST(Animation, FrameNamesFillTheFirstNumberField) {
    EXPECT_EQ(frame_output("out/frame_%04d.png", 7), "out/frame_0007.png");
    EXPECT_EQ(frame_output("f%d.png", 123), "f123.png");
    EXPECT_EQ(frame_output("a_%3d.exr", 5), "a_  5.exr");
    EXPECT_EQ(frame_output("100%%_%02d.png", 3), "100%_03.png");
    EXPECT_EQ(frame_output("plain.png", 3), "plain.png");
    EXPECT_EQ(frame_output("%s.png", 3), "%s.png");
    EXPECT_EQ(frame_output("f%3333333333d.png", 3), "f%3333333333d.png");  // no field: too wide
}

TEST(Animation, FramesInterpolateTheOrbitAndTheIsovalues) {
    json doc = small_scene();
    doc["output"] = "out/f_%03d.png";
    doc["animation"] =
        json::parse(R"({"frames": 4, "camera": {"azimuth_deg": [0, 90], "distance_mm": [100, 130]},
                                       "surfaces": [{"isovalue": [-1, 2]}]})");
    const Scene s = parse_scene(doc, "scene.json", "/base");
    ASSERT_EQ(s.animation.frames, 4);
    const std::map<std::string, VolumeFacts> facts = {{"s", VolumeFacts{"s", std::nullopt}}};
    const FramePlan f2 = plan_frame(s, facts, 2);
    EXPECT_DOUBLE_EQ(f2.camera.azimuth_deg, 60.0);
    EXPECT_DOUBLE_EQ(*f2.camera.distance_mm, 120.0);
    EXPECT_DOUBLE_EQ(f2.surfaces[0].isovalue, 1.0);
    EXPECT_DOUBLE_EQ(f2.surfaces[1].isovalue, 4.0);  // not animated
    EXPECT_DOUBLE_EQ(f2.camera.elevation_deg, 5.0);
    EXPECT_EQ(frame_output(s.output, 2), "/base/out/f_002.png");
    // The parsed scene is not modified: its own values stay.
    EXPECT_DOUBLE_EQ(s.camera.azimuth_deg, 10.0);
    EXPECT_DOUBLE_EQ(s.surfaces[0].isovalue, 0.0);
}

TEST(Animation, BadKeysNameTheirPath) {
    json doc = small_scene();
    doc["animation"] = {{"frames", 3}};
    EXPECT_NE(error_of(doc).find("output: expected a name with the frame number"),
              std::string::npos)
        << error_of(doc);
    doc["output"] = "f_%d.png";
    doc["animation"] = json::parse(R"({"frames": 3, "camera": {"azimuth_deg": [0]}})");
    EXPECT_NE(error_of(doc).find("animation.camera.azimuth_deg"), std::string::npos)
        << error_of(doc);
    doc["animation"] = json::parse(R"({"frames": 3, "surfaces": [{}, {}, {}]})");
    EXPECT_NE(error_of(doc).find("animation.surfaces"), std::string::npos) << error_of(doc);
    doc["animation"] = json::parse(
        R"({"frames": 3, "surfaces": [{"isovalue": [0, 1], "isovalue_percent": [1, 2]}]})");
    EXPECT_NE(error_of(doc).find("either isovalue or isovalue_percent"), std::string::npos)
        << error_of(doc);
    doc["animation"] = json::parse(R"({"frames": 3, "spin": true})");
    EXPECT_NE(error_of(doc).find("spin"), std::string::npos) << error_of(doc);
    doc["animation"] = json::parse(R"({"frames": 3, "strokes": "sometimes"})");
    EXPECT_NE(error_of(doc).find("animation.strokes: expected \"carry\" or \"reseed\""),
              std::string::npos)
        << error_of(doc);
}

TEST(LineRules, ParseCheckAndResolve) {
    json doc = small_scene();
    doc["lines"] = json::parse(R"({"suggestive": true, "planes": [{"axis": "z", "offset_mm": 1}],
        "style": {"rules": [{"when": {"type": "suggestive"}, "color": [1, 0, 0]},
                            {"when": {"interior": true}, "omit": true},
                            {"when": {"side": {"plane": 0, "side": "negative"}}, "dash_px": [2, 2]}]}})");
    const Scene s = parse_scene(doc, "scene.json", "/base");
    ASSERT_EQ(s.lines.style.rules.size(), 3u);
    EXPECT_TRUE(s.lines.families.suggestive);
    EXPECT_TRUE(s.lines.style.uses_interior());
    EXPECT_EQ(*s.lines.style.rules[0].type, LineType::suggestive);
    EXPECT_FALSE(s.lines.style.rules[2].side_positive);
    ASSERT_EQ(s.lines.style.planes.size(), 1u);
    doc["lines"] = json::parse(
        R"({"style": {"rules": [{"when": {"side": {"plane": 0, "side": "negative"}}}]}})");
    EXPECT_NE(error_of(doc).find("there are none"), std::string::npos) << error_of(doc);
    doc["lines"] = json::parse(R"({"style": {"rules": [{"when": {"kind": "contour"}}]}})");
    EXPECT_NE(error_of(doc).find("lines.style.rules[0].when"), std::string::npos) << error_of(doc);
    doc["lines"] = json::parse(R"({"style": {"rules": [{"when": {"type": "ridge"}}]}})");
    EXPECT_NE(error_of(doc).find("\"contour\", \"suggestive\", \"plane\" or \"terminator\""),
              std::string::npos)
        << error_of(doc);
    doc["lines"] = json::parse(R"({"seeding": "psychic"})");
    EXPECT_NE(error_of(doc).find("lines.seeding"), std::string::npos) << error_of(doc);
}

}  // namespace
}  // namespace isoink
