#include "io/plot.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/cairo_status.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace isoink {

std::vector<std::size_t> pareto_front(const std::vector<PlotPoint>& p) {
    std::vector<std::size_t> order(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return p[a].x != p[b].x ? p[a].x < p[b].x : p[a].y < p[b].y;
    });
    std::vector<std::size_t> front;
    double best = 1e300;
    for (std::size_t i : order)
        if (p[i].y < best) {
            front.push_back(i);
            best = p[i].y;
        }
    return front;
}

void write_pareto_plot(const std::vector<PlotPoint>& points, const std::string& x_label,
                       const std::string& y_label, const std::string& title,
                       const std::string& path) {
    const int W = 720, H = 520, left = 90, right = 30, top = 50, bottom = 70;
    // Decades spanning the positive values; zero errors sit on the bottom axis.
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (const PlotPoint& p : points) {
        if (p.x > 0) xmin = std::min(xmin, p.x), xmax = std::max(xmax, p.x);
        if (p.y > 0) ymin = std::min(ymin, p.y), ymax = std::max(ymax, p.y);
    }
    if (xmin > xmax) xmin = 1e-3, xmax = 1;
    if (ymin > ymax) ymin = 1e-6, ymax = 1;
    const double lx0 = std::floor(std::log10(xmin)),
                 lx1 = std::max(lx0 + 1, std::ceil(std::log10(xmax)));
    const double ly0 = std::floor(std::log10(ymin)) - 1,
                 ly1 = std::max(ly0 + 1, std::ceil(std::log10(ymax)));
    auto X = [&](double x) {
        return left + (W - left - right) * (std::log10(std::max(x, 1e-300)) - lx0) / (lx1 - lx0);
    };
    auto Y = [&](double y) {
        const double ly = y > 0 ? std::log10(y) : ly0;
        return H - bottom - (H - top - bottom) * (std::max(ly, ly0) - ly0) / (ly1 - ly0);
    };
    cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
    cairo_t* cr = cairo_create(s);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 13);
    // Grid and decade labels.
    cairo_set_line_width(cr, 1);
    char buf[64];
    for (double d = lx0; d <= lx1 + 1e-9; d += 1) {
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.9);
        cairo_move_to(cr, X(std::pow(10, d)), top);
        cairo_line_to(cr, X(std::pow(10, d)), H - bottom);
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
        std::snprintf(buf, sizeof buf, "1e%d", int(d));
        cairo_move_to(cr, X(std::pow(10, d)) - 14, H - bottom + 18);
        cairo_show_text(cr, buf);
    }
    for (double d = ly0; d <= ly1 + 1e-9; d += 1) {
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.9);
        cairo_move_to(cr, left, Y(std::pow(10, d)));
        cairo_line_to(cr, W - right, Y(std::pow(10, d)));
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
        std::snprintf(buf, sizeof buf, "1e%d", int(d));
        cairo_move_to(cr, left - 42, Y(std::pow(10, d)) + 4);
        cairo_show_text(cr, buf);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, left + 120, H - 22);
    cairo_show_text(cr, x_label.c_str());
    cairo_save(cr);
    cairo_move_to(cr, 22, H - bottom - 60);
    cairo_rotate(cr, -M_PI / 2);
    cairo_show_text(cr, y_label.c_str());
    cairo_restore(cr);
    cairo_set_font_size(cr, 15);
    cairo_move_to(cr, left, 30);
    cairo_show_text(cr, title.c_str());
    cairo_set_font_size(cr, 12);
    // The Pareto front, then every point with its label.
    const std::vector<std::size_t> front = pareto_front(points);
    cairo_set_source_rgb(cr, 0.85, 0.3, 0.1);
    cairo_set_line_width(cr, 2);
    for (std::size_t k = 0; k < front.size(); ++k) {
        const PlotPoint& p = points[front[k]];
        k == 0 ? cairo_move_to(cr, X(p.x), Y(p.y)) : cairo_line_to(cr, X(p.x), Y(p.y));
    }
    cairo_stroke(cr);
    // Labels go beside their point where they overlap no label already placed and no other
    // point, and stay inside the image (right, then left, above then below, then further off),
    // else where they overlap least.
    struct Box {
        double x0, y0, x1, y1;
    };
    std::vector<Box> placed;
    auto overlap = [](const Box& a, const Box& b) {
        const double w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0),
                     h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
        return w > 0 && h > 0 ? w * h : 0.0;
    };
    // Every other point is kept clear too, with a margin, so a label never sits beside a
    // point that is not its own.
    std::vector<Box> markers;
    for (const PlotPoint& p : points)
        markers.push_back(Box{X(p.x) - 12, Y(p.y) - 12, X(p.x) + 12, Y(p.y) + 12});
    for (std::size_t i = 0; i < points.size(); ++i) {
        const bool on_front = std::find(front.begin(), front.end(), i) != front.end();
        const PlotPoint& p = points[i];
        const double px = X(p.x), py = Y(p.y);
        on_front ? cairo_set_source_rgb(cr, 0.85, 0.3, 0.1)
                 : cairo_set_source_rgb(cr, 0.2, 0.35, 0.75);
        cairo_arc(cr, px, py, on_front ? 5 : 4, 0, 2 * M_PI);
        cairo_fill(cr);
        cairo_text_extents_t e;
        cairo_text_extents(cr, p.label.c_str(), &e);
        const double w = e.x_advance, asc = 11, desc = 3;  // 13 px type
        const double dxs[] = {7, -7 - w}, dys[] = {-6, 15, -20, 29, -34, 43};
        double best_x = px + 7, best_y = py - 6, best_cost = 1e300;
        for (double dy : dys)
            for (double dx : dxs) {
                const Box b{px + dx, py + dy - asc, px + dx + w, py + dy + desc};
                double cost = 0.0;
                for (const Box& o : placed) cost += overlap(b, o);
                for (std::size_t j = 0; j < markers.size(); ++j)
                    if (j != i) cost += 4.0 * overlap(b, markers[j]);
                if (b.x0 < 2 || b.x1 > W - 2 || b.y0 < 2 || b.y1 > H - 2) cost += 1e6;
                if (cost < best_cost) best_cost = cost, best_x = px + dx, best_y = py + dy;
            }
        placed.push_back(Box{best_x, best_y - asc, best_x + w, best_y + desc});
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        cairo_move_to(cr, best_x, best_y);
        cairo_show_text(cr, p.label.c_str());
    }
    try {
        destroy_checked(cr, path);
    } catch (...) {
        cairo_surface_destroy(s);
        throw;
    }
    AtomicOutput out(path);
    const cairo_status_t st = cairo_surface_write_to_png(s, out.temp_path().c_str());
    cairo_surface_destroy(s);
    if (st != CAIRO_STATUS_SUCCESS)
        throw InputError(path + ": could not write the plot: " + cairo_status_to_string(st));
    out.commit();
}

}  // namespace isoink
