#include "io/image_reader.h"

#include "core/error.h"

#include <OpenImageIO/imageio.h>

#include <vector>

namespace isoink {

Film read_exr(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw InputError(path + ": cannot read the image: " + OIIO::geterror());
    const OIIO::ImageSpec spec = in->spec();
    const int w = spec.width, h = spec.height, n = spec.nchannels;
    std::vector<float> pixels(std::size_t(w) * std::size_t(h) * std::size_t(n));
    if (!in->read_image(0, 0, 0, n, OIIO::TypeDesc::FLOAT, pixels.data()))
        throw InputError(path + ": cannot read the pixels: " + in->geterror());
    auto channel = [&](const char* name) {
        for (int c = 0; c < n; ++c)
            if (spec.channelnames[std::size_t(c)] == name) return c;
        return -1;
    };
    const int r = channel("R"), g = channel("G"), b = channel("B"), a = channel("A");
    const int z = channel("Z"), id = channel("id");
    if (r < 0 || g < 0 || b < 0 || a < 0)
        throw InputError(path + ": expected R, G, B and A channels");
    Film film(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float* p = &pixels[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * n];
            film.rgba(x, y) = fvec4(p[r], p[g], p[b], p[a]);
            if (z >= 0) film.depth(x, y) = p[z];
            if (id >= 0) film.surface_id(x, y) = p[id];
        }
    return film;
}

}  // namespace isoink
