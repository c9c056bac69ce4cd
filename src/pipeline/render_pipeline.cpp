#include "pipeline/render_pipeline.h"

#include "core/error.h"
#include "core/memory.h"
#include "core/simd.h"
#include "io/line_drawing.h"
#include "metrics/line_drawing_metrics.h"
#include "pipeline/build_textures.h"
#include "pipeline/figure_annotations.h"
#include "pipeline/figure_framing.h"
#include "pipeline/line_stages.h"
#include "pipeline/scene_volumes.h"
#include "pipeline/shared_work.h"
#include "volume/macrocells.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>

namespace isoink {
namespace {

// A bar on stderr that appears only for renders longer than half a second.
class ProgressBar {
public:
    explicit ProgressBar(bool enabled)
        : enabled_(enabled), start_(std::chrono::steady_clock::now()) {}
    ~ProgressBar() {
        if (shown_) std::fprintf(stderr, "\r%60s\r", "");
    }
    void update(double fraction) {
        if (!enabled_) return;
        std::lock_guard<std::mutex> lock(mutex_);
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        const int percent = int(fraction * 100.0);
        if (elapsed < 0.5 || percent == last_) return;
        last_ = percent;
        shown_ = true;
        const int filled = percent * 40 / 100;
        std::fprintf(stderr, "\rraycast [%.*s%*s] %3d%%", filled,
                     "########################################", 40 - filled, "", percent);
        std::fflush(stderr);
    }

private:
    bool enabled_, shown_ = false;
    int last_ = -1;
    std::mutex mutex_;
    std::chrono::steady_clock::time_point start_;
};

const char* method_name(IntersectMethod m) {
    return m == IntersectMethod::exact ? "exact" : "march";
}

// The texture's type and every key it reads, as the texture table lists them; the marks'
// colour is the one used (the scene's or the default), which the plan resolved.
json texture_settings(const TextureEntry& t, const PlannedSurface& p) {
    json j = {{"type", texture_kind(t.type).name}};
    for (const TextureKey& key : texture_keys()) {
        if (!key.used_by_type(t.type)) continue;
        if (std::holds_alternative<std::optional<vec3> TextureParams::*>(key.member))
            j[key.name] = {p.texture_color.r, p.texture_color.g, p.texture_color.b};
        else  // numbers and booleans are JSON already, strings come quoted
            j[key.name] = json::parse(key.value_text(*p.params));
    }
    return j;
}

// The axis a "facing" plane is normal to: the one a named view implies (coronal from the front
// or back, sagittal from the sides, axial from above, below and the oblique view, which looks
// down on it), else the one the view direction runs along most.
int facing_axis(const CameraEntry& camera, const vec3& forward) {
    if (camera.view == "anterior" || camera.view == "posterior") return 1;
    if (camera.view == "left" || camera.view == "right") return 0;
    if (!camera.view.empty()) return 2;
    const vec3 f = glm::abs(forward);
    return f.z >= f.x && f.z >= f.y ? 2 : f.y >= f.x ? 1 : 0;
}

// The scene's slices as plane layers through their resolved points. `drawn`: the box of the
// surfaces (where their isovalues cross cells), for planes clipped to it; `facing`: the axis of
// planes that face the camera.
std::vector<PlaneLayer> plane_layers(const Scene& scene, const LoadedVolumes& loaded,
                                     const Box& drawn, int facing) {
    std::vector<PlaneLayer> out;
    for (std::size_t i = 0; i < scene.slices.size(); ++i) {
        const SliceEntry& s = scene.slices[i];
        PlaneLayer p;
        p.volume = &loaded.volumes.at(s.volume);
        p.normal = vec3(0.0);
        // Axial planes are normal to z (superior), coronal to y, sagittal to x (LPS).
        int axis = s.orientation == SliceOrientation::axial     ? 2
                   : s.orientation == SliceOrientation::coronal ? 1
                                                                : 0;
        if (s.orientation == SliceOrientation::facing) axis = facing;
        p.normal[axis] = 1.0;
        p.offset = glm::dot(p.normal, loaded.figure.slice_points[i]);
        p.window_width = s.window_width;
        p.window_level = s.window_level;
        p.opacity = s.opacity;
        if (s.clip_margin_mm && drawn.lo.x <= drawn.hi.x)
            p.clip = Box{drawn.lo - vec3(*s.clip_margin_mm), drawn.hi + vec3(*s.clip_margin_mm)};
        out.push_back(p);
    }
    return out;
}

// A line vertex behind an opaque slice plane is hidden, as behind an opaque surface.
void hide_behind_planes(std::vector<Polyline>& lines, const std::vector<PlaneLayer>& planes,
                        const Camera& camera) {
    for (Polyline& l : lines)
        for (std::size_t i = 0; i < l.points.size(); ++i) {
            if (!l.visible[i]) continue;
            const vec2 px = camera.project(l.points[i]);
            const Ray ray = camera.ray(px.x, px.y);
            const double t_vertex = glm::dot(l.points[i] - ray.origin, ray.dir);
            for (const PlaneLayer& p : planes) {
                double t = 0.0, grey = 0.0;
                if (p.opacity >= 1.0 && plane_hit(p, ray, t_vertex - 1e-6, t, grey)) {
                    l.visible[i] = false;
                    break;
                }
            }
        }
}

void append_corners(const Box& b, std::vector<vec3>& out) {
    if (!(b.lo.x <= b.hi.x && b.lo.y <= b.hi.y && b.lo.z <= b.hi.z)) return;
    for (int c = 0; c < 8; ++c)
        out.push_back(
            vec3(c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y, c & 4 ? b.hi.z : b.lo.z));
}

// Where an axis-aligned slice plane can be drawn: its volume's extent within its clip box,
// flattened onto the plane (empty when they do not meet).
Box drawn_rectangle(const PlaneLayer& p) {
    const Box v = p.volume->grid().world_bounds();
    Box b{glm::max(v.lo, p.clip.lo), glm::min(v.hi, p.clip.hi)};
    for (int a = 0; a < 3; ++a)
        if (std::abs(p.normal[a]) == 1.0) {
            const double at = p.offset * p.normal[a];
            if (at < b.lo[a] || at > b.hi[a]) return Box{vec3(1.0), vec3(-1.0)};
            b.lo[a] = b.hi[a] = at;
        }
    return b;
}

// Where what is drawn shows in the view of `spec`, in mm along its image right and up from its
// target: each reached surface's crossed edges and each slice plane as clipped.
void content_extent(const std::vector<SurfaceLayer>& layers, const std::vector<bool>& reached,
                    const std::vector<PlaneLayer>& planes, const CameraSpec& spec, int width,
                    int height, vec2& lo, vec2& hi) {
    const Camera oriented(spec, width, height);
    const vec3 right = oriented.right(), up = glm::normalize(glm::cross(right, oriented.forward()));
    lo = vec2(1e300);
    hi = vec2(-1e300);
    for (std::size_t i = 0; i < layers.size(); ++i) {
        vec2 a, b;
        if (reached[i] && layers[i].blocks->surface_extent(*layers[i].volume, layers[i].isovalue,
                                                           spec.target, right, up, a, b)) {
            lo = glm::min(lo, a);
            hi = glm::max(hi, b);
        }
    }
    std::vector<vec3> corners;
    for (const PlaneLayer& p : planes) append_corners(drawn_rectangle(p), corners);
    for (const vec3& c : corners) {
        const vec2 at(glm::dot(c - spec.target, right), glm::dot(c - spec.target, up));
        lo = glm::min(lo, at);
        hi = glm::max(hi, at);
    }
}

// A plane's orientation by its normal: axial (z), coronal (y) or sagittal (x).
const char* orientation_name(const PlaneLayer& p) {
    return p.normal.z != 0.0 ? "axial" : p.normal.y != 0.0 ? "coronal" : "sagittal";
}

json slices_json(const Scene& scene, const LoadedVolumes& loaded,
                 const std::vector<PlaneLayer>& planes) {
    json out = json::array();
    for (std::size_t i = 0; i < scene.slices.size(); ++i) {
        const SliceEntry& s = scene.slices[i];
        const vec3 p = loaded.figure.slice_points[i];
        out.push_back({{"volume", s.volume},
                       {"orientation", orientation_name(planes[i])},
                       {"through", {p.x, p.y, p.z}},
                       {"through_from", loaded.figure.slice_from[i]},
                       {"window", s.window.empty() ? "explicit" : s.window},
                       {"window_width", s.window_width},
                       {"window_level", s.window_level},
                       {"opacity", s.opacity}});
    }
    return out;
}

}  // namespace

json scene_settings_json(const Scene& s, const FramePlan& plan) {
    json j;
    j["image"] = {{"width", s.image.width}, {"height", s.image.height}};
    j["samples"] = s.render.samples;
    j["seed"] = s.render.seed;
    j["intersection"] = method_name(s.render.method);
    if (s.render.method == IntersectMethod::march) j["step_mm"] = s.render.step_mm;
    j["normal_kernel"] = "central differences, trilinear";
    j["termination_alpha"] = s.render.termination_alpha;
    j["max_crossings"] = s.render.max_crossings;
    j["ray_packets"] = uses_packets(s.render);
    j["simd"] = simd_target();
    j["macrocell_cells"] = Macrocells::block_cells;
    j["memory_limit_bytes"] = memory_limit_bytes();
    json surfaces = json::array();
    for (const PlannedSurface& p : plan.surfaces) {
        const SurfaceEntry& e = s.surfaces[std::size_t(p.index)];
        surfaces.push_back({{"volume", e.volume},
                            {"isovalue", p.isovalue},
                            {"opacity", e.opacity},
                            {"first_crossing_only", e.first_crossing_only},
                            {"texture", texture_settings(e.texture, p)}});
    }
    j["surfaces"] = surfaces;
    return j;
}

Film render_scene(const Scene& scene, Report& report, const PipelineOptions& options) {
    return std::move(render_products(scene, report, options).film);
}

RenderProducts render_products(const Scene& scene, Report& report, const PipelineOptions& options,
                               SharedWork* shared) {
    check_cancel(options.cancel);
    if (!shared) {
        const LoadedVolumes loaded = load_volumes(scene, report);
        check_cancel(options.cancel);
        const FramePlan plan = plan_frame(scene, loaded.facts, 0, options.lines_only);
        return render_frame(scene, loaded, plan, report, options);
    }
    const LoadedVolumes& loaded = shared->volumes(scene, report);
    check_cancel(options.cancel);
    const FramePlan plan = plan_frame(scene, loaded.facts, 0, options.lines_only);
    PipelineOptions o = options;
    o.line_setups = &shared->line_setups();
    RenderProducts products = render_frame(scene, loaded, plan, report, o, &shared->textures());
    shared->finish_job(products.plan);
    return products;
}

namespace {

// What a frame draws and how it is seen before its camera is fitted.
struct FrameGeometry {
    std::vector<SurfaceLayer> layers;
    std::vector<bool> reached;  // whether the surface crosses any cell
    CameraSpec spec;            // the scene's camera, resolved
    std::vector<PlaneLayer> planes;
    std::string slice_name;  // the first plane's orientation as drawn, "" without one
    bool fits = false;       // an orthographic orbit camera that fits its content
};

FrameGeometry frame_geometry(const Scene& scene, const LoadedVolumes& loaded, const FramePlan& plan,
                             Report* report) {
    FrameGeometry g;
    Box bounds{vec3(1e300), vec3(-1e300)};
    for (const PlannedSurface& s : plan.surfaces) {
        SurfaceLayer l;
        l.volume = &loaded.volumes.at(s.volume);
        l.blocks = &loaded.blocks.at(s.volume);
        l.isovalue = s.isovalue;
        l.color = s.color;
        l.opacity = s.opacity;
        l.first_crossing_only = s.first_crossing_only;
        g.layers.push_back(l);
        // The camera frames where the surfaces can be, not the whole grid.
        Box b;
        g.reached.push_back(l.blocks->surface_bounds(*l.volume, l.isovalue, b));
        if (g.reached.back()) {
            bounds.lo = glm::min(bounds.lo, b.lo);
            bounds.hi = glm::max(bounds.hi, b.hi);
        }
    }
    for (std::size_t i = 0; report && i < g.layers.size(); ++i) {
        if (!g.reached[i] && bounds.lo.x <= bounds.hi.x) {
            const PlannedSurface& p = plan.surfaces[i];
            report->warn("surfaces[" + std::to_string(p.index) + "]" +
                         (p.legend.empty() ? "" : " (" + p.legend + ")") +
                         ": no voxel of volume '" + p.volume + "' reaches " +
                         std::to_string(p.isovalue) + "; the surface is empty");
        }
    }
    if (bounds.lo.x > bounds.hi.x) {
        if (report)
            report->warn(
                "no surface: no isovalue crosses a cell of its volume; the image shows only "
                "the background");
        bounds = g.layers.front().volume->grid().world_bounds();
    }
    const double aspect = double(scene.image.width) / scene.image.height;
    g.spec = resolve_camera(plan.camera, bounds, aspect);
    g.planes = plane_layers(scene, loaded, bounds,
                            facing_axis(plan.camera, glm::normalize(g.spec.target - g.spec.eye)));
    g.slice_name = g.planes.empty() ? "" : orientation_name(g.planes[0]);
    const CameraEntry& ce = plan.camera;
    g.fits = ce.fit_content && ce.projection == Projection::orthographic && ce.orbit &&
             !ce.height_mm && !ce.distance_mm;
    return g;
}

Annotations frame_annotations(const Scene& scene, const LoadedVolumes& loaded,
                              const FramePlan& plan, const FrameGeometry& g) {
    return plan.runs("annotate")
               ? build_annotations(scene, plan, loaded.figure, g.reached, g.slice_name)
               : Annotations{};
}

}  // namespace

ContentView content_view(const Scene& scene, const LoadedVolumes& loaded, const FramePlan& plan) {
    const FrameGeometry g = frame_geometry(scene, loaded, plan, nullptr);
    ContentView v;
    v.oriented = g.spec;
    content_extent(g.layers, g.reached, g.planes, g.spec, scene.image.width, scene.image.height,
                   v.lo, v.hi);
    v.annotations = frame_annotations(scene, loaded, plan, g);
    v.slice_name = g.slice_name;
    return v;
}

RenderProducts render_frame(const Scene& scene, const LoadedVolumes& loaded,
                            const FramePlan& planned, Report& report,
                            const PipelineOptions& options, TextureCache* cache) {
    RenderProducts products{Film(1, 1), {}, Camera(CameraSpec{}, 1, 1), {}, {}, {}, planned, {}};
    // The plan as this frame renders it: pixel sizes resolved once the camera is known.
    FramePlan& plan = products.plan;
    FrameGeometry g = frame_geometry(scene, loaded, plan, &report);
    std::vector<SurfaceLayer>& layers = g.layers;
    const std::vector<bool>& reached = g.reached;
    const std::vector<PlaneLayer>& planes = g.planes;
    const std::string& slice_name = g.slice_name;
    CameraSpec spec = g.spec;
    if (g.fits) {
        vec2 lo, hi;
        content_extent(layers, reached, planes, spec, scene.image.width, scene.image.height, lo,
                       hi);
        const AnnotationBoxes boxes = annotation_boxes(frame_annotations(scene, loaded, plan, g),
                                                       scene.image.width, scene.image.height);
        const double ppm =
            options.pixels_per_mm > 0.0 ? options.pixels_per_mm : content_scale(lo, hi, boxes);
        spec = frame_content(spec, lo, hi, boxes, scene.image.width, scene.image.height, ppm);
    }
    products.camera = Camera(spec, scene.image.width, scene.image.height);
    const Camera& camera = products.camera;
    const double size_mm_per_pixel = 1.0 / (camera.pixels_per_mm() * options.pixel_size_scale);
    resolve_pixel_sizes(plan, loaded.facts, size_mm_per_pixel, products.params);
    if (options.strokes) {
        options.strokes->mm_per_pixel = size_mm_per_pixel;
        options.strokes->rekey(plan, loaded.facts);
    }
    report.settings() = scene_settings_json(scene, plan);
    report.settings()["camera"] = {
        {"projection",
         camera.spec().projection == Projection::perspective ? "perspective" : "orthographic"},
        {"eye", {camera.spec().eye.x, camera.spec().eye.y, camera.spec().eye.z}},
        {"target", {camera.spec().target.x, camera.spec().target.y, camera.spec().target.z}},
        {"fov_deg", camera.spec().fov_deg},
        {"mm_per_pixel", 1.0 / camera.pixels_per_mm()}};
    if (!planes.empty()) report.settings()["slices"] = slices_json(scene, loaded, planes);
    TextureCache local;
    const std::vector<std::shared_ptr<const SurfaceTexture>> textures = build_textures(
        plan, layers, cache ? *cache : local, report, options.strokes, options.cancel);
    for (std::size_t i = 0; i < layers.size(); ++i) layers[i].texture = textures[i].get();
    if (options.textures_only) return products;

    std::vector<Polyline> lines =
        run_line_stages(scene.lines, plan, layers, camera, report, options.seeds,
                        options.line_stats, options.line_setups, options.cancel);
    check_cancel(options.cancel);
    // Only when visible and hidden pieces are drawn differently (the visibility stage runs).
    if (!planes.empty() && plan.runs("visibility")) hide_behind_planes(lines, planes, camera);
    if (plan.runs("lines")) {
        const DrawingMetrics m = drawing_metrics(lines, scene.lines.style, camera);
        report.extra()["line_drawing"] = {{"ink", m.ink},
                                          {"drawn_length_px", m.drawn_length_px},
                                          {"runs", m.runs},
                                          {"short_runs", m.short_runs},
                                          {"short_share", m.short_share},
                                          {"short_px", 10.0}};
    }

    if (plan.runs("annotate"))
        products.annotations = build_annotations(scene, plan, loaded.figure, reached, slice_name);
    for (const std::string& w : scene.warnings) report.warn(w);
    for (const auto& t : textures)
        products.curvature.push_back(t && t->curvature ? *t->curvature : std::vector<Curvature>{});
    const PlannedStage& raycast = plan.stage("raycast");
    if (!raycast.runs) {
        report.skip_stage("raycast", raycast.reason);
        report.skip_stage("composite", plan.stage("composite").reason);
        // A vector page's annotations are drawn when it is written.
        if (!plan.runs("annotate")) report.skip_stage("annotate", plan.stage("annotate").reason);
        products.lines = std::move(lines);
        return products;
    }
    check_cancel(options.cancel);
    if (options.progress_hook) options.progress_hook(0.0);
    products.film = Film(scene.image.width, scene.image.height);
    Film& film = products.film;
    RenderSettings settings = scene.render;
    settings.serial = options.serial;
    report.begin_stage("raycast");
    RenderCounters c;
    {
        ProgressBar bar(options.progress);
        c = render(layers, planes, camera, scene.shading, settings, film, [&](double f) {
            check_cancel(options.cancel);
            bar.update(f);
            if (options.progress_hook) options.progress_hook(f);
        });
    }
    check_cancel(options.cancel);
    json& st = report.end_stage();
    st["rays"] = c.rays;
    st["hits"] = c.hits;
    st["cells_visited"] = c.cells;
    st["blocks_visited"] = c.blocks;
    st["blocks_skipped"] = c.blocks_skipped;
    st["cells_skipped"] = c.cells_skipped;
    st["macrocell_leaps"] = c.leaps;
    if (settings.method == IntersectMethod::march) st["field_samples"] = c.samples;
    st["zero_gradient_normals"] = c.zero_gradient_normals;
    st["early_terminations"] = c.early_terminations;
    st["texture_queries"] = c.texture_queries;
    st["texture_covered"] = c.texture_covered;
    if (!planes.empty()) st["plane_hits"] = c.plane_hits;
    st["rays_per_second"] =
        st["seconds"].get<double>() > 0 ? double(c.rays) / st["seconds"].get<double>() : 0.0;
    const PlannedStage& composite = plan.stage("composite");
    const std::string page_draws = "the page draws them over the image (vector)";
    if (composite.runs && !options.overlays_on_film) {
        report.skip_stage("composite", page_draws);
    } else if (composite.runs) {
        report.begin_stage("composite");
        draw_lines_on_film(lines, scene.lines.style, camera, film);
        report.end_stage();
    } else {
        report.skip_stage("composite", composite.reason);
    }
    const PlannedStage& annotate = plan.stage("annotate");
    if (annotate.runs && !options.overlays_on_film) {
        report.skip_stage("annotate", page_draws);
    } else if (annotate.runs) {
        report.begin_stage("annotate");
        products.annotation_layout = draw_annotations_on_film(*products.annotations, camera, film);
        report.end_stage()["legend_entries"] = products.annotations->legend.size();
    } else {
        report.skip_stage("annotate", annotate.reason);
    }
    if (c.zero_gradient_normals)
        report.warn(std::to_string(c.zero_gradient_normals) +
                    " crossings had a zero gradient; their normals face the viewer");
    products.lines = std::move(lines);
    return products;
}

}  // namespace isoink
