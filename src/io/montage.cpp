#include "io/montage.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/image_writer.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <filesystem>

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
    for (const Film* f : films)
        if (f->width() != w || f->height() != h)
            throw InputError(path + ": the images differ in size");
    const char* font = font_path();
    if (!font)
        throw InputError(
            "no DejaVu Sans font found for the labels (Debian package fonts-dejavu-core)");
    columns = std::max(1, std::min(columns, int(films.size())));
    const int rows = (int(films.size()) + columns - 1) / columns;
    const int strip = std::max(28, h / 11), gap = std::max(4, w / 100);
    const int W = columns * w + (columns + 1) * gap, H = rows * (h + strip) + (rows + 1) * gap;
    OIIO::ImageBuf canvas(OIIO::ImageSpec(W, H, 3, OIIO::TypeDesc::FLOAT));
    const float white[3] = {1, 1, 1}, ink[3] = {0.08f, 0.08f, 0.1f};
    OIIO::ImageBufAlgo::fill(canvas, white);
    for (std::size_t n = 0; n < films.size(); ++n) {
        const int col = int(n) % columns, row = int(n) / columns;
        const int x0 = gap + col * (w + gap), y0 = gap + row * (h + strip + gap);
        // Display values: sRGB of the straight colour composited over white.
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const fvec4 p = films[n]->rgba(x, y);
                float px[3];
                for (int c = 0; c < 3; ++c)
                    px[c] = float(linear_to_srgb(std::clamp(double(p[c]) + (1.0 - p.a), 0.0, 1.0)));
                canvas.setpixel(x0 + x, y0 + strip + y, px);
            }
        if (n < labels.size())
            OIIO::ImageBufAlgo::render_text(canvas, x0 + w / 2, y0 + int(strip * 0.72), labels[n],
                                            int(strip * 0.6), font, ink,
                                            OIIO::ImageBufAlgo::TextAlignX::Center);
    }
    AtomicOutput out(path);
    OIIO::ImageBuf bytes;
    bytes.copy(canvas, OIIO::TypeDesc::UINT8);
    if (!bytes.write(out.temp_path())) throw InputError(path + ": " + bytes.geterror());
    out.commit();
}

}  // namespace isoink
