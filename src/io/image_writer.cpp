#include "io/image_writer.h"

#include "core/atomic_file.h"
#include "core/error.h"

#include <OpenImageIO/imageio.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <type_traits>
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

namespace {

void write_display(const Film& film, const std::string& temp, OIIO::TypeDesc type, double scale) {
    const int w = film.width(), h = film.height();
    auto out = OIIO::ImageOutput::create(temp);
    if (!out) throw InputError(temp + ": " + OIIO::geterror());
    OIIO::ImageSpec spec(w, h, 4, type);
    spec.attribute("oiio:ColorSpace", "sRGB");
    spec.attribute("oiio:UnassociatedAlpha", 1);  // the pixels are already straight alpha
    spec.attribute("Software", "isoink");
    if (!out->open(temp, spec)) throw InputError(out->geterror());
    // Rows in parallel: the sRGB curve is a pow per channel, 3 M of them at 1024².
    auto convert = [&](auto* px) {
        using P = std::remove_pointer_t<decltype(px)>;
        tbb::parallel_for(0, h, [&](int y) {
            for (int x = 0; x < w; ++x) {
                const fvec4 d = display_pixel(film.rgba(x, y));
                for (int c = 0; c < 4; ++c)
                    px[(std::size_t(y) * w + x) * 4 + c] = P(std::lround(d[c] * scale));
            }
        });
    };
    if (type == OIIO::TypeDesc::UINT8) {
        std::vector<unsigned char> px(std::size_t(w) * h * 4);
        convert(px.data());
        if (!out->write_image(OIIO::TypeDesc::UINT8, px.data())) throw InputError(out->geterror());
    } else {
        std::vector<std::uint16_t> px(std::size_t(w) * h * 4);
        convert(px.data());
        if (!out->write_image(OIIO::TypeDesc::UINT16, px.data())) throw InputError(out->geterror());
    }
    if (!out->close()) throw InputError(out->geterror());
}

void write_exr(const Film& film, const std::string& temp) {
    const int w = film.width(), h = film.height();
    auto out = OIIO::ImageOutput::create(temp);
    if (!out) throw InputError(temp + ": " + OIIO::geterror());
    OIIO::ImageSpec spec(w, h, 6, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "A", "Z", "id"};
    spec.alpha_channel = 3;
    spec.z_channel = 4;
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("compression", "zip");
    spec.attribute("Software", "isoink");
    if (!out->open(temp, spec)) throw InputError(out->geterror());
    std::vector<float> px(std::size_t(w) * h * 6);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = &px[(std::size_t(y) * w + x) * 6];
            const fvec4& c = film.rgba(x, y);
            for (int k = 0; k < 4; ++k) p[k] = c[k];
            p[4] = film.depth(x, y);
            p[5] = film.surface_id(x, y);
        }
    if (!out->write_image(OIIO::TypeDesc::FLOAT, px.data())) throw InputError(out->geterror());
    if (!out->close()) throw InputError(out->geterror());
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
        write_display(film, out.temp_path(), OIIO::TypeDesc::UINT8, 255.0);
    else
        write_display(film, out.temp_path(), OIIO::TypeDesc::UINT16, 65535.0);
    out.commit();
}

}  // namespace isoink
