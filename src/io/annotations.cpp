#include "io/annotations.h"

#include "core/color.h"
#include "io/cairo_status.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace isoink {
namespace {

const char* font_family = "DejaVu Sans";

vec3 srgb(const vec3& linear) {
    return vec3(linear_to_srgb(std::clamp(linear.r, 0.0, 1.0)),
                linear_to_srgb(std::clamp(linear.g, 0.0, 1.0)),
                linear_to_srgb(std::clamp(linear.b, 0.0, 1.0)));
}

void set_font(cairo_t* cr, double size, bool bold = false) {
    cairo_select_font_face(cr, font_family, CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
}

double text_width(cairo_t* cr, const std::string& text) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, text.c_str(), &e);
    return e.x_advance;
}

// Text whose baseline starts at (x, y), dark on a light halo; `grey` dims it.
void halo_text(cairo_t* cr, const std::string& text, double x, double y, double size,
               bool grey = false) {
    // The halo is the glyphs' outline stroked; the text itself is shown as text, so a PDF's or
    // SVG's text stays text (selectable, searchable).
    cairo_move_to(cr, x, y);
    cairo_text_path(cr, text.c_str());
    cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
    cairo_set_line_width(cr, std::max(1.0, 0.22 * size));
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_stroke(cr);
    const double g = grey ? 0.45 : 0.0;
    cairo_set_source_rgb(cr, g, g, g);
    cairo_move_to(cr, x, y);
    cairo_show_text(cr, text.c_str());
}

// Text centred on (x, y) (its ink box's middle at y).
void centred_text(cairo_t* cr, const std::string& text, double x, double y, double size,
                  bool grey = false) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, text.c_str(), &e);
    halo_text(cr, text, x - e.x_bearing - 0.5 * e.width, y - e.y_bearing - 0.5 * e.height, size,
              grey);
}

void panel(cairo_t* cr, double x, double y, double w, double h, double f) {
    cairo_rectangle(cr, x, y, w, h);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.82);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
    cairo_set_line_width(cr, std::max(1.0, 0.06 * f));
    cairo_stroke(cr);
}

// The caption in lines no wider than `width`, broken after its " · " separators (a part wider
// than the page stays whole).
std::vector<std::string> caption_lines(cairo_t* cr, const std::string& text, double width) {
    const std::string sep = " · ";
    std::vector<std::string> parts;
    for (std::size_t from = 0;;) {
        const std::size_t at = text.find(sep, from);
        parts.push_back(text.substr(from, at == std::string::npos ? std::string::npos : at - from));
        if (at == std::string::npos) break;
        from = at + sep.size();
    }
    std::vector<std::string> lines;
    for (const std::string& p : parts) {
        if (!lines.empty() && text_width(cr, lines.back() + sep + p) <= width)
            lines.back() += sep + p;
        else
            lines.push_back(p);
    }
    return lines;
}

// Where a w × h box goes in a corner of the free area [x0, x1] × [y0, y1].
vec2 place(Corner c, double w, double h, double x0, double y0, double x1, double y1) {
    const bool right = c == Corner::top_right || c == Corner::bottom_right;
    const bool bottom = c == Corner::bottom_left || c == Corner::bottom_right;
    return vec2(right ? x1 - w : x0, bottom ? y1 - h : y0);
}

void draw_legend(cairo_t* cr, const Annotations& a, vec2 at, double pad, AnnotationLayout& out,
                 double w, double h) {
    const double f = a.font_px, row = 1.45 * f;
    panel(cr, at.x, at.y, w, h, f);
    set_font(cr, f);
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    for (std::size_t i = 0; i < a.legend.size(); ++i) {
        const LegendItem& item = a.legend[i];
        const double top = at.y + pad + i * row;
        const AnnotationLayout::Rect sw{at.x + pad, top + 0.5 * (row - f), f, f};
        const vec3 c = srgb(item.color);
        const bool line = item.swatch == Swatch::outline || item.swatch == Swatch::dashed;
        cairo_rectangle(cr, sw.x, sw.y, sw.w, sw.h);
        if (line)
            cairo_set_source_rgb(cr, 1, 1, 1);
        else
            cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
        cairo_set_line_width(cr, std::max(1.0, 0.06 * f));
        cairo_stroke(cr);
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
        if (line) {
            // The contour's line across the square, dashed as it is drawn.
            const double dash[] = {0.3 * f, 0.2 * f};
            cairo_set_dash(cr, dash, item.swatch == Swatch::dashed ? 2 : 0, 0.0);
            cairo_set_source_rgb(cr, c.r, c.g, c.b);
            cairo_set_line_width(cr, std::max(1.5, 0.18 * f));
            cairo_move_to(cr, sw.x + 0.1 * f, sw.y + 0.5 * f);
            cairo_line_to(cr, sw.x + 0.9 * f, sw.y + 0.5 * f);
            cairo_stroke(cr);
            cairo_set_dash(cr, nullptr, 0, 0.0);
        } else if (item.swatch == Swatch::marks) {
            // Three short strokes in the marks' colour.
            const vec3 k = srgb(item.mark_color);
            cairo_set_source_rgb(cr, k.r, k.g, k.b);
            cairo_set_line_width(cr, std::max(1.2, 0.12 * f));
            cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
            for (double u : {0.25, 0.5, 0.75}) {
                cairo_move_to(cr, sw.x + (u - 0.12) * f, sw.y + 0.78 * f);
                cairo_line_to(cr, sw.x + (u + 0.12) * f, sw.y + 0.22 * f);
            }
            cairo_stroke(cr);
        }
        out.swatches.push_back(sw);
        const double baseline = top + 0.5 * (row + fe.ascent - fe.descent);
        halo_text(cr, item.text, sw.x + 1.6 * f, baseline, f, item.dimmed);
    }
}

// The image direction of a world axis at the target, in units of the in-plane length.
vec2 screen_direction(const Camera& camera, const vec3& axis) {
    const vec3 t = camera.spec().target;
    const double s = 1.0;  // mm
    return (camera.project(t + s * axis) - camera.project(t)) / (s * camera.pixels_per_mm());
}

void draw_orientation(cairo_t* cr, const Annotations& a, const Camera& camera, vec2 centre,
                      double radius, AnnotationLayout& out) {
    const double f = a.font_px;
    cairo_new_path(cr);  // else the arc begins with a line from the last text's end
    cairo_arc(cr, centre.x, centre.y, radius + 0.9 * f, 0, 2 * M_PI);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.82);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
    cairo_set_line_width(cr, std::max(1.0, 0.06 * f));
    cairo_stroke(cr);
    struct Axis {
        vec3 dir;
        const char *plus, *minus;
        vec3 rgb;  // display colour of its line
    };
    // LPS: +x the patient's left, +y posterior, +z superior (DESIGN.md "Figures").
    const Axis axes[] = {{{1, 0, 0}, "L", "R", {0.8, 0.15, 0.1}},
                         {{0, 1, 0}, "P", "A", {0.1, 0.55, 0.15}},
                         {{0, 0, 1}, "S", "I", {0.15, 0.3, 0.85}}};
    set_font(cr, f, true);
    for (const Axis& ax : axes) {
        const vec2 d = screen_direction(camera, ax.dir);
        const double len = glm::length(d);
        if (len < 0.25) continue;  // pointing at the viewer: no label to read
        const vec2 u = d / len;
        cairo_set_source_rgb(cr, ax.rgb.r, ax.rgb.g, ax.rgb.b);
        cairo_set_line_width(cr, std::max(1.5, 0.16 * f));
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
        const vec2 p = centre + 0.75 * radius * d, m = centre - 0.75 * radius * d;
        cairo_move_to(cr, m.x, m.y);
        cairo_line_to(cr, p.x, p.y);
        cairo_stroke(cr);
        for (int sign : {1, -1}) {
            const vec2 at = centre + double(sign) * (0.75 * radius * len + 0.75 * f) * u;
            const std::string text = sign > 0 ? ax.plus : ax.minus;
            centred_text(cr, text, at.x, at.y, f);
            out.axis_labels.push_back({text, at});
        }
    }
    out.marker_centre = centre;
    if (!a.orientation_note.empty()) {
        set_font(cr, 0.8 * f);
        centred_text(cr, a.orientation_note, centre.x, centre.y + radius + 1.5 * f, 0.8 * f);
    }
}

}  // namespace

double round_scale_length(double width_mm) {
    const double target = width_mm / 5.0;
    if (!(target > 0.0)) return 1.0;
    const double decade = std::pow(10.0, std::floor(std::log10(target)));
    for (double m : {5.0, 2.0, 1.0})
        if (m * decade <= target) return m * decade;
    return decade;
}

namespace {

void set_font_options(cairo_t* cr) {
    // Glyph outlines without hinting: the same layout at every size and on every machine.
    cairo_font_options_t* fo = cairo_font_options_create();
    cairo_font_options_set_antialias(fo, CAIRO_ANTIALIAS_GRAY);
    cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_NONE);
    cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
    cairo_set_font_options(cr, fo);
    cairo_font_options_destroy(fo);
}

bool overlap(const AnnotationLayout::Rect& a, const AnnotationLayout::Rect& b) {
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

// The boxes, measured with `cr`'s fonts; `bar_len` the scale bar's length in pixels (< 0: the
// longest it can be, a fifth of the width).
AnnotationBoxes layout_boxes(cairo_t* cr, const Annotations& a, double W, double H, double bar_len,
                             const std::string& bar_label) {
    AnnotationBoxes b;
    const double f = a.font_px, m = 0.8 * f, pad = 0.5 * f;
    double y0 = m, y1 = H - m;
    if (!a.title.empty()) y0 += 1.9 * f;
    if (!a.caption.empty()) {
        set_font(cr, 0.85 * f);
        b.caption_lines = caption_lines(cr, a.caption, W - 2 * m);
        y1 -= 1.5 * f + double(b.caption_lines.size() - 1) * 1.15 * f;
    }
    b.free = {m, y0, W - 2 * m, y1 - y0};
    const auto at = [&](Corner c, double w, double h) {
        const vec2 p = place(c, w, h, m, y0, W - m, y1);
        return AnnotationLayout::Rect{p.x, p.y, w, h};
    };
    if (!a.legend.empty()) {
        set_font(cr, f);
        double text_w = 0.0;
        for (const LegendItem& item : a.legend)
            text_w = std::max(text_w, text_width(cr, item.text));
        b.legend = at(a.legend_at, 2 * pad + 1.6 * f + text_w,
                      2 * pad + double(a.legend.size()) * 1.45 * f);
    }
    if (a.orientation) {
        const double side = 2 * (2.2 * f + 1.0 * f);
        b.orientation =
            at(a.orientation_at, side, side + (a.orientation_note.empty() ? 0.0 : 1.4 * f));
    }
    if (a.scale_bar) {
        set_font(cr, 0.9 * f);
        // Without the camera: the longest bar and its longest label.
        const double len = bar_len >= 0.0 ? bar_len : W / 5.0;
        const double label_w = text_width(cr, bar_len >= 0.0 ? bar_label : "5000 mm");
        b.scale_bar =
            at(a.scale_bar_at, std::max(len, label_w) + 2 * pad, 2 * pad + 1.3 * f + 0.6 * f);
        // On a small page a tall legend can reach down to the bar in its column: the bar moves
        // beside the legend instead.
        if (b.legend && overlap(*b.legend, *b.scale_bar)) {
            const bool right =
                a.scale_bar_at == Corner::top_right || a.scale_bar_at == Corner::bottom_right;
            b.scale_bar->x = right ? b.legend->x - 0.5 * f - b.scale_bar->w
                                   : b.legend->x + b.legend->w + 0.5 * f;
        }
    }
    return b;
}

}  // namespace

AnnotationBoxes annotation_boxes(const Annotations& a, int width, int height) {
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    cairo_t* cr = cairo_create(surface);
    set_font_options(cr);
    const AnnotationBoxes b = layout_boxes(cr, a, width, height, -1.0, "");
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
    return b;
}

AnnotationLayout draw_annotations(cairo_t* cr, const Annotations& a, const Camera& camera) {
    AnnotationLayout out;
    const double W = camera.width(), H = camera.height(), f = a.font_px, m = 0.8 * f;
    set_font_options(cr);
    if (a.scale_bar) {
        const double ppm = camera.pixels_per_mm();
        out.bar_mm = a.scale_bar_mm > 0.0 ? a.scale_bar_mm : round_scale_length(W / ppm);
        char number[32];
        std::snprintf(number, sizeof number, "%g mm", out.bar_mm);
        out.bar_label = number;
        if (camera.spec().projection == Projection::perspective)
            out.bar_label += " at the target's depth";
    }
    const double bar_len = out.bar_mm * camera.pixels_per_mm();
    const AnnotationBoxes b = layout_boxes(cr, a, W, H, bar_len, out.bar_label);
    if (!a.title.empty()) {
        set_font(cr, 1.3 * f, true);
        halo_text(cr, a.title, 0.5 * (W - text_width(cr, a.title)), m + 1.3 * f, 1.3 * f);
    }
    if (!a.caption.empty()) {
        set_font(cr, 0.85 * f);
        const std::vector<std::string>& lines = b.caption_lines;
        for (std::size_t i = 0; i < lines.size(); ++i)
            halo_text(cr, lines[i], 0.5 * (W - text_width(cr, lines[i])),
                      H - m - 0.25 * f - double(lines.size() - 1 - i) * 1.15 * f, 0.85 * f);
    }
    const double pad = 0.5 * f;
    if (b.legend) {
        const AnnotationLayout::Rect& r = *b.legend;
        draw_legend(cr, a, vec2(r.x, r.y), pad, out, r.w, r.h);
    }
    if (b.orientation) {
        const AnnotationLayout::Rect& r = *b.orientation;
        const double side = r.w;
        draw_orientation(cr, a, camera, vec2(r.x, r.y) + vec2(0.5 * side), 2.2 * f, out);
    }
    if (b.scale_bar) {
        const AnnotationLayout::Rect& r = *b.scale_bar;
        const double len = bar_len, w = r.w, h = r.h;
        set_font(cr, 0.9 * f);
        const double label_w = text_width(cr, out.bar_label);
        const vec2 at(r.x, r.y);
        const double bar_y = at.y + h - pad - 0.3 * f, x = at.x + 0.5 * (w - len);
        halo_text(cr, out.bar_label, at.x + 0.5 * (w - label_w), at.y + pad + 0.95 * f, 0.9 * f);
        const double t = std::max(2.0, 0.3 * f);
        cairo_rectangle(cr, x, bar_y - 0.5 * t, len, t);
        cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
        cairo_set_line_width(cr, std::max(1.0, 0.2 * f));
        cairo_stroke_preserve(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_fill(cr);
        out.bar_from = vec2(x, bar_y);
        out.bar_to = vec2(x + len, bar_y);
    }
    return out;
}

AnnotationLayout draw_annotations_on_film(const Annotations& a, const Camera& camera, Film& film) {
    AnnotationLayout layout;
    draw_on_film(
        film, [&](cairo_t* cr) { layout = draw_annotations(cr, a, camera); },
        "the figure's legend, orientation marker and scale bar");
    return layout;
}

void draw_on_film(Film& film, const std::function<void(cairo_t*)>& draw, const std::string& what) {
    cairo_surface_t* surface =
        cairo_image_surface_create(CAIRO_FORMAT_ARGB32, film.width(), film.height());
    cairo_t* cr = cairo_create(surface);
    draw_and_destroy(cr, surface, draw, what);
    cairo_surface_flush(surface);
    // Premultiplied sRGB in native-endian ARGB words; composited over the film in linear light.
    const unsigned char* data = cairo_image_surface_get_data(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            std::uint32_t word;
            std::memcpy(&word, data + std::size_t(y) * stride + 4 * std::size_t(x), 4);
            const unsigned alpha = word >> 24;
            if (alpha == 0) continue;
            const double al = alpha / 255.0;
            const vec3 c(((word >> 16) & 255) / 255.0 / al, ((word >> 8) & 255) / 255.0 / al,
                         (word & 255) / 255.0 / al);
            const fvec3 lin(float(srgb_to_linear(std::min(1.0, c.r))),
                            float(srgb_to_linear(std::min(1.0, c.g))),
                            float(srgb_to_linear(std::min(1.0, c.b))));
            fvec4& p = film.rgba(x, y);
            p = p * float(1.0 - al) + fvec4(lin, 1.0f) * float(al);
        }
    cairo_surface_destroy(surface);
}

void draw_frames(cairo_t* cr, const std::vector<AnnotationLayout::Rect>& rects, double font_px) {
    const double w = std::max(1.0, 0.06 * font_px);
    cairo_set_source_rgb(cr, 0.62, 0.62, 0.62);
    cairo_set_line_width(cr, w);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    for (const AnnotationLayout::Rect& r : rects) {
        cairo_rectangle(cr, r.x - 0.5 * w, r.y - 0.5 * w, r.w + w, r.h + w);
        cairo_stroke(cr);
    }
}

}  // namespace isoink
