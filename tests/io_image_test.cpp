// Images as written: PNG is sRGB-encoded straight alpha, EXR keeps linear premultiplied RGBA
// with the Z and id channels; failed writes leave nothing.
#include "core/error.h"
#include "core/random.h"
#include "io/image_writer.h"
#include "io/srgb8.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace isoink {
namespace {

Film test_film() {
    Film f(4, 3);
    f.rgba(0, 0) = fvec4(0.5f, 0.25f, 0.0f, 1.0f);    // opaque mid-grey-ish
    f.rgba(1, 0) = fvec4(0.25f, 0.125f, 0.0f, 0.5f);  // half transparent, premultiplied
    f.depth(0, 0) = 123.5f;
    f.surface_id(0, 0) = 1.0f;
    return f;
}

TEST(ImageWriter, PngIsSrgbWithStraightAlpha) {
    const std::string dir = test::scratch_dir("png");
    write_image(test_film(), dir + "/a.png");
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // the file's own values, not premultiplied
    auto in = OIIO::ImageInput::open(dir + "/a.png", &config);
    ASSERT_TRUE(in);
    const OIIO::ImageSpec& spec = in->spec();
    ASSERT_EQ(spec.nchannels, 4);
    std::vector<unsigned char> px(4 * 3 * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, -1, OIIO::TypeDesc::UINT8, px.data()));
    // Linear 0.5 → sRGB 0.7354 → 188; 0.25 → 137.
    EXPECT_EQ(px[0], 188);
    EXPECT_EQ(px[1], 137);
    EXPECT_EQ(px[3], 255);
    // The half-transparent pixel un-premultiplies to the same colour, alpha 128.
    EXPECT_EQ(px[4], 188);
    EXPECT_EQ(px[7], 128);
}

// The 8-bit table gives the bytes of its defining function (a pow per value) everywhere:
// around each of its 255 steps (64 doubles either side), at 2 M uniform and 1 M log-uniform
// values, at the ends; and every byte occurs.
TEST(ImageWriter, SrgbTableEqualsThePowCurveToTheByte) {
    for (double q : {0.0, -0.0, 1.0, 1e-300, 0.0031308, 0.5, std::nextafter(1.0, 0.0)})
        EXPECT_EQ(srgb8_encode(q), srgb8_reference(q)) << q;
    EXPECT_EQ(srgb8_encode(-1.0), 0);
    EXPECT_EQ(srgb8_encode(2.0), 255);
    EXPECT_EQ(srgb8_encode(std::nan("")), 0);
    std::vector<bool> seen(256, false);
    std::uint64_t state = 11;
    for (int n = 0; n < 3000000; ++n) {
        const double u = unit_double(splitmix64(state));
        const double q = n % 3 == 2 ? std::pow(10.0, -8.0 * u) : u;
        const std::uint8_t b = srgb8_encode(q);
        ASSERT_EQ(b, srgb8_reference(q)) << q;
        seen[b] = true;
    }
    for (int k = 0; k < 256; ++k) EXPECT_TRUE(seen[std::size_t(k)]) << k;
    // Each step: the least q of each byte, found by a search that does not use the table.
    int steps = 0;
    double q = 0.0;
    for (int k = 1; k <= 255; ++k) {
        double lo = q, hi = 1.0;
        for (int it = 0; it < 200 && std::nextafter(lo, 2.0) < hi; ++it) {
            const double mid = 0.5 * (lo + hi);
            (srgb8_reference(mid) >= k ? hi : lo) = mid;
        }
        q = hi;
        double x = q;
        for (int i = 0; i < 64; ++i) x = std::nextafter(x, 0.0);
        for (int i = 0; i < 129; ++i, x = std::nextafter(x, 2.0))
            ASSERT_EQ(srgb8_encode(x), srgb8_reference(x)) << "byte " << k << " at " << x;
        ++steps;
    }
    EXPECT_EQ(steps, 255);
}

// A PNG's bytes from the table are those of display_pixel scaled and rounded, for random
// premultiplied pixels: transparent, opaque, faint, and colours above their alpha (clamped).
TEST(ImageWriter, PngBytesAreTheDisplayPixelRounded) {
    std::uint64_t state = 17;
    for (int n = 0; n < 200000; ++n) {
        const double u = unit_double(splitmix64(state));
        const float a = n % 10 == 0   ? 0.0f
                        : n % 10 == 1 ? 1.0f
                        : n % 10 == 2 ? float(1e-4 * u)
                                      : float(u);
        fvec4 p(0.0f, 0.0f, 0.0f, a);
        for (int c = 0; c < 3; ++c)
            p[c] = float(a * unit_double(splitmix64(state)) * (n % 7 == 0 ? 1.5 : 1.0));
        unsigned char bytes[4];
        display_pixel8(p, bytes);
        const fvec4 d = display_pixel(p);
        for (int c = 0; c < 4; ++c)
            ASSERT_EQ(int(bytes[c]), int(std::lround(d[c] * 255.0)))
                << "pixel " << n << " channel " << c;
    }
}

TEST(ImageWriter, ExrHoldsLinearRgbaDepthAndId) {
    const std::string dir = test::scratch_dir("exr");
    write_image(test_film(), dir + "/a.exr");
    auto in = OIIO::ImageInput::open(dir + "/a.exr");
    ASSERT_TRUE(in);
    const OIIO::ImageSpec& spec = in->spec();
    ASSERT_EQ(spec.nchannels, 6);
    std::vector<std::string> names(spec.channelnames.begin(), spec.channelnames.end());
    for (const char* n : {"R", "G", "B", "A", "Z", "id"})
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    std::vector<float> px(6 * 4 * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, -1, OIIO::TypeDesc::FLOAT, px.data()));
    auto channel = [&](const char* n) {
        return int(std::find(names.begin(), names.end(), n) - names.begin());
    };
    EXPECT_EQ(px[channel("R")], 0.5f);
    EXPECT_EQ(px[6 + channel("A")], 0.5f);
    EXPECT_EQ(px[channel("Z")], 123.5f);
    EXPECT_EQ(px[channel("id")], 1.0f);
    EXPECT_EQ(px[6 * 2 + channel("id")], -1.0f);
}

TEST(ImageWriter, UnknownFormatsAndMissingFoldersFailCleanly) {
    const std::string dir = test::scratch_dir("bad_img");
    EXPECT_THROW(write_image(test_film(), dir + "/a.jpeg2"), InputError);
    EXPECT_THROW(write_image(test_film(), dir + "/no/such/folder/a.png"), InputError);
    EXPECT_TRUE(std::filesystem::is_empty(dir));
}

}  // namespace
}  // namespace isoink
