#include "io/gauge_plots.h"

#include "io/cairo_file.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace isoink {
namespace {

constexpr int W = 900, H = 560;
constexpr double F = 15.0;  // font size, px

// Each texture's colour (sRGB), distinct in print and for the common colour deficiencies
// (Okabe–Ito).
void texture_colour(cairo_t* cr, int k) {
    static const double c[][3] = {{0.0, 0.45, 0.70},  {0.90, 0.62, 0.0},  {0.0, 0.62, 0.45},
                                  {0.80, 0.47, 0.65}, {0.34, 0.71, 0.91}, {0.84, 0.37, 0.0},
                                  {0.35, 0.35, 0.35}};
    const auto& x = c[std::size_t(k) % 7];
    cairo_set_source_rgb(cr, x[0], x[1], x[2]);
}

void text(cairo_t* cr, const std::string& t, double x, double y, double align = 0.0) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, t.c_str(), &e);
    cairo_move_to(cr, x - align * e.x_advance, y);
    cairo_show_text(cr, t.c_str());
}

std::string fmt(double v, const char* f = "%g") {
    char b[32];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// A round step giving about n ticks over [0, max].
double step_for(double max, int n) {
    const double raw = max / n, decade = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0})
        if (m * decade >= raw) return m * decade;
    return 10.0 * decade;
}

struct Frame {
    double x0 = 70, x1 = W - 230, y0 = 50, y1 = H - 60, ymax = 90;
    double Y(double deg) const { return y1 - (y1 - y0) * deg / ymax; }
};

// White page, title, the error axis (degrees) with its grid.
Frame begin(cairo_t* cr, const std::string& title, double ymax) {
    Frame f;
    f.ymax = ymax;
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 1.15 * F);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, title, 0.5 * W, 28, 0.5);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, F);
    cairo_set_line_width(cr, 1.0);
    const double step = step_for(ymax, 6);
    for (double v = 0.0; v <= ymax + 1e-9; v += step) {
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
        cairo_move_to(cr, f.x0, f.Y(v));
        cairo_line_to(cr, f.x1, f.Y(v));
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        text(cr, fmt(v), f.x0 - 8, f.Y(v) + 5, 1.0);
    }
    cairo_save(cr);
    cairo_translate(cr, 20, 0.5 * (f.y0 + f.y1));
    cairo_rotate(cr, -M_PI / 2);
    text(cr, "Angular error (°)", 0, 0, 0.5);
    cairo_restore(cr);
    return f;
}

void axes_box(cairo_t* cr, const Frame& f) {
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, f.x0, f.y0, f.x1 - f.x0, f.y1 - f.y0);
    cairo_stroke(cr);
}

void legend_line(cairo_t* cr, double y, const std::string& label, bool dashed) {
    const double x = W - 215;
    cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
    const double dash[] = {6, 4};
    cairo_set_dash(cr, dash, dashed ? 2 : 0, 0);
    cairo_set_line_width(cr, 1.5);
    cairo_move_to(cr, x, y - 5);
    cairo_line_to(cr, x + 24, y - 5);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    text(cr, label, x + 30, y);
}

double top_of(const GaugePlotData& d) {
    double top = 10.0;
    for (const auto& t : d.textures) top = std::max({top, t.hi_deg, t.chance_deg, t.mean_deg});
    return std::min(180.0, std::ceil(top * 1.15 / 10.0) * 10.0);
}

}  // namespace

void write_gauge_error_by_texture(const GaugePlotData& d, const std::string& path) {
    write_cairo_file(
        path, W, H,
        [&](cairo_t* cr) {
            const Frame f = begin(cr, "Gauge settings: error by texture", top_of(d));
            const int n = std::max<int>(1, int(d.textures.size()));
            const double slot = (f.x1 - f.x0) / n, bar = 0.5 * slot;
            for (int k = 0; k < int(d.textures.size()); ++k) {
                const auto& t = d.textures[std::size_t(k)];
                const double cx = f.x0 + (k + 0.5) * slot;
                texture_colour(cr, k);
                cairo_rectangle(cr, cx - 0.5 * bar, f.Y(t.mean_deg), bar, f.y1 - f.Y(t.mean_deg));
                cairo_fill(cr);
                // The 95 % interval.
                cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
                cairo_set_line_width(cr, 1.6);
                cairo_move_to(cr, cx, f.Y(t.lo_deg));
                cairo_line_to(cr, cx, f.Y(t.hi_deg));
                for (double y : {t.lo_deg, t.hi_deg}) {
                    cairo_move_to(cr, cx - 8, f.Y(y));
                    cairo_line_to(cr, cx + 8, f.Y(y));
                }
                cairo_stroke(cr);
                // After the bas-relief correction (solid) and the chance level (dashed).
                for (const auto& [v, dashed] :
                     {std::pair{t.affine_deg, false}, {t.chance_deg, true}}) {
                    const double dash[] = {6, 4};
                    cairo_set_dash(cr, dash, dashed ? 2 : 0, 0);
                    cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
                    cairo_set_line_width(cr, 1.5);
                    cairo_move_to(cr, cx - 0.5 * slot + 6, f.Y(v));
                    cairo_line_to(cr, cx + 0.5 * slot - 6, f.Y(v));
                    cairo_stroke(cr);
                    cairo_set_dash(cr, nullptr, 0, 0);
                }
                cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
                text(cr, t.name, cx, f.y1 + 20, 0.5);
                text(cr, fmt(t.mean_deg, "%.1f°"), cx + 0.5 * bar + 4, f.Y(t.mean_deg) - 4);
            }
            axes_box(cr, f);
            legend_line(cr, f.y0 + 16, "after the bas-relief fit", false);
            legend_line(cr, f.y0 + 38, "chance", true);
            cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
            text(cr, "bars: mean and 95 % CI", W - 215, f.y0 + 60);
        },
        "the gauge error plot");
}

void write_gauge_error_vs_curvature(const GaugePlotData& d, const std::string& path) {
    write_cairo_file(
        path, W, H,
        [&](cairo_t* cr) {
            double top = 10.0, cmax = 1e-6;
            for (const auto& p : d.points) {
                top = std::max(top, p.error_deg);
                cmax = std::max(cmax, p.curvedness);
            }
            const Frame f = begin(cr, "Gauge settings: error against the probe's curvature",
                                  std::min(180.0, std::ceil(top * 1.1 / 10.0) * 10.0));
            const double xstep = step_for(cmax * 1.05, 6);
            const double xmax = std::ceil(cmax * 1.05 / xstep) * xstep;
            const auto X = [&](double c) { return f.x0 + (f.x1 - f.x0) * c / xmax; };
            cairo_set_line_width(cr, 1.0);
            for (double c = 0.0; c <= xmax + 1e-12; c += xstep) {
                cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
                text(cr, fmt(c), X(c), f.y1 + 20, 0.5);
            }
            text(cr, "curvedness √((k1² + k2²)/2) at the probe (1/mm)", 0.5 * (f.x0 + f.x1), H - 14,
                 0.5);
            // Every setting, then each texture's means over five curvedness bins.
            for (const auto& p : d.points) {
                texture_colour(cr, p.texture);
                cairo_arc(cr, X(p.curvedness), f.Y(p.error_deg), 2.6, 0, 2 * M_PI);
                cairo_fill(cr);
            }
            for (int k = 0; k < int(d.textures.size()); ++k) {
                std::map<int, std::pair<double, int>> bins;
                for (const auto& p : d.points)
                    if (p.texture == k) {
                        auto& b = bins[std::min(4, int(5.0 * p.curvedness / xmax))];
                        b.first += p.error_deg;
                        ++b.second;
                    }
                texture_colour(cr, k);
                cairo_set_line_width(cr, 2.2);
                bool first = true;
                for (const auto& [bin, s] : bins) {
                    const double x = X((bin + 0.5) * xmax / 5.0), y = f.Y(s.first / s.second);
                    if (first)
                        cairo_move_to(cr, x, y);
                    else
                        cairo_line_to(cr, x, y);
                    first = false;
                }
                cairo_stroke(cr);
                cairo_rectangle(cr, W - 215, f.y0 + 8 + 22 * k, 14, 10);
                cairo_fill(cr);
                cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
                text(cr, d.textures[std::size_t(k)].name, W - 195, f.y0 + 18 + 22 * k);
            }
            axes_box(cr, f);
        },
        "the gauge curvature plot");
}

}  // namespace isoink
