// Texture sizes in pixels: spacing_px and length_px resolved for each still from its camera and
// image size, so a thumbnail and a large print of the same scene get the same pattern; a stroke
// is never thinner than a pixel; the millimetre and pixel forms of a key exclude each other.
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <map>
#include <string>

namespace isoink {
namespace {

using nlohmann::json;

struct Still {
    double spacing_mm, length_mm, width_mm, mm_per_pixel;
    std::uint64_t centres;
};

Still render_at(const std::string& dir, const std::string& texture, int pixels) {
    const std::string name = dir + "/" + std::to_string(pixels);
    test::write_text(name + ".json",
                     R"({"volumes": {"s": {"phantom": "sphere", "size": 96}},
        "surfaces": [{"volume": "s", "isovalue": 0, "texture": )" +
                         texture + R"(}], "image": {"width": )" + std::to_string(pixels) +
                         R"(, "height": )" + std::to_string(pixels) + R"(, "samples": 1}})");
    const auto r = test::run_isoink("render " + name + ".json -o " + name + ".png --report " +
                                    name + "_r.json -q");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const json rep = json::parse(test::read_file(name + "_r.json"));
    const json& t = rep["settings"]["surfaces"][0]["texture"];
    Still s{t["spacing_mm"], t["length_mm"], t["width_mm"],
            rep["settings"]["camera"]["mm_per_pixel"], 0};
    for (const json& st : rep["stages"])
        if (st["name"] == "centres") s.centres = st.value("centres", std::uint64_t(0));
    return s;
}

TEST(TexturePixelSizes, ASmallAndALargeStillGetTheSamePattern) {
    const std::string dir = test::scratch_dir("pixel_sizes");
    const std::string px = R"({"type": "strokes", "spacing_px": 9, "length_px": 14})";
    const Still small = render_at(dir, px, 128), large = render_at(dir, px, 512);
    // The camera frames the same sphere: a pixel of the large still is a quarter of the small's.
    EXPECT_NEAR(small.mm_per_pixel / large.mm_per_pixel, 4.0, 1e-9);
    EXPECT_NEAR(small.spacing_mm, 9 * small.mm_per_pixel, 1e-12);
    EXPECT_NEAR(large.length_mm, 14 * large.mm_per_pixel, 1e-12);
    // The same number of strokes per pixel: 16× as many on the large still (its mm spacing is a
    // quarter; the sphere's mesh is finer than both). In millimetres the two stills would get the
    // same strokes, four times as dense in the small one's pixels.
    EXPECT_NEAR(double(large.centres) / double(small.centres), 16.0, 1.6)
        << small.centres << " against " << large.centres;
    const std::string mm =
        R"({"type": "strokes", "spacing_mm": )" + std::to_string(small.spacing_mm) + "}";
    EXPECT_EQ(render_at(dir, mm, 128).centres, render_at(dir, mm, 512).centres);
}

TEST(TexturePixelSizes, AStrokeIsNeverThinnerThanAPixel) {
    const std::string dir = test::scratch_dir("pixel_width");
    const Still thin = render_at(dir, R"({"type": "strokes", "width_mm": 0.01})", 64);
    EXPECT_DOUBLE_EQ(thin.width_mm, thin.mm_per_pixel);
    const Still wide = render_at(dir, R"({"type": "strokes", "width_mm": 5})", 64);
    EXPECT_DOUBLE_EQ(wide.width_mm, 5.0);
}

TEST(TexturePixelSizes, TheMillimetreAndPixelFormsExcludeEachOther) {
    const std::string dir = test::scratch_dir("pixel_both");
    test::write_text(dir + "/s.json", R"({"volumes": {"s": {"phantom": "sphere", "size": 16}},
        "surfaces": [{"volume": "s", "isovalue": 0,
                      "texture": {"type": "strokes", "spacing_mm": 2, "spacing_px": 5}}]})");
    const auto r = test::run_isoink("render " + dir + "/s.json -o " + dir + "/s.png");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("surfaces[0].texture.spacing_px"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not both"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace isoink
