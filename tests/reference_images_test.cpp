// Reference images: one small render (96², EXR) per texture and per line family, with a polyline
// snapshot for the lines, compared with a stated tolerance. A render beyond it fails and writes
// the render and a difference image into the build folder (reference_out/). References are
// regenerated with ISOINK_UPDATE_REFERENCES=1 and reviewed by looking at them (the PNG beside
// each in reference_out/). `ctest -R Reference` runs these.
//
// Tolerance: RMSE ≤ 2e-3 over linear RGB, and at most 0.5 % of pixels off by more than 0.05.
// Coverage is binary per sample, so a rounding change can flip single samples at a stroke's
// edge (1/4 of a pixel at 4 samples); anything that moves, adds or removes marks exceeds it.
// Line vertices: every vertex within 1e-3 mm of one in the snapshot and back.
#include "core/atomic_file.h"
#include "io/image_reader.h"
#include "io/image_writer.h"
#include "lines/line_families.h"
#include "metrics/image_error.h"
#include "pipeline/render_pipeline.h"
#include "render/render.h"
#include "strokes/texture_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace isoink {
namespace {

namespace fs = std::filesystem;

const std::string reference_dir = std::string(ISOINK_SOURCE_DIR) + "/tests/reference";
const std::string out_dir = std::string(ISOINK_BUILD_DIR) + "/reference_out";
bool updating() { return std::getenv("ISOINK_UPDATE_REFERENCES") != nullptr; }

// The torus (R 18, r 7 mm) from above and aside: convex outside, saddle-shaped inside.
json torus_scene() {
    return json::parse(R"({
      "volumes": { "t": { "phantom": "torus", "size": 48 } },
      "surfaces": [ { "volume": "t", "isovalue": 0.0, "color": [0.35, 0.55, 0.95], "opacity": 0.5 } ],
      "camera": { "orbit": { "azimuth_deg": 30, "elevation_deg": 40 }, "fov_deg": 30 },
      "image": { "width": 96, "height": 96, "samples": 4 } })");
}

json texture_scene(const std::string& type) {
    json doc = torus_scene();
    doc["surfaces"][0]["texture"] = {{"type", type},           {"spacing_mm", 2.5},
                                     {"length_mm", 5.0},       {"width_mm", 0.7},
                                     {"radius_mm", 1.2},       {"contour_spacing_mm", 4.0},
                                     {"contour_width_mm", 0.8}};
    return doc;
}

json line_scene(LineType type) {
    json doc = torus_scene();
    doc["surfaces"][0]["opacity"] = 0.25;
    json lines = {{"contours", type == LineType::contour},
                  {"suggestive", type == LineType::suggestive}};
    if (type == LineType::plane)
        lines["planes"] =
            json::array({{{"axis", "x"}, {"offset_mm", 4.0}}, {{"axis", "z"}, {"offset_mm", 2.0}}});
    if (type == LineType::suggestive) lines["suggestive_epsilon"] = 30.0;
    // The papers' reconstruction, unfaded and without hysteresis: these references pin the
    // machinery of marching lines, which the smooth defaults leave unchanged.
    lines["kernel"] = "central";
    lines["strong_length_px"] = 0;
    lines["fade"] = false;
    if (type == LineType::terminator) lines["terminator"] = {1.0, 0.2, 0.3};
    lines["style"] = {{"hidden", {{"omit", false}, {"width_px", 0.8}, {"dash_px", {2.0, 2.0}}}}};
    doc["lines"] = lines;
    return doc;
}

std::string snapshot_of(const std::vector<Polyline>& lines) {
    std::ostringstream s;
    s.precision(9);
    for (const Polyline& l : lines) {
        s << line_type_name(l.type) << " " << l.surface << " " << (l.closed ? "closed" : "open")
          << " " << l.points.size() << "\n";
        for (std::size_t i = 0; i < l.points.size(); ++i)
            s << l.points[i].x << " " << l.points[i].y << " " << l.points[i].z << " "
              << (l.visible[i] ? 1 : 0) << "\n";
    }
    return s.str();
}

std::vector<vec4> snapshot_points(const std::string& text) {
    std::vector<vec4> out;
    std::istringstream in(text);
    std::string type, surface, closed;
    std::size_t n;
    while (in >> type >> surface >> closed >> n)
        for (std::size_t i = 0; i < n; ++i) {
            vec4 p;
            in >> p.x >> p.y >> p.z >> p.w;
            out.push_back(p);
        }
    return out;
}

// The largest distance from a point of `a` to the nearest point of `b` with the same
// visibility (infinite when none).
double one_sided(const std::vector<vec4>& a, const std::vector<vec4>& b) {
    double worst = 0.0;
    for (const vec4& p : a) {
        double best = INFINITY;
        for (const vec4& q : b)
            if (p.w == q.w) best = std::min(best, glm::length(vec3(p) - vec3(q)));
        worst = std::max(worst, best);
    }
    return worst;
}

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void check_reference(const std::string& name, const json& doc) {
    const Scene scene = parse_scene(doc, "reference " + name, "");
    Report report;
    const RenderProducts p = render_products(scene, report);
    fs::create_directories(out_dir);
    const std::string ref_exr = reference_dir + "/" + name + ".exr";
    const std::string ref_lines = reference_dir + "/" + name + ".lines";
    const bool has_lines = !p.lines.empty();
    if (updating()) {
        write_image(p.film, ref_exr);
        if (has_lines) write_text_file(ref_lines, snapshot_of(p.lines));
        write_image(p.film, out_dir + "/" + name + ".png");
        return;
    }
    {
        // The scene traced the other way (rays in SIMD lanes, or one at a time): the same image
        // to the bit.
        Scene other = scene;
        other.render.packets = !uses_packets(scene.render);
        Report other_report;
        const Film& mine = p.film;
        const Film got = render_products(other, other_report).film;
        ASSERT_EQ(got.rgba_data().size(), mine.rgba_data().size());
        EXPECT_EQ(std::memcmp(got.rgba_data().data(), mine.rgba_data().data(),
                              mine.rgba_data().size() * sizeof(fvec4)),
                  0)
            << name << ": the image in packets differs from one ray at a time";
    }
    ASSERT_TRUE(fs::exists(ref_exr))
        << ref_exr << " is missing: run with ISOINK_UPDATE_REFERENCES=1 and look at it";
    const Film ref = read_exr(ref_exr);
    const ImageError e = image_error(p.film, ref, 0.05);
    const double share = double(e.pixels_over) / double(ref.width() * ref.height());
    if (e.rmse > 2e-3 || share > 0.005) {
        write_image(p.film, out_dir + "/" + name + ".exr");
        write_image(p.film, out_dir + "/" + name + ".png");
        Film diff(ref.width(), ref.height());
        for (int y = 0; y < ref.height(); ++y)
            for (int x = 0; x < ref.width(); ++x) {
                const fvec4 d = glm::abs(p.film.rgba(x, y) - ref.rgba(x, y)) * 10.0f;
                diff.rgba(x, y) = fvec4(glm::min(fvec3(d), fvec3(1.0f)), 1.0f);
            }
        write_image(diff, out_dir + "/" + name + "_diff.png");
    }
    EXPECT_LE(e.rmse, 2e-3) << name << ": see " << out_dir << "/" << name << "_diff.png";
    EXPECT_LE(share, 0.005) << name << ": " << e.pixels_over << " pixels off by more than 0.05";
    if (!has_lines) return;
    ASSERT_TRUE(fs::exists(ref_lines)) << ref_lines << " is missing";
    const std::vector<vec4> want = snapshot_points(read_text(ref_lines));
    const std::vector<vec4> got = snapshot_points(snapshot_of(p.lines));
    ASSERT_FALSE(want.empty());
    EXPECT_NEAR(double(got.size()), double(want.size()), 0.01 * double(want.size())) << name;
    EXPECT_LE(one_sided(got, want), 1e-3) << name << ": a vertex the snapshot does not have";
    EXPECT_LE(one_sided(want, got), 1e-3) << name << ": a snapshot vertex no longer drawn";
    if (::testing::Test::HasFailure())
        write_text_file(out_dir + "/" + name + ".lines", snapshot_of(p.lines));
}

class TextureReference : public ::testing::TestWithParam<TextureType> {};

TEST_P(TextureReference, MatchesItsImage) {
    const std::string name = texture_kind(GetParam()).name;
    check_reference("texture_" + name, texture_scene(name));
}

std::vector<TextureType> textures() {
    std::vector<TextureType> out;
    for (const TextureKind& k : texture_kinds()) out.push_back(k.type);
    return out;
}

INSTANTIATE_TEST_SUITE_P(Every, TextureReference, ::testing::ValuesIn(textures()),
                         [](const auto& info) {
                             return std::string(texture_kind(info.param).name);
                         });

class LineReference : public ::testing::TestWithParam<LineType> {};

TEST_P(LineReference, MatchesItsImageAndPolylines) {
    check_reference(std::string("lines_") + line_type_name(GetParam()), line_scene(GetParam()));
}

std::vector<LineType> families() {
    std::vector<LineType> out;
    for (const LineFamily& f : line_families()) out.push_back(f.type);
    return out;
}

INSTANTIATE_TEST_SUITE_P(Every, LineReference, ::testing::ValuesIn(families()),
                         [](const auto& info) { return std::string(line_type_name(info.param)); });

}  // namespace
}  // namespace isoink
