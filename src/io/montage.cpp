#include "io/montage.h"

#include "core/atomic_file.h"
#include "core/color.h"
#include "core/error.h"
#include "io/annotations.h"
#include "io/image_module.h"

#include <algorithm>
#include <vector>

namespace isoink {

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
    columns = std::max(1, std::min(columns, int(films.size())));
    const int rows = (int(films.size()) + columns - 1) / columns;
    const int strip = std::max(28, h / 11), gap = std::max(4, w / 100);
    const int W = columns * w + (columns + 1) * gap, H = rows * (h + strip) + (rows + 1) * gap;
    Film page(W, H);  // white
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) page.rgba(x, y) = fvec4(1.0f);
    const auto origin = [&](std::size_t n) {
        const int col = int(n) % columns, row = int(n) / columns;
        return glm::ivec2(gap + col * (w + gap), gap + row * (h + strip + gap));
    };
    for (std::size_t n = 0; n < films.size(); ++n) {
        const glm::ivec2 o = origin(n);
        // Each panel composited over white.
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const fvec4 p = films[n]->rgba(x, y);
                page.rgba(o.x + x, o.y + strip + y) = fvec4(fvec3(p) + (1.0f - p.a), 1.0f);
            }
    }
    // The labels with cairo (UTF-8: a plan's name may hold any letter), centred over their panels.
    draw_on_film(
        page,
        [&](cairo_t* cr) {
            cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                                   CAIRO_FONT_WEIGHT_NORMAL);
            cairo_set_font_size(cr, 0.6 * strip);
            cairo_set_source_rgb(cr, 0.08, 0.08, 0.1);
            for (std::size_t n = 0; n < films.size() && n < labels.size(); ++n) {
                const glm::ivec2 o = origin(n);
                cairo_text_extents_t e;
                cairo_text_extents(cr, labels[n].c_str(), &e);
                cairo_move_to(cr, o.x + 0.5 * (w - e.x_advance), o.y + 0.72 * strip);
                cairo_show_text(cr, labels[n].c_str());
            }
        },
        path + ": the labels");
    // To 8-bit sRGB: clamp, scale by 255, round.
    std::vector<unsigned char> bytes(std::size_t(W) * H * 3);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (int c = 0; c < 3; ++c)
                bytes[(std::size_t(y) * W + x) * 3 + c] = (unsigned char)std::lround(
                    std::clamp(linear_to_srgb(double(page.rgba(x, y)[c])), 0.0, 1.0) * 255.0);
    AtomicOutput out(path);
    char message[1024] = "";
    IsoinkWriteOptions o;
    const IsoinkImage image{W, H, 3, 0, bytes.data()};
    if (image_module().write(out.temp_path().c_str(), &image, &o, message, sizeof message) != 0)
        throw InputError(path + ": " + message);
    out.commit();
}

}  // namespace isoink
