// The line family table drives the scene and the line stages: each row's key, read through the
// scene's parser, draws that family and only it, makes line functions of its kind, and its
// errors name the key's path. Adding a family is its row, its g and its sample below.
#include "core/error.h"
#include "lines/line_families.h"
#include "pipeline/frame_plan.h"
#include "scene/scene.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

namespace isoink {
namespace {

json scene_with_lines(const json& lines) {
    json doc = json::parse(R"({
      "volumes": { "s": { "phantom": "sphere", "size": 16, "extent_mm": 16, "radius_mm": 5 } },
      "surfaces": [ { "volume": "s", "isovalue": 0.0 } ],
      "output": "out.png"
    })");
    doc["lines"] = lines;
    return doc;
}

std::string error_of(const json& lines) {
    try {
        parse_scene(scene_with_lines(lines), "scene.json", "/base");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// A value of each family's `drawn by` key that draws it. A family without one fails here.
const std::map<std::string, json> samples = {
    {"contours", true},
    {"suggestive", true},
    {"planes", json::parse(R"([{"axis": "y", "offset_mm": 1.5}, {"axis": "z", "offset_mm": 0}])")},
    {"terminator", json::array({0, 0, 2})},
};

TEST(LineFamilyTable, EachRowsKeyDrawsItsFamilyAndOnlyIt) {
    for (const LineFamily& f : line_families()) {
        ASSERT_TRUE(samples.count(f.enabled)) << f.name << ": no sample for lines." << f.enabled;
        bool documented = false;
        for (const LineFamilyKey& k : f.keys) documented |= std::string(k.name) == f.enabled;
        EXPECT_TRUE(documented) << f.name << ": its key " << f.enabled << " is not in its keys";

        json lines = {{"contours", false}};
        lines[f.enabled] = samples.at(f.enabled);
        const Scene s = parse_scene(scene_with_lines(lines), "scene.json", "/base");
        for (const LineFamily& g : line_families())
            EXPECT_EQ(g.drawn(s.lines.families), g.type == f.type) << f.name << " vs " << g.name;
        EXPECT_TRUE(any_line_family_drawn(s.lines.families));

        CameraSpec spec;
        spec.eye = vec3(0, -50, 10);
        const Camera camera(spec, 32, 32);
        LineFamilyContext c;
        c.camera = &camera;
        c.curvedness = 0.2;
        c.diagonal_mm = 10.0;
        const std::vector<LineFunction> fns = line_functions(s.lines.families, c);
        ASSERT_FALSE(fns.empty()) << f.name;
        for (const LineFunction& fn : fns) EXPECT_EQ(fn.kind, f.type) << f.name;
        if (f.needs_camera)
            for (const LineFunction& fn : fns) EXPECT_EQ(fn.camera, &camera) << f.name;
    }
    // Nothing drawn: no line stage.
    const Scene none = parse_scene(scene_with_lines({{"contours", false}}), "scene.json", "/b");
    EXPECT_FALSE(any_line_family_drawn(none.lines.families));
}

TEST(LineFamilyTable, RowsMakeTheFunctionsTheirKeysSay) {
    const Scene s =
        parse_scene(scene_with_lines(json::parse(R"({"contour_confirm": 0.25, "suggestive": true,
            "suggestive_threshold": 0.5, "terminator": [3, 0, 4],
            "planes": [{"axis": "x", "offset_mm": -2}, {"axis": "z", "offset_mm": 7}]})")),
                    "scene.json", "/base");
    LineFamilyContext c;
    c.interior = true;
    c.curvedness = 0.2;
    c.diagonal_mm = 10.0;
    const std::vector<LineFunction> fns = line_functions(s.lines.families, c);
    ASSERT_EQ(fns.size(), 5u);  // in table order: contour, suggestive, two planes, terminator
    EXPECT_EQ(fns[0].kind, LineType::contour);
    EXPECT_EQ(fns[0].confirm, 0.25);
    EXPECT_TRUE(fns[0].radial);
    EXPECT_EQ(fns[1].kind, LineType::suggestive);
    EXPECT_DOUBLE_EQ(fns[1].epsilon, 0.5 * 0.2 * 0.2);  // threshold × κ²
    EXPECT_EQ(fns[2].plane, 0);
    EXPECT_EQ(fns[2].normal, vec3(1, 0, 0));
    EXPECT_EQ(fns[2].offset_mm, -2.0);
    EXPECT_EQ(fns[3].plane, 1);
    EXPECT_EQ(fns[3].offset_mm, 7.0);
    EXPECT_EQ(fns[4].kind, LineType::terminator);
    EXPECT_NEAR(glm::length(fns[4].normal - vec3(0.6, 0, 0.8)), 0.0, 1e-15);
    // The absolute form: ε / L².
    const Scene a = parse_scene(
        scene_with_lines({{"suggestive", true}, {"contours", false}, {"suggestive_epsilon", 30.0}}),
        "scene.json", "/base");
    EXPECT_DOUBLE_EQ(line_functions(a.lines.families, c)[0].epsilon, 30.0 / 100.0);
}

TEST(LineFamilyTable, TheSetupSmoothsAndScalesOnlyForWhatReadsIt) {
    auto lines_of = [](const json& l) {
        return parse_scene(scene_with_lines(l), "scene.json", "/base").lines;
    };
    // Cutting planes and the terminator read neither the smoothed field nor the scale.
    const LinesEntry planes = lines_of(json::parse(
        R"({"contours": false, "terminator": [0, 0, 1], "planes": [{"axis": "x", "offset_mm": 0}]})"));
    EXPECT_FALSE(line_setup_smooths(planes));
    EXPECT_FALSE(line_setup_scales(planes));
    // Contours confirm against the smoothed normal unless confirmation is off.
    EXPECT_TRUE(line_setup_smooths(lines_of({{"contours", true}})));
    const LinesEntry unconfirmed = lines_of({{"contour_confirm", 1.0}});
    EXPECT_FALSE(line_setup_smooths(unconfirmed));
    EXPECT_TRUE(line_setup_scales(unconfirmed));  // their strengths are relative
    // Interior flags read s on contours.
    EXPECT_TRUE(line_setup_smooths(lines_of(json::parse(
        R"({"contour_confirm": 1, "style": {"rules": [{"when": {"interior": true}, "omit": true}]}})"))));
    EXPECT_TRUE(line_setup_smooths(lines_of({{"contours", false}, {"suggestive", true}})));
    // Coherence needs the scale's chance points.
    EXPECT_TRUE(line_setup_scales(
        lines_of({{"contours", false}, {"coherence", true}, {"terminator", {1, 0, 0}}})));
}

TEST(LineFamilyTable, ErrorsNameTheFamilysKey) {
    EXPECT_NE(error_of(json::parse(R"({"planes": [{"axis": "w", "offset_mm": 0}]})"))
                  .find("lines.planes[0].axis: expected \"x\", \"y\" or \"z\""),
              std::string::npos)
        << error_of(json::parse(R"({"planes": [{"axis": "w", "offset_mm": 0}]})"));
    EXPECT_NE(error_of(json::parse(R"({"planes": [{"axis": "x", "offset_mm": 0, "tilt": 1}]})"))
                  .find("lines.planes[0]"),
              std::string::npos);
    EXPECT_NE(error_of(json::parse(R"({"planes": [7]})")).find("lines.planes[0]"),
              std::string::npos)
        << error_of(json::parse(R"({"planes": [7]})"));
    json seven = json::array();
    for (int i = 0; i < 7; ++i) seven.push_back({{"axis", "x"}, {"offset_mm", i}});
    EXPECT_NE(error_of({{"planes", seven}}).find("at most six"), std::string::npos);
    EXPECT_NE(error_of({{"terminator", {0, 0, 0}}}).find("lines.terminator: expected a non-zero"),
              std::string::npos)
        << error_of({{"terminator", {0, 0, 0}}});
    EXPECT_NE(error_of({{"contour_confirm", 2}}).find("lines.contour_confirm"), std::string::npos);
    EXPECT_NE(error_of({{"suggestive", "yes"}}).find("lines.suggestive"), std::string::npos);
    // A key no family and no shared setting reads is still refused.
    EXPECT_NE(error_of({{"ridges", true}}).find("ridges"), std::string::npos)
        << error_of({{"ridges", true}});
}

}  // namespace
}  // namespace isoink
