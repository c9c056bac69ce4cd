// `isoink gauge make` and `isoink gauge score` against what is known: on a sphere seen through
// an orthographic camera every probe's normal is the sphere's (p − c)/r and its curvatures 1/r,
// and every probe keeps clear of the silhouette, the image's edges and the other probes; answers
// made from the key by a known error score exactly that error, random ones the chance level the
// key implies; and every kind of bad answers file is refused by name, with no report written.
#include "core/random.h"
#include "gauge/gauge_probes.h"
#include "metrics/gauge_stats.h"
#include "pipeline/render_pipeline.h"
#include "plan_folder.h"
#include "scene/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

namespace isoink {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// A transparent sphere (r = 24 mm) seen from the front, orthographic, 80 mm tall in 256 px.
std::string sphere_scene(const std::string& dir) {
    test::write_text(dir + "/sphere.json", R"({
        "volumes": {"s": {"phantom": "sphere", "size": 64}},
        "surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.35, "color": [0.3, 0.5, 0.9],
                      "texture": {"type": "spots", "spacing_mm": 3}}],
        "camera": {"projection": "orthographic", "eye": [0, -200, 0], "target": [0, 0, 0],
                   "up": [0, 0, 1], "height_mm": 80},
        "image": {"width": 256, "height": 256, "samples": 2}})");
    return dir + "/sphere.json";
}

std::string make_kit(const std::string& dir, const std::string& extra = "") {
    const std::string kit = dir + "/kit";
    const test::CommandResult r =
        test::run_isoink("gauge make '" + sphere_scene(dir) + "' -o '" + kit +
                         "' --textures none,spots,contours --probes 10 --repeats 2 -q" + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return kit;
}

vec3 v3(const json& j) { return vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>()); }

TEST(GaugeCommand, SphereProbesCarryTheSpheresNormalsAndKeepClear) {
    const std::string dir = test::scratch_dir("gauge_sphere");
    const std::string kit = make_kit(dir);
    const json key = json::parse(test::read_file(kit + "/key.json"));
    ASSERT_EQ(key["probes"].size(), 10u);
    ASSERT_EQ(key["trials"].size(), 10u * 3u * 2u);  // probes × textures × repeats
    const double ppm = 256.0 / 80.0, radius_px = 24.0 * ppm;
    for (const json& p : key["probes"]) {
        const vec3 w = v3(p["world_mm"]), n = v3(p["normal_view"]);
        EXPECT_NEAR(glm::length(w), 24.0, 0.05) << p.dump();
        // View space of an eye at −y looking +y with z up: x right = +x, y up = +z, z = −y.
        const vec3 truth = glm::normalize(vec3(w.x, w.z, -w.y));
        EXPECT_LT(angle_deg(n, truth), 0.5) << p.dump();
        EXPECT_NEAR(p["k1"].get<double>(), 1.0 / 24.0, 0.002) << p.dump();
        EXPECT_NEAR(p["k2"].get<double>(), 1.0 / 24.0, 0.002) << p.dump();
        EXPECT_LE(slant_deg(n), 72.0 + 1e-9);
        // Clear of the silhouette (the circle of r·ppm about the image centre) by the ring (3 %
        // of 256, at least 12 px), and of the edges by 6 %.
        const double x = p["pixel"][0].get<int>() + 0.5, y = p["pixel"][1].get<int>() + 0.5;
        EXPECT_GE(radius_px - std::hypot(x - 128.0, y - 128.0), 12.0 - 1.0) << p.dump();
        EXPECT_GE(std::min({x, y, 256 - x, 256 - y}), 0.06 * 256 - 1.0);
        for (const json& q : key["probes"])
            if (q["id"] != p["id"])
                EXPECT_GE(std::hypot(x - q["pixel"][0].get<int>() - 0.5,
                                     y - q["pixel"][1].get<int>() - 0.5),
                          0.09 * 256 - 1e-9);
    }
    // The page lists trials by id, image and pixel only: no normal of a scored trial.
    const std::string html = test::read_file(kit + "/index.html");
    const std::string tag = "<script id=\"kit-data\" type=\"application/json\">";
    const std::size_t a = html.find(tag);
    ASSERT_NE(a, std::string::npos);
    const std::size_t b = html.find("</script>", a);
    const json data = json::parse(html.substr(a + tag.size(), b - a - tag.size()));
    ASSERT_EQ(data["trials"].size(), key["trials"].size());
    for (const json& t : data["trials"]) {
        EXPECT_EQ(t.size(), 3u) << t.dump();
        EXPECT_FALSE(t.contains("normal_view"));
    }
    EXPECT_EQ(data["kit"], key["kit"]);
    for (const char* image :
         {"stimuli/scene_none.png", "stimuli/scene_spots.png", "stimuli/scene_contours.png"})
        EXPECT_TRUE(fs::exists(kit + "/" + image)) << image;
    // The same options, the same kit; a folder that is not a kit's is refused.
    const std::string again = make_kit(dir);
    EXPECT_EQ(json::parse(test::read_file(again + "/key.json"))["kit"], key["kit"]);
    fs::create_directories(dir + "/other");
    test::write_text(dir + "/other/notes.txt", "mine");
    const test::CommandResult r =
        test::run_isoink("gauge make '" + dir + "/sphere.json' -o '" + dir + "/other' -q");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("not a gauge kit"), std::string::npos) << r.err;
    EXPECT_EQ(test::read_file(dir + "/other/notes.txt"), "mine");
    // No transparent surface; an unknown texture.
    const test::CommandResult o = test::run_isoink("gauge make '" + dir + "/sphere.json' -o '" +
                                                   dir + "/k2' --set surfaces[0].opacity=1 -q");
    EXPECT_NE(o.exit_code, 0);
    EXPECT_NE(o.err.find("no transparent surface"), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(dir + "/k2"));
    const test::CommandResult t = test::run_isoink("gauge make '" + dir + "/sphere.json' -o '" +
                                                   dir + "/k3' --textures strokes,stripes -q");
    EXPECT_NE(t.exit_code, 0);
    EXPECT_NE(t.err.find("'stripes'"), std::string::npos) << t.err;
}

// A figure's legend, title and scale bar are drawn over the image after the render: a probe under
// them would set a gauge on a box, not on the surface. A sphere that fills the frame, under all
// of them: probes without the boxes land there, probes with them do not.
TEST(GaugeCommand, ProbesKeepOutOfTheFiguresAnnotations) {
    const json doc = json::parse(R"({
        "volumes": {"s": {"phantom": "sphere", "size": 64}},
        "surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.35, "label": "the sphere"}],
        "camera": {"projection": "orthographic", "eye": [0, -200, 0], "target": [0, 0, 0],
                   "up": [0, 0, 1], "height_mm": 30},
        "annotations": {"legend": true, "title": "A title", "scale_bar": true},
        "image": {"width": 256, "height": 256, "samples": 1}})");
    const Scene scene = parse_scene(doc, "annotated", "");
    Report report;
    const LoadedVolumes loaded = load_volumes(scene, report);
    const FramePlan plan = plan_frame(scene, loaded.facts);
    const RenderProducts p = render_frame(scene, loaded, plan, report);
    ASSERT_TRUE(p.annotations);
    const AnnotationBoxes boxes = annotation_boxes(*p.annotations, 256, 256);
    ASSERT_TRUE(boxes.legend && boxes.scale_bar);
    ProbeOptions o;
    o.count = 60;
    o.spacing_px = 12;
    const auto under = [&](const std::vector<GaugeProbe>& probes) {
        int n = 0;
        for (const GaugeProbe& g : probes) {
            const double x = g.pixel_x + 0.5, y = g.pixel_y + 0.5;
            for (const auto& r : {*boxes.legend, *boxes.scale_bar})
                n += x >= r.x && x <= r.x + r.w && y >= r.y && y <= r.y + r.h;
            n += !(y >= boxes.free.y && y <= boxes.free.y + boxes.free.h);
        }
        return n;
    };
    EXPECT_GT(under(choose_probes(loaded, plan, p.camera, p.film, o)), 0)
        << "the test's sphere reaches under the boxes";
    o.free = boxes.free;
    o.keep_out = {*boxes.legend, *boxes.scale_bar};
    if (boxes.orientation) o.keep_out.push_back(*boxes.orientation);
    const std::vector<GaugeProbe> kept = choose_probes(loaded, plan, p.camera, p.film, o);
    EXPECT_GT(kept.size(), 10u);
    EXPECT_EQ(under(kept), 0);
}

// A plan's export folder makes a kit of its standard figure: the stroked prescription level
// probed (a shell of 9.4 mm about the 9 mm PTV, which shows through it), the PTV behind it with
// --target-probes.
TEST(GaugeCommand, APlanFolderMakesAKitOfItsFigure) {
    const std::string dir = test::export_folder(40.0);
    const std::string out = test::scratch_dir("gauge_plan");
    const test::CommandResult r =
        test::run_isoink("gauge make '" + dir + "' -o '" + out +
                         "/kit' --textures strokes,none --probes 4 "
                         "--practice 0 --repeats 1 --set image.samples=1 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json key = json::parse(test::read_file(out + "/kit/key.json"));
    EXPECT_EQ(key["scene"], dir);
    EXPECT_GE(key["probes"].size(), 2u) << r.err;
    for (const json& p : key["probes"]) {
        // On the 40 Gy isodose: the Gaussian dose 50 exp(−ρ²/2σ²) falls to 40 Gy at ρ = 9.35 mm.
        const double rho = glm::length(v3(p["world_mm"]));
        EXPECT_NEAR(rho, 14.0 * std::sqrt(2.0 * std::log(50.0 / 40.0)), 0.3) << p.dump();
    }
}

// Answers made from the key: each normal turned by `degrees` about an axis perpendicular to it
// (per probe and texture, so repeats agree), or uniform on the hemisphere facing the eye.
json answers(const json& key, const std::string& observer, double degrees, bool random_answers) {
    json out = {{"observer", observer}, {"kit", key["kit"]}, {"answers", json::array()}};
    std::uint64_t state = 99;
    for (const json& t : key["trials"]) {
        const vec3 n = v3(t["normal_view"]);
        vec3 set;
        if (random_answers) {
            const double u = unit_double(splitmix64(state)), v = unit_double(splitmix64(state));
            set = hemisphere_normal(u, v);
        } else {
            std::uint64_t s = std::hash<std::string>{}(t["probe"].get<std::string>() +
                                                       t["texture"].get<std::string>());
            do {
                const vec3 r(unit_double(splitmix64(s)) - 0.5, unit_double(splitmix64(s)) - 0.5,
                             unit_double(splitmix64(s)) - 0.5);
                const vec3 axis = glm::normalize(r - glm::dot(r, n) * n);
                const double a = glm::radians(degrees);
                set = n * std::cos(a) + glm::cross(axis, n) * std::sin(a);
            } while (set.z < 0.05);
        }
        out["answers"].push_back(
            {{"id", t["id"]}, {"normal_view", {set.x, set.y, set.z}}, {"ms", 900}});
    }
    return out;
}

TEST(GaugeCommand, ScoreRecoversAKnownErrorAndTheChanceLevel) {
    const std::string dir = test::scratch_dir("gauge_score");
    const std::string kit = make_kit(dir);
    const json key = json::parse(test::read_file(kit + "/key.json"));
    test::write_text(dir + "/a.json", answers(key, "ten", 10.0, false).dump());
    test::write_text(dir + "/b.json", answers(key, "random", 0.0, true).dump());
    const test::CommandResult r = test::run_isoink("gauge score '" + kit + "' '" + dir +
                                                   "/a.json' -o '" + dir + "/report' -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json s = json::parse(test::read_file(dir + "/report/score.json"));
    for (const char* t : {"none", "spots", "contours"}) {
        const json& x = s["textures"][t];
        EXPECT_EQ(x["n"], 20);
        EXPECT_NEAR(x["mean_deg"].get<double>(), 10.0, 1e-6) << t;
        EXPECT_NEAR(x["median_deg"].get<double>(), 10.0, 1e-6) << t;
        EXPECT_NEAR(x["ci95_deg"][0].get<double>(), 10.0, 1e-6) << t;
        EXPECT_NEAR(x["ci95_deg"][1].get<double>(), 10.0, 1e-6) << t;
        EXPECT_NEAR(x["consistency_deg"].get<double>(), 0.0, 1e-6) << "repeats set alike";
        EXPECT_EQ(x["repeat_pairs"], 10);
        EXPECT_LE(x["affine_mean_deg"].get<double>(), 10.0 + 1e-9) << "the fit can only help";
    }
    // The chance level: the mean over the trials of the hemisphere's expected error.
    double chance = 0.0;
    for (const json& t : key["trials"]) chance += chance_error_deg(v3(t["normal_view"]));
    chance /= double(key["trials"].size());
    EXPECT_NEAR(s["chance_mean_deg"].get<double>(), chance, 1e-9);
    for (const char* plot : {"error_by_texture.png", "error_by_texture.svg",
                             "error_vs_curvature.png", "error_vs_curvature.svg"})
        EXPECT_TRUE(fs::exists(dir + "/report/" + plot)) << plot;
    // Both observers: the random one at the chance level, within 3.3 standard errors.
    const test::CommandResult both =
        test::run_isoink("gauge score '" + kit + "' '" + dir + "/a.json' '" + dir +
                         "/b.json' -o '" + dir + "/report2' -q");
    ASSERT_EQ(both.exit_code, 0) << both.err;
    const json s2 = json::parse(test::read_file(dir + "/report2/score.json"));
    const json& random_observer = s2["observers"]["random"];
    std::vector<double> errors;
    for (const json& t : s2["trials"])
        if (t["observer"] == "random") errors.push_back(t["error_deg"].get<double>());
    double m = 0.0, v = 0.0;
    for (double e : errors) m += e / errors.size();
    for (double e : errors) v += (e - m) * (e - m) / (errors.size() - 1);
    EXPECT_NEAR(random_observer["mean_deg"].get<double>(), m, 1e-9);
    EXPECT_NEAR(m, chance, 3.3 * std::sqrt(v / errors.size()));
    EXPECT_NEAR(s2["observers"]["ten"]["mean_deg"].get<double>(), 10.0, 1e-6);
}

TEST(GaugeCommand, BadAnswerFilesAreRefusedByName) {
    const std::string dir = test::scratch_dir("gauge_bad");
    const std::string kit = make_kit(dir);
    const json key = json::parse(test::read_file(kit + "/key.json"));
    const json good = answers(key, "obs", 5.0, false);
    const auto refused = [&](const std::string& name, json a, const std::string& expected) {
        test::write_text(dir + "/" + name + ".json", a.dump());
        const test::CommandResult r =
            test::run_isoink("gauge score '" + kit + "' '" + dir + "/" + name + ".json' -o '" +
                             dir + "/r_" + name + "' -q");
        EXPECT_NE(r.exit_code, 0) << name;
        EXPECT_NE(r.err.find(name + ".json"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(expected), std::string::npos) << name << ": " << r.err;
        EXPECT_FALSE(fs::exists(dir + "/r_" + name + "/score.json")) << name;
    };
    json a = good;
    a["answers"][0]["id"] = "T9999";
    refused("unknown", a, "'T9999', which the kit has not");
    a = good;
    a["kit"] = "gk-0000000000000000";
    refused("otherkit", a, "another kit's answers");
    a = good;
    a["answers"][1]["normal_view"] = {0.5, 0.5, 0.5};
    refused("nonunit", a, "expected a unit vector");
    a = good;
    a["answers"][2]["normal_view"] = {0.0, 0.6, -0.8};
    refused("backfacing", a, "faces away from the eye");
    a = good;
    a["answers"].push_back(a["answers"][0]);
    refused("twice", a, "answered twice");
    a = good;
    a.erase("observer");
    refused("noobserver", a, "no \"observer\"");
    test::write_text(dir + "/notjson.json", "{\"observer\": ");
    const test::CommandResult r =
        test::run_isoink("gauge score '" + kit + "' '" + dir + "/notjson.json' -q");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("notjson.json"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace isoink
