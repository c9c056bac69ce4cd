#include "io/line_drawing.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <cmath>

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/image_writer.h"

namespace isoink {
namespace {

double screen_length(const Polyline& l, const Camera& camera) {
    double len = 0.0;
    for (std::size_t i = 1; i < l.points.size(); ++i)
        len += glm::length(camera.project(l.points[i]) - camera.project(l.points[i - 1]));
    return len;
}

// Strokes every run of points whose visibility equals `visible`, with that stroke's style.
void stroke_runs(cairo_t* cr, const std::vector<Polyline>& lines, const LineStyle& style, const Camera& camera,
                 bool visible, bool srgb_colour) {
    const LineStroke& s = visible ? style.visible : style.hidden;
    if (s.omit) return;
    cairo_set_line_width(cr, s.width_px);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_dash(cr, s.dash_px.empty() ? nullptr : s.dash_px.data(), int(s.dash_px.size()), 0.0);
    const vec3 c = srgb_colour ? vec3(linear_to_srgb(s.color.r), linear_to_srgb(s.color.g), linear_to_srgb(s.color.b))
                               : s.color;
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    for (const Polyline& l : lines) {
        const std::size_t n = l.points.size();
        if (n < 2 || screen_length(l, camera) < style.min_length_px) continue;
        const std::size_t segments = l.closed ? n : n - 1;
        bool open = false;
        for (std::size_t i = 0; i < segments; ++i) {
            const std::size_t j = (i + 1) % n;
            // A segment belongs to a run when both ends agree; a changing one goes to the visible side.
            const bool seg_visible = l.visible[i] && l.visible[j] ? true : (!l.visible[i] && !l.visible[j] ? false : true);
            if (seg_visible != visible) {
                open = false;
                continue;
            }
            const vec2 a = camera.project(l.points[i]), b = camera.project(l.points[j]);
            if (!open) cairo_move_to(cr, a.x, a.y);
            cairo_line_to(cr, b.x, b.y);
            open = true;
        }
        cairo_new_sub_path(cr);
    }
    cairo_stroke(cr);
}

}  // namespace

void draw_lines_on_film(const std::vector<Polyline>& lines, const LineStyle& style, const Camera& camera, Film& film) {
    // Each stroke style draws its coverage into its own alpha mask, composited in linear light.
    for (bool visible : {false, true}) {
        const LineStroke& s = visible ? style.visible : style.hidden;
        if (s.omit) continue;
        cairo_surface_t* mask = cairo_image_surface_create(CAIRO_FORMAT_A8, film.width(), film.height());
        cairo_t* cr = cairo_create(mask);
        cairo_set_antialias(cr, CAIRO_ANTIALIAS_GOOD);
        stroke_runs(cr, lines, style, camera, visible, false);
        cairo_destroy(cr);
        cairo_surface_flush(mask);
        const unsigned char* data = cairo_image_surface_get_data(mask);
        const int stride = cairo_image_surface_get_stride(mask);
        for (int y = 0; y < film.height(); ++y)
            for (int x = 0; x < film.width(); ++x) {
                const float a = data[y * stride + x] / 255.0f;
                if (a <= 0.0f) continue;
                fvec4& p = film.rgba(x, y);
                p = p * (1.0f - a) + fvec4(fvec3(s.color), 1.0f) * a;
            }
        cairo_surface_destroy(mask);
    }
}

void write_vector_lines(const std::vector<Polyline>& lines, const LineStyle& style, const Camera& camera,
                        const std::string& path) {
    const std::string ext = file_extension(path);
    if (ext != ".svg" && ext != ".pdf") throw InputError(path + ": vector lines are written as .svg or .pdf");
    AtomicOutput out(path);
    cairo_surface_t* surface = ext == ".svg"
                                   ? cairo_svg_surface_create(out.temp_path().c_str(), camera.width(), camera.height())
                                   : cairo_pdf_surface_create(out.temp_path().c_str(), camera.width(), camera.height());
    if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(surface);
        throw InputError(path + ": cairo could not create the file");
    }
    cairo_t* cr = cairo_create(surface);
    stroke_runs(cr, lines, style, camera, false, true);
    stroke_runs(cr, lines, style, camera, true, true);
    cairo_destroy(cr);
    cairo_surface_finish(surface);
    const cairo_status_t st = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    if (st != CAIRO_STATUS_SUCCESS) throw InputError(path + ": cairo failed to write: " + cairo_status_to_string(st));
    out.commit();
}

}  // namespace isoink
