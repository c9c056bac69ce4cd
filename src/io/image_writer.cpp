#include "io/image_writer.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/image_module.h"
#include "io/png_writer.h"
#include "io/srgb8.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <vector>

namespace isoink {

fvec4 display_pixel(const fvec4& p) {
    const double a = std::clamp(double(p.a), 0.0, 1.0);
    fvec4 out(0.0f);
    if (a > 0.0)
        for (int c = 0; c < 3; ++c) out[c] = float(linear_to_srgb(std::clamp(p[c] / a, 0.0, 1.0)));
    out.a = float(a);
    return out;
}

void display_pixel8(const fvec4& p, unsigned char out[4]) {
    const double a = std::clamp(double(p.a), 0.0, 1.0);
    for (int c = 0; c < 3; ++c) out[c] = a > 0.0 ? srgb8_encode(p[c] / a) : 0;
    out[3] = (unsigned char)(std::lround(255.0 * double(float(a))));
}

std::vector<unsigned char> display_rgba8(const Film& film) {
    const int w = film.width(), h = film.height();
    std::vector<unsigned char> px(std::size_t(w) * h * 4);
    // Rows in parallel: a table lookup per channel (io/srgb8.h).
    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x)
            display_pixel8(film.rgba(x, y), &px[(std::size_t(y) * w + x) * 4]);
    });
    return px;
}

std::string encode_png(const Film& film) {
    const std::vector<unsigned char> px = display_rgba8(film);
    return encode_png_rgba8(film.width(), film.height(), px.data());
}

namespace {

// Through the image module: a create or open failure names the file, OpenImageIO's own message
// follows.
void write_pixels(const std::string& temp, IsoinkImage image, const IsoinkWriteOptions& options) {
    char message[1024] = "";
    const int rc = image_module().write(temp.c_str(), &image, &options, message, sizeof message);
    if (rc == 1) throw InputError(temp + ": " + message);
    if (rc != 0) throw InputError(message);
}

void write_display(const Film& film, const std::string& temp, int type, double scale) {
    const int w = film.width(), h = film.height();
    // 16-bit: the sRGB curve's pow per channel, rows in parallel.
    auto convert = [&](std::uint16_t* px) {
        tbb::parallel_for(0, h, [&](int y) {
            for (int x = 0; x < w; ++x) {
                std::uint16_t* out = &px[(std::size_t(y) * w + x) * 4];
                const fvec4 d = display_pixel(film.rgba(x, y));
                for (int c = 0; c < 4; ++c) out[c] = std::uint16_t(std::lround(d[c] * scale));
            }
        });
    };
    IsoinkWriteOptions o;
    o.colorspace = "sRGB";
    o.unassociated_alpha = 1;  // the pixels are already straight alpha
    if (type == 0) {
        // PNG through libpng: no image module to load.
        const std::vector<unsigned char> px = display_rgba8(film);
        write_png_rgba8(temp, w, h, px.data());
    } else {
        std::vector<std::uint16_t> px(std::size_t(w) * h * 4);
        convert(px.data());
        write_pixels(temp, IsoinkImage{w, h, 4, 1, px.data()}, o);
    }
}

void write_exr(const Film& film, const std::string& temp) {
    const int w = film.width(), h = film.height();
    std::vector<float> px(std::size_t(w) * h * 6);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = &px[(std::size_t(y) * w + x) * 6];
            const fvec4& c = film.rgba(x, y);
            for (int k = 0; k < 4; ++k) p[k] = c[k];
            p[4] = film.depth(x, y);
            p[5] = film.surface_id(x, y);
        }
    IsoinkWriteOptions o;
    o.channel_names = "R,G,B,A,Z,id";
    o.alpha_channel = 3;
    o.z_channel = 4;
    o.colorspace = "Linear";
    o.compression = "zip";
    write_pixels(temp, IsoinkImage{w, h, 6, 2, px.data()}, o);
}

}  // namespace

void write_image(const Film& film, const std::string& path) {
    const std::string ext = file_extension(path);
    if (ext != ".png" && ext != ".exr" && ext != ".tif" && ext != ".tiff")
        throw InputError(path + ": unknown image format '" + ext +
                         "'; expected .png, .exr or .tif");
    AtomicOutput out(path);
    if (ext == ".exr")
        write_exr(film, out.temp_path());
    else if (ext == ".png")
        write_display(film, out.temp_path(), 0, 255.0);
    else
        write_display(film, out.temp_path(), 1, 65535.0);
    out.commit();
}

}  // namespace isoink
