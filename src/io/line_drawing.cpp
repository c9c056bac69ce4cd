#include "io/line_drawing.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/cairo_status.h"
#include "io/image_writer.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace isoink {
namespace {

using Piece = StylePiece;

// Every drawn piece resolved to one of a few distinct strokes; pieces are listed per stroke in
// drawing order (hidden-looking strokes first, so visible lines lie on top).
struct ResolvedLines {
    std::vector<LineStroke> strokes;
    std::vector<std::vector<Piece>> pieces;
};

ResolvedLines resolve(const std::vector<Polyline>& lines, const LineStyle& style,
                      const Camera& camera) {
    ResolvedLines out;
    std::vector<bool> from_visible;
    for_each_piece(lines, style, camera, [&](const Piece& p, const LineStroke& s) {
        if (s.omit) return;
        std::size_t k = 0;
        while (k < out.strokes.size() && !(out.strokes[k] == s)) ++k;
        if (k == out.strokes.size()) {
            out.strokes.push_back(s);
            out.pieces.emplace_back();
            from_visible.push_back(p.visible());
        }
        out.pieces[k].push_back(p);
    });
    // Stable: strokes first met on hidden pieces draw first.
    std::vector<std::size_t> order;
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t k = 0; k < out.strokes.size(); ++k)
            if (from_visible[k] == (pass == 1)) order.push_back(k);
    ResolvedLines sorted;
    for (std::size_t k : order) {
        sorted.strokes.push_back(out.strokes[k]);
        sorted.pieces.push_back(std::move(out.pieces[k]));
    }
    return sorted;
}

// Strokes one stroke's pieces, joining consecutive pieces of a polyline into one path.
void stroke_pieces(cairo_t* cr, const LineStroke& s, const std::vector<Piece>& pieces,
                   const Camera& camera, bool srgb_colour) {
    cairo_set_line_width(cr, s.width_px);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_dash(cr, s.dash_px.empty() ? nullptr : s.dash_px.data(), int(s.dash_px.size()), 0.0);
    const vec3 c = srgb_colour ? vec3(linear_to_srgb(s.color.r), linear_to_srgb(s.color.g),
                                      linear_to_srgb(s.color.b))
                               : s.color;
    cairo_set_source_rgba(cr, c.r, c.g, c.b, s.opacity);
    const Polyline* line = nullptr;
    std::size_t last = 0;
    for (const Piece& p : pieces) {
        const vec2 a = camera.project(p.line->points[p.i]), b = camera.project(p.line->points[p.j]);
        if (p.line != line || p.i != last) {
            cairo_new_sub_path(cr);
            cairo_move_to(cr, a.x, a.y);
        }
        cairo_line_to(cr, b.x, b.y);
        line = p.line;
        last = p.j;
    }
    cairo_stroke(cr);
}

}  // namespace

void draw_lines_on_film(const std::vector<Polyline>& lines, const LineStyle& style,
                        const Camera& camera, Film& film) {
    // Each stroke draws its coverage into its own alpha mask, composited in linear light.
    const ResolvedLines r = resolve(lines, style, camera);
    for (std::size_t k = 0; k < r.strokes.size(); ++k) {
        const LineStroke& s = r.strokes[k];
        cairo_surface_t* mask =
            cairo_image_surface_create(CAIRO_FORMAT_A8, film.width(), film.height());
        cairo_t* cr = cairo_create(mask);
        cairo_set_antialias(cr, CAIRO_ANTIALIAS_GOOD);
        stroke_pieces(cr, s, r.pieces[k], camera, false);
        try {
            destroy_checked(cr, "lines");
        } catch (...) {
            cairo_surface_destroy(mask);
            throw;
        }
        cairo_surface_flush(mask);
        const unsigned char* data = cairo_image_surface_get_data(mask);
        const int stride = cairo_image_surface_get_stride(mask);
        for (int y = 0; y < film.height(); ++y)
            for (int x = 0; x < film.width(); ++x) {
                const float a = data[y * stride + x] / 255.0f;  // coverage × opacity
                if (a <= 0.0f) continue;
                fvec4& p = film.rgba(x, y);
                p = p * (1.0f - a) + fvec4(fvec3(s.color), 1.0f) * a;
            }
        cairo_surface_destroy(mask);
    }
}

namespace {

// The film as a cairo image: sRGB, premultiplied 8-bit ARGB.
cairo_surface_t* film_image(const Film& film) {
    cairo_surface_t* img =
        cairo_image_surface_create(CAIRO_FORMAT_ARGB32, film.width(), film.height());
    cairo_surface_flush(img);
    unsigned char* data = cairo_image_surface_get_data(img);
    const int stride = cairo_image_surface_get_stride(img);
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            const fvec4 d = display_pixel(film.rgba(x, y));
            std::uint32_t word = std::uint32_t(std::lround(255.0 * d.a)) << 24;
            for (int c = 0; c < 3; ++c)
                word |= std::uint32_t(std::lround(255.0 * d.a * d[c])) << (16 - 8 * c);
            std::memcpy(data + std::size_t(y) * stride + 4 * std::size_t(x), &word, 4);
        }
    cairo_surface_mark_dirty(img);
    return img;
}

}  // namespace

void write_vector_lines(const std::vector<Polyline>& lines, const LineStyle& style,
                        const Camera& camera, const std::string& path, const Film* raster,
                        const Annotations* annotations) {
    VectorPanel p;
    p.camera = &camera;
    p.raster = raster;
    p.lines = &lines;
    p.style = &style;
    p.annotations = annotations;
    write_vector_page(path, camera.width(), camera.height(), {p});
}

void write_vector_page(const std::string& path, int width, int height,
                       const std::vector<VectorPanel>& panels,
                       const std::function<void(cairo_t*)>& overlay) {
    const std::string ext = file_extension(path);
    if (ext != ".svg" && ext != ".pdf")
        throw InputError(path + ": vector lines are written as .svg or .pdf");
    AtomicOutput out(path);
    cairo_surface_t* surface =
        ext == ".svg" ? cairo_svg_surface_create(out.temp_path().c_str(), width, height)
                      : cairo_pdf_surface_create(out.temp_path().c_str(), width, height);
    if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(surface);
        throw InputError(path + ": cairo could not create the file");
    }
    // A W×H image is a W×H-pixel SVG (cairo's default unit is the point, 4/3 of a pixel).
    if (ext == ".svg") cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_PX);
    cairo_t* cr = cairo_create(surface);
    for (const VectorPanel& p : panels) {
        cairo_save(cr);
        cairo_translate(cr, p.offset.x, p.offset.y);
        cairo_rectangle(cr, 0, 0, p.camera->width(), p.camera->height());
        cairo_clip(cr);
        if (p.raster) {
            cairo_surface_t* img = film_image(*p.raster);
            cairo_set_source_surface(cr, img, 0, 0);
            cairo_paint(cr);
            cairo_surface_destroy(img);
        }
        if (p.lines && p.style) {
            const ResolvedLines r = resolve(*p.lines, *p.style, *p.camera);
            for (std::size_t k = 0; k < r.strokes.size(); ++k)
                stroke_pieces(cr, r.strokes[k], r.pieces[k], *p.camera, true);
        }
        if (p.annotations) draw_annotations(cr, *p.annotations, *p.camera);
        cairo_restore(cr);
    }
    if (overlay) overlay(cr);
    try {
        destroy_checked(cr, path);
    } catch (...) {
        cairo_surface_destroy(surface);
        throw;
    }
    cairo_surface_finish(surface);
    const cairo_status_t st = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    if (st != CAIRO_STATUS_SUCCESS)
        throw InputError(path + ": cairo failed to write: " + cairo_status_to_string(st));
    out.commit();
}

}  // namespace isoink
