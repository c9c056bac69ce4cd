#include "io/montage.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/image_module.h"
#include "io/image_writer.h"

#include <algorithm>
#include <filesystem>
#include <vector>

namespace isoink {
namespace {

const char* font_path() {
    for (const char* p :
         {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf"})
        if (std::filesystem::exists(p)) return p;
    return nullptr;
}

}  // namespace

void write_montage(const std::vector<const Film*>& films, const std::vector<std::string>& labels,
                   int columns, const std::string& path) {
    if (films.empty()) throw InputError(path + ": nothing to lay out");
    const int w = films[0]->width(), h = films[0]->height();
    for (std::size_t n = 0; n < films.size(); ++n)
        if (films[n]->width() != w || films[n]->height() != h)
            throw InputError(
                path + ": the panels differ in size: " +
                (n < labels.size() ? "'" + labels[n] + "'" : "panel " + std::to_string(n + 1)) +
                " is " + std::to_string(films[n]->width()) + "×" +
                std::to_string(films[n]->height()) + ", " +
                (labels.empty() ? "the first" : "'" + labels[0] + "'") + " " + std::to_string(w) +
                "×" + std::to_string(h) +
                " (give both scenes one image size, e.g. --set image.width=…)");
    const char* font = font_path();
    if (!font)
        throw InputError(
            "no DejaVu Sans font found for the labels (Debian package fonts-dejavu-core)");
    columns = std::max(1, std::min(columns, int(films.size())));
    const int rows = (int(films.size()) + columns - 1) / columns;
    const int strip = std::max(28, h / 11), gap = std::max(4, w / 100);
    const int W = columns * w + (columns + 1) * gap, H = rows * (h + strip) + (rows + 1) * gap;
    std::vector<float> canvas(std::size_t(W) * H * 3, 1.0f);  // white
    const float ink[3] = {0.08f, 0.08f, 0.1f};
    IsoinkImage rgb{W, H, 3, 2, canvas.data()};
    for (std::size_t n = 0; n < films.size(); ++n) {
        const int col = int(n) % columns, row = int(n) / columns;
        const int x0 = gap + col * (w + gap), y0 = gap + row * (h + strip + gap);
        // Display values: sRGB of the straight colour composited over white.
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const fvec4 p = films[n]->rgba(x, y);
                float* px = &canvas[(std::size_t(y0 + strip + y) * W + std::size_t(x0 + x)) * 3];
                for (int c = 0; c < 3; ++c)
                    px[c] = float(linear_to_srgb(std::clamp(double(p[c]) + (1.0 - p.a), 0.0, 1.0)));
            }
        char message[1024] = "";
        if (n < labels.size() &&
            image_module().text(&rgb, x0 + w / 2, y0 + int(strip * 0.72), labels[n].c_str(),
                                int(strip * 0.6), font, ink, message, sizeof message) != 0)
            throw InputError(path + ": " + message);
    }
    // To 8 bits as OpenImageIO's copy to UINT8 does: clamp, scale by 255, round.
    std::vector<unsigned char> bytes(canvas.size());
    for (std::size_t i = 0; i < canvas.size(); ++i)
        bytes[i] = (unsigned char)std::lround(std::clamp(canvas[i], 0.0f, 1.0f) * 255.0f);
    AtomicOutput out(path);
    char message[1024] = "";
    IsoinkWriteOptions o;
    const IsoinkImage image{W, H, 3, 0, bytes.data()};
    if (image_module().write(out.temp_path().c_str(), &image, &o, message, sizeof message) != 0)
        throw InputError(path + ": " + message);
    out.commit();
}

}  // namespace isoink
