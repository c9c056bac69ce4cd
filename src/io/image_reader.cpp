#include "io/image_reader.h"

#include "core/error.h"
#include "io/image_module.h"

#include <memory>
#include <string>
#include <vector>

namespace isoink {

Film read_exr(const std::string& path) {
    IsoinkImage image;
    char names[1024] = "", message[1024] = "";
    const int rc =
        image_module().read(path.c_str(), &image, names, sizeof names, message, sizeof message);
    if (rc == 1) throw InputError(path + ": cannot read the image: " + message);
    if (rc != 0) throw InputError(path + ": cannot read the pixels: " + message);
    std::unique_ptr<float, IsoinkImageFree> pixels(static_cast<float*>(image.data),
                                                   image_module().release);
    const int w = image.width, h = image.height, n = image.channels;
    std::vector<std::string> channelnames;
    for (std::string rest = names;;) {
        const std::size_t comma = rest.find(',');
        channelnames.push_back(rest.substr(0, comma));
        if (comma == std::string::npos) break;
        rest = rest.substr(comma + 1);
    }
    auto channel = [&](const char* name) {
        for (int c = 0; c < n; ++c)
            if (std::size_t(c) < channelnames.size() && channelnames[std::size_t(c)] == name)
                return c;
        return -1;
    };
    const int r = channel("R"), g = channel("G"), b = channel("B"), a = channel("A");
    const int z = channel("Z"), id = channel("id");
    if (r < 0 || g < 0 || b < 0 || a < 0)
        throw InputError(path + ": expected R, G, B and A channels");
    Film film(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float* p = pixels.get() + (std::size_t(y) * std::size_t(w) + std::size_t(x)) * n;
            film.rgba(x, y) = fvec4(p[r], p[g], p[b], p[a]);
            if (z >= 0) film.depth(x, y) = p[z];
            if (id >= 0) film.surface_id(x, y) = p[id];
        }
    return film;
}

}  // namespace isoink
