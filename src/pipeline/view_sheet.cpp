#include "pipeline/view_sheet.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/image_writer.h"
#include "io/line_drawing.h"
#include "pipeline/figure_framing.h"
#include "scene/scene_parse.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

namespace isoink {
namespace {

using Rect = AnnotationLayout::Rect;

std::string heading(std::string view) {
    if (!view.empty()) view[0] = char(std::toupper(static_cast<unsigned char>(view[0])));
    return view;
}

// Distinct names in their order, as prose: "coronal, sagittal and axial".
std::string prose_list(const std::vector<std::string>& names) {
    std::vector<std::string> distinct;
    for (const std::string& n : names)
        if (!n.empty() && std::find(distinct.begin(), distinct.end(), n) == distinct.end())
            distinct.push_back(n);
    std::string out;
    for (std::size_t i = 0; i < distinct.size(); ++i)
        out += (i == 0 ? "" : i + 1 == distinct.size() ? " and " : ", ") + distinct[i];
    return out;
}

// The scene as panel `view` draws it: seen from the view, fitted to its content, annotated with
// its heading and orientation marker only (the page has the legend, scale bar and caption).
Scene panel_scene(const Scene& scene, const std::string& view, double font_px) {
    Scene s = scene;
    s.sheet = {};
    apply_named_view(s.camera, view);
    s.camera.fit_content = true;
    s.camera.height_mm.reset();
    s.camera.distance_mm.reset();
    AnnotationsEntry& a = s.annotations;
    a.legend = false;
    a.scale_bar = false;
    a.caption.clear();
    a.patient = false;
    a.title = heading(view);
    a.font_px = font_px;
    return s;
}

bool on_left(Corner c) { return c == Corner::top_left || c == Corner::bottom_left; }

}  // namespace

namespace {

// The common scale of panels at `rects`: the smallest of theirs (a panel with nothing drawn has
// none; 0 when none has).
double common_scale(const std::vector<Rect>& rects, const std::vector<vec2>& lo,
                    const std::vector<vec2>& hi,
                    const std::function<AnnotationBoxes(int, int, std::size_t)>& panel_boxes) {
    double scale = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < rects.size(); ++i) {
        const double s =
            content_scale(lo[i], hi[i], panel_boxes(int(rects[i].w), int(rects[i].h), i));
        if (s > 0.0) scale = std::min(scale, s);
    }
    return std::isfinite(scale) ? scale : 0.0;
}

// Rectangles for tracks of these widths and heights, gap apart, from the grid's corner.
std::vector<Rect> track_rects(const Rect& grid, const std::vector<double>& widths,
                              const std::vector<double>& heights, double gap, std::size_t n) {
    std::vector<Rect> out;
    const std::size_t c = widths.size();
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t row = i / c, col = i % c;
        double x = grid.x, y = grid.y;
        for (std::size_t j = 0; j < col; ++j) x += widths[j] + gap;
        for (std::size_t j = 0; j < row; ++j) y += heights[j] + gap;
        out.push_back(
            Rect{std::round(x), std::round(y), std::floor(widths[col]), std::floor(heights[row])});
    }
    return out;
}

}  // namespace

SheetLayout layout_sheet(const Rect& grid, const std::vector<vec2>& lo, const std::vector<vec2>& hi,
                         const std::function<AnnotationBoxes(int, int, std::size_t)>& panel_boxes,
                         double gap, int columns) {
    const std::size_t n = lo.size();
    SheetLayout best;
    if (n == 0) return best;
    // What a panel's heading, margins and orientation marker take (the same at any size),
    // measured on a large panel; and each content's size per unit of scale, with its margin.
    const double big = 1 << 14;
    std::vector<double> inset_w(n), inset_h(n), marker_w(n), marker_h(n);
    std::vector<vec2> size(n);
    for (std::size_t i = 0; i < n; ++i) {
        const AnnotationBoxes b = panel_boxes(int(big), int(big), i);
        inset_w[i] = big - b.free.w;
        inset_h[i] = big - b.free.h;
        marker_w[i] = b.orientation ? b.orientation->w : 0.0;
        marker_h[i] = b.orientation ? b.orientation->h : 0.0;
        const bool empty = !(hi[i].x >= lo[i].x && hi[i].y >= lo[i].y);
        size[i] = empty ? vec2(0.0) : glm::max(hi[i] - lo[i], vec2(1e-3)) * (1.0 + 2 * 0.04);
    }
    const auto consider = [&](int c, int r, const std::vector<Rect>& rects) {
        const double s = common_scale(rects, lo, hi, panel_boxes);
        if (s > best.pixels_per_mm * (1.0 + 1e-9) || best.panels.empty()) {
            best.columns = c;
            best.rows = r;
            best.pixels_per_mm = s;
            best.panels = rects;
        }
    };
    for (int c = columns > 0 ? columns : 1; c <= (columns > 0 ? columns : int(n)); ++c) {
        const int r = int((n + std::size_t(c) - 1) / std::size_t(c));
        const double room_w = grid.w - (c - 1) * gap, room_h = grid.h - (r - 1) * gap;
        if (room_w / c < 16 || room_h / r < 16) continue;
        // Equal panels; then tracks as wide as their widest content and as tall as their
        // tallest, each marker above or beside its content, the room left shared out evenly.
        consider(c, r,
                 track_rects(grid, std::vector<double>(std::size_t(c), room_w / c),
                             std::vector<double>(std::size_t(r), room_h / r), gap, n));
        for (bool beside : {false, true}) {
            std::vector<double> fixed_w(std::size_t(c), 0.0), fixed_h(std::size_t(r), 0.0);
            std::vector<double> per_w(std::size_t(c), 0.0), per_h(std::size_t(r), 0.0);
            for (std::size_t i = 0; i < n; ++i) {
                const std::size_t col = i % std::size_t(c), row = i / std::size_t(c);
                fixed_w[col] = std::max(fixed_w[col], inset_w[i] + (beside ? marker_w[i] : 0.0));
                fixed_h[row] = std::max(fixed_h[row], inset_h[i] + (beside ? 0.0 : marker_h[i]));
                per_w[col] = std::max(per_w[col], size[i].x);
                per_h[row] = std::max(per_h[row], size[i].y);
            }
            const auto sum = [](const std::vector<double>& v) {
                double t = 0.0;
                for (double x : v) t += x;
                return t;
            };
            const double sw = sum(per_w) > 0.0 ? (room_w - sum(fixed_w)) / sum(per_w) : 0.0;
            const double sh = sum(per_h) > 0.0 ? (room_h - sum(fixed_h)) / sum(per_h) : 0.0;
            const double s = std::min(sw, sh);
            if (!(s > 0.0)) continue;
            std::vector<double> widths, heights;
            for (int j = 0; j < c; ++j) widths.push_back(fixed_w[j] + s * per_w[j]);
            for (int j = 0; j < r; ++j) heights.push_back(fixed_h[j] + s * per_h[j]);
            const double spare_w = (room_w - sum(widths)) / c,
                         spare_h = (room_h - sum(heights)) / r;
            for (double& w : widths) w += spare_w;
            for (double& h : heights) h += spare_h;
            if (*std::min_element(widths.begin(), widths.end()) < 16 ||
                *std::min_element(heights.begin(), heights.end()) < 16)
                continue;
            consider(c, r, track_rects(grid, widths, heights, gap, n));
        }
    }
    return best;
}

SheetProducts render_sheet(const Scene& scene, Report& report, const PipelineOptions& options) {
    SheetProducts sheet;
    const int W = scene.image.width, H = scene.image.height;
    sheet.width = W;
    sheet.height = H;
    sheet.background = scene.render.background;
    const double f = scene.annotations.font_px.value_or(std::max(11.0, H / 56.0));
    const double gap = std::round(0.6 * f);
    const LoadedVolumes loaded = load_volumes(scene, report);
    check_cancel(options.cancel);

    // Each view's content in its view plane (it does not depend on the panel's size).
    const std::vector<std::string>& views = scene.sheet.views;
    std::vector<Scene> scenes;
    std::vector<vec2> lo, hi;
    std::vector<Annotations> marks;
    std::vector<std::string> slices;
    for (const std::string& v : views) {
        scenes.push_back(panel_scene(scene, v, f));
        const FramePlan plan = plan_frame(scenes.back(), loaded.facts, 0, options.lines_only);
        const ContentView cv = content_view(scenes.back(), loaded, plan);
        lo.push_back(cv.lo);
        hi.push_back(cv.hi);
        marks.push_back(cv.annotations);
        slices.push_back(cv.slice_name);
    }

    // The page's annotations: the legend, scale bar, title and caption ("{slice}": the planes the
    // panels draw), no orientation marker (each panel has its own).
    Scene page = scene;
    page.sheet = {};
    AnnotationsEntry& pa = page.annotations;
    pa.orientation = false;
    pa.font_px = f;
    for (std::size_t at; (at = pa.caption.find("{slice}")) != std::string::npos;)
        pa.caption.replace(
            at, 7, slices.empty() || prose_list(slices).empty() ? "no" : prose_list(slices));
    sheet.annotations =
        content_view(page, loaded, plan_frame(page, loaded.facts, 0, options.lines_only))
            .annotations;
    Annotations& a = sheet.annotations;
    // The legend's column holds the scale bar beneath it; the panels fill the rest.
    const bool bar = a.scale_bar;
    a.scale_bar = false;
    const AnnotationBoxes boxes = annotation_boxes(a, W, H);
    a.scale_bar = bar;
    double column = boxes.legend ? boxes.legend->w : 0.0;
    if (bar) column = std::max(column, 7.0 * f);
    const bool left = on_left(a.legend_at);
    a.scale_bar_at = left ? Corner::bottom_left : Corner::bottom_right;
    Rect grid = boxes.free;
    if (column > 0.0) {
        grid.w -= column + gap;
        if (left) grid.x += column + gap;
    }
    const SheetLayout layout = layout_sheet(
        grid, lo, hi, [&](int w, int h, std::size_t i) { return annotation_boxes(marks[i], w, h); },
        gap, scene.sheet.columns);
    if (layout.panels.empty())
        throw InputError((scene.path.empty() ? std::string("scene") : scene.path) + ": sheet: a " +
                         std::to_string(W) + "×" + std::to_string(H) + " page leaves no room for " +
                         std::to_string(views.size()) +
                         " panels of at least 16×16 pixels beside its legend; give a larger "
                         "image.width and image.height");
    sheet.columns = layout.columns;
    sheet.rows = layout.rows;
    sheet.pixels_per_mm = layout.pixels_per_mm;
    const double ppm = layout.pixels_per_mm > 0.0 ? layout.pixels_per_mm : 1.0;
    // The scale bar: a round length that fits the column.
    if (bar && !(a.scale_bar_mm > 0.0))
        a.scale_bar_mm = round_scale_length(5.0 * (column - f) / ppm);
    CameraSpec pc;
    pc.projection = Projection::orthographic;
    pc.eye = vec3(0.0, 0.0, 1.0);
    pc.target = vec3(0.0);
    pc.up = vec3(0.0, 1.0, 0.0);
    pc.height_mm = H / ppm;
    sheet.page_camera = Camera(pc, W, H);

    // The panels, from volumes loaded once and texture products shared by key.
    TextureCache cache;
    json panels = json::array();
    for (std::size_t i = 0; i < views.size(); ++i) {
        check_cancel(options.cancel);
        Scene& s = scenes[i];
        const Rect& r = layout.panels[i];
        s.image.width = int(r.w);
        s.image.height = int(r.h);
        const FramePlan plan = plan_frame(s, loaded.facts, 0, options.lines_only);
        Report pr;
        pr.set_echo(i == 0);  // the later panels' warnings repeat the first one's
        PipelineOptions o = options;
        o.pixels_per_mm = layout.pixels_per_mm;
        SheetPanel p{views[i], r, render_frame(s, loaded, plan, pr, o, &cache)};
        const json j = pr.to_json();
        if (i == 0) report.settings() = j["settings"];
        json labels = json::array();
        for (const AnnotationLayout::Label& l : p.products.annotation_layout.axis_labels)
            labels.push_back({{"text", l.text}, {"at", {l.at.x, l.at.y}}});
        panels.push_back({{"view", views[i]},
                          {"rect", {r.x, r.y, r.w, r.h}},
                          {"camera", j["settings"]["camera"]},
                          {"orientation_labels", labels},
                          {"stages", j["stages"]}});
        sheet.panels.push_back(std::move(p));
    }
    report.extra()["sheet"] = {{"views", views},
                               {"columns", sheet.columns},
                               {"rows", sheet.rows},
                               {"mm_per_pixel", 1.0 / ppm},
                               {"scale_bar_mm", a.scale_bar ? a.scale_bar_mm : 0.0},
                               {"panels", panels}};
    return sheet;
}

namespace {

std::vector<Rect> panel_rects(const SheetProducts& sheet) {
    std::vector<Rect> out;
    for (const SheetPanel& p : sheet.panels) out.push_back(p.rect);
    return out;
}

}  // namespace

Film sheet_film(const SheetProducts& sheet, AnnotationLayout* page_layout) {
    Film page(sheet.width, sheet.height);
    const fvec4 bg = sheet.background;
    const fvec4 premultiplied(fvec3(bg) * bg.a, bg.a);
    for (int y = 0; y < page.height(); ++y)
        for (int x = 0; x < page.width(); ++x) {
            page.rgba(x, y) = premultiplied;
            page.depth(x, y) = 0.0f;
            page.surface_id(x, y) = -1.0f;
        }
    for (const SheetPanel& p : sheet.panels) {
        const Film& f = p.products.film;
        const int x0 = int(p.rect.x), y0 = int(p.rect.y);
        for (int y = 0; y < f.height() && y0 + y < page.height(); ++y)
            for (int x = 0; x < f.width() && x0 + x < page.width(); ++x) {
                page.rgba(x0 + x, y0 + y) = f.rgba(x, y);
                page.depth(x0 + x, y0 + y) = f.depth(x, y);
                page.surface_id(x0 + x, y0 + y) = f.surface_id(x, y);
            }
    }
    draw_on_film(
        page,
        [&](cairo_t* cr) {
            draw_frames(cr, panel_rects(sheet), sheet.annotations.font_px);
            const AnnotationLayout l = draw_annotations(cr, sheet.annotations, sheet.page_camera);
            if (page_layout) *page_layout = l;
        },
        "the sheet's legend, scale bar and frames");
    return page;
}

void write_sheet(const SheetProducts& sheet, const LineStyle& style, const std::string& path) {
    const std::string ext = file_extension(path);
    if (ext != ".svg" && ext != ".pdf") {
        write_image(sheet_film(sheet), path);
        return;
    }
    std::vector<VectorPanel> panels;
    for (const SheetPanel& p : sheet.panels) {
        const RenderProducts& r = p.products;
        VectorPanel v;
        v.camera = &r.camera;
        v.offset = vec2(p.rect.x, p.rect.y);
        // A lines-only page has no image (the film is 1×1).
        if (r.film.width() == r.camera.width()) v.raster = &r.film;
        v.lines = &r.lines;
        v.style = &style;
        if (r.annotations) v.annotations = &*r.annotations;
        panels.push_back(v);
    }
    write_vector_page(path, sheet.width, sheet.height, panels, [&](cairo_t* cr) {
        draw_frames(cr, panel_rects(sheet), sheet.annotations.font_px);
        draw_annotations(cr, sheet.annotations, sheet.page_camera);
    });
}

}  // namespace isoink
