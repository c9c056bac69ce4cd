#include "io/dvh_plot.h"

#include "core/color.h"
#include "core/error.h"
#include "io/cairo_file.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

namespace isoink {
namespace {

void srgb_source(cairo_t* cr, const vec3& linear) {
    const auto c = [](double x) { return linear_to_srgb(std::clamp(x, 0.0, 1.0)); };
    cairo_set_source_rgb(cr, c(linear.r), c(linear.g), c(linear.b));
}

double text_width(cairo_t* cr, const std::string& t) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, t.c_str(), &e);
    return e.x_advance;
}

void text_at(cairo_t* cr, const std::string& t, double x, double y, double align_x = 0.0) {
    cairo_move_to(cr, x - align_x * text_width(cr, t), y);
    cairo_show_text(cr, t.c_str());
}

// A round tick step giving about `n` ticks over [0, max].
double tick_step(double max, int n) {
    const double raw = max / n, decade = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * decade >= raw) return m * decade;
    return 10.0 * decade;
}

// A plan's line style: solid, dashed, dotted, dash-dotted, in units of the font size.
void plan_dash(cairo_t* cr, int plan, double f) {
    static const std::vector<std::vector<double>> styles = {
        {}, {0.6, 0.4}, {0.12, 0.3}, {0.6, 0.3, 0.12, 0.3}};
    std::vector<double> d = styles[std::size_t(plan) % styles.size()];
    for (double& x : d) x *= f;
    cairo_set_dash(cr, d.data(), int(d.size()), 0.0);
}

std::string number(double v) {
    char t[32];
    std::snprintf(t, sizeof t, "%g", std::abs(v) < 1e-9 ? 0.0 : v);
    return t;
}

void draw(cairo_t* cr, const DvhPlot& p) {
    const double W = p.width, H = p.height, f = std::max(11.0, H / 45.0);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, f);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    // The legend's entries: every curve; with several plans each ROI once (solid) and then each
    // plan's line style once (grey).
    struct Entry {
        std::string label;
        vec3 color;
        bool thick;
        int plan;
    };
    std::vector<Entry> legend;
    for (const DvhCurve& c : p.curves)
        if (p.plans.size() < 2 || std::none_of(legend.begin(), legend.end(), [&](const Entry& e) {
                return e.label == c.label && e.color == c.color;
            }))
            legend.push_back({c.label, c.color, c.target, p.plans.size() < 2 ? c.plan : 0});
    if (p.plans.size() >= 2) {
        legend.push_back({"", vec3(1.0), false, 0});  // a gap
        for (std::size_t k = 0; k < p.plans.size(); ++k)
            legend.push_back({p.plans[k], vec3(0.05), false, int(k)});
    }
    double legend_w = 0.0;
    for (const Entry& e : legend) legend_w = std::max(legend_w, text_width(cr, e.label));
    legend_w += 3.5 * f;
    const double x0 = 4.6 * f, x1 = W - legend_w - 1.5 * f;
    const double y0 =
        (p.title.empty() ? 1.5 * f : 3.0 * f) + (p.prescription_gy > 0.0 ? 2.2 * f : 0.0);
    const double y1 = H - 3.6 * f;
    double max_gy = 0.0;
    for (const DvhCurve& c : p.curves)
        for (std::size_t i = 0; i < c.gy.size(); ++i)
            if (c.pct[i] > 0.05) max_gy = std::max(max_gy, c.gy[i]);
    max_gy = std::max({max_gy * 1.05, p.prescription_gy * 1.15, 1.0});
    const double gx = tick_step(max_gy, 10);
    max_gy = std::ceil(max_gy / gx) * gx;
    const auto X = [&](double gy) { return x0 + (x1 - x0) * gy / max_gy; };
    const auto Y = [&](double pct) { return y1 - (y1 - y0) * pct / 100.0; };
    // Grid, axes and their labels.
    cairo_set_line_width(cr, 1.0);
    for (double g = 0.0; g <= max_gy + 1e-9; g += gx) {
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
        cairo_move_to(cr, X(g), y0);
        cairo_line_to(cr, X(g), y1);
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        text_at(cr, number(g), X(g), y1 + 1.3 * f, 0.5);
    }
    for (double v = 0.0; v <= 100.0 + 1e-9; v += 10.0) {
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
        cairo_move_to(cr, x0, Y(v));
        cairo_line_to(cr, x1, Y(v));
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        text_at(cr, number(v), x0 - 0.4 * f, Y(v) + 0.35 * f, 1.0);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
    cairo_stroke(cr);
    text_at(cr, "Dose (Gy)", 0.5 * (x0 + x1), H - 1.0 * f, 0.5);
    cairo_save(cr);
    cairo_translate(cr, 1.3 * f, 0.5 * (y0 + y1));
    cairo_rotate(cr, -M_PI / 2);
    text_at(cr, "Volume (% of the ROI)", 0, 0, 0.5);
    cairo_restore(cr);
    if (!p.title.empty()) {
        cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
        cairo_set_font_size(cr, 1.2 * f);
        text_at(cr, p.title, 0.5 * W, 1.8 * f, 0.5);
        cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                               CAIRO_FONT_WEIGHT_NORMAL);
        cairo_set_font_size(cr, f);
    }
    // The prescription and the levels: ticks and % along the top, the prescription's line.
    if (p.prescription_gy > 0.0) {
        cairo_set_font_size(cr, 0.85 * f);
        // Every level's tick; its label where it does not crowd one already drawn (100 first).
        std::vector<double> levels = p.levels_pct;
        std::stable_sort(levels.begin(), levels.end(), [](double a, double b) {
            return std::abs(a - 100.0) < std::abs(b - 100.0);
        });
        std::vector<std::pair<double, double>> drawn;  // labels' extents along x
        for (double level : levels) {
            const double x = X(level / 100.0 * p.prescription_gy);
            if (x > x1 + 0.5) continue;
            cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
            cairo_move_to(cr, x, y0);
            cairo_line_to(cr, x, y0 - 0.5 * f);
            cairo_stroke(cr);
            const std::string t = number(level);
            const double half = 0.5 * text_width(cr, t) + 0.25 * f;
            if (std::any_of(drawn.begin(), drawn.end(), [&](const auto& d) {
                    return x - half < d.second && x + half > d.first;
                }))
                continue;
            drawn.push_back({x - half, x + half});
            text_at(cr, t, x, y0 - 0.8 * f, 0.5);
        }
        text_at(cr, p.prescription_axis, x1, y0 - 1.9 * f, 1.0);
        cairo_set_font_size(cr, f);
        const double dash[] = {5.0, 4.0};
        cairo_set_dash(cr, dash, 2, 0.0);
        cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
        cairo_set_line_width(cr, 1.2);
        cairo_move_to(cr, X(p.prescription_gy), y0);
        cairo_line_to(cr, X(p.prescription_gy), y1);
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0.0);
    }
    // The curves, organs first so the targets lie on top.
    cairo_save(cr);
    cairo_rectangle(cr, x0, y0 - 2, x1 - x0 + 2, y1 - y0 + 4);
    cairo_clip(cr);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (int pass = 0; pass < 2; ++pass)
        for (const DvhCurve& c : p.curves) {
            if (c.target != (pass == 1) || c.gy.empty()) continue;
            srgb_source(cr, c.color);
            cairo_set_line_width(cr, c.target ? std::max(2.5, 0.2 * f) : std::max(1.5, 0.11 * f));
            plan_dash(cr, c.plan, f);
            cairo_move_to(cr, X(c.gy[0]), Y(c.pct[0]));
            for (std::size_t i = 1; i < c.gy.size(); ++i)
                cairo_line_to(cr, X(c.gy[i]), Y(c.pct[i]));
            cairo_stroke(cr);
        }
    cairo_restore(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    // The legend.
    double ly = y0 + 0.8 * f;
    for (const Entry& e : legend) {
        const double lx = x1 + 1.2 * f;
        if (!e.label.empty()) {
            srgb_source(cr, e.color);
            cairo_set_line_width(cr, e.thick ? 3.0 : 1.8);
            plan_dash(cr, e.plan, 0.8 * f);
            cairo_move_to(cr, lx, ly - 0.35 * f);
            cairo_line_to(cr, lx + 1.8 * f, ly - 0.35 * f);
            cairo_stroke(cr);
            cairo_set_dash(cr, nullptr, 0, 0.0);
            cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
            text_at(cr, e.label, lx + 2.3 * f, ly);
        }
        ly += (e.label.empty() ? 0.6 : 1.45) * f;
    }
}

}  // namespace

void draw_dvh_plot(cairo_t* cr, const DvhPlot& p) {
    cairo_save(cr);
    cairo_rectangle(cr, 0, 0, p.width, p.height);
    cairo_clip(cr);
    draw(cr, p);
    cairo_restore(cr);
}

void write_dvh_plot(const DvhPlot& p, const std::string& path) {
    write_cairo_file(
        path, p.width, p.height, [&](cairo_t* cr) { draw_dvh_plot(cr, p); }, "a DVH plot");
}

}  // namespace isoink
