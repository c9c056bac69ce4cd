#include "gauge/gauge_kit.h"

#include "core/error.h"
#include "core/random.h"
#include "core/stage_key.h"
#include "gauge/gauge_page_files.h"
#include "gauge/gauge_probes.h"
#include "io/image_writer.h"
#include "pipeline/build_textures.h"
#include "pipeline/frame_plan.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene_overrides.h"
#include "scene/scene_parse.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>

namespace isoink {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string page_file(const std::string& name) {
    for (const EmbeddedFile& f : gauge_page_files())
        if (f.name == name) return std::string(f.bytes);
    throw InputError("gauge: the page's " + name + " is not built into the program");
}

void replace(std::string& text, const std::string& marker, const std::string& with) {
    const std::size_t at = text.find(marker);
    if (at == std::string::npos) throw InputError("gauge: the page has no " + marker);
    text.replace(at, marker.size(), with);
}

// index.html: the page with its style, its script and the kit's trials inlined ("</" escaped so
// no name can end the script element).
std::string page_html(const json& data) {
    std::string html = page_file("gauge.html");
    std::string text = data.dump();
    for (std::size_t at = 0; (at = text.find("</", at)) != std::string::npos; at += 3)
        text.replace(at, 2, "<\\/");
    replace(html, "/*GAUGE_CSS*/", page_file("gauge.css"));
    replace(html, "/*GAUGE_DATA*/", text);
    replace(html, "/*GAUGE_JS*/", page_file("gauge.js"));
    return html;
}

void write_file(const fs::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out << bytes;
    if (!out.flush()) throw InputError(path.string() + ": cannot write");
}

std::vector<double> view_vector(const vec3& v) { return {v.x, v.y, v.z}; }

// A temporary folder beside the kit, removed unless renamed into place.
struct StagingFolder {
    fs::path path;
    bool kept = false;
    ~StagingFolder() {
        std::error_code ec;
        if (!kept && !path.empty()) fs::remove_all(path, ec);
    }
};

}  // namespace

json make_gauge_kit(const GaugeKitOptions& o) {
    if (o.probes < 1 || o.probes > 500) throw UsageError("gauge make: --probes: expected 1–500");
    if (o.practice < 0 || o.practice > 20)
        throw UsageError("gauge make: --practice: expected 0–20");
    if (o.repeats < 1 || o.repeats > 5) throw UsageError("gauge make: --repeats: expected 1–5");
    if (o.target_probes < 0 || o.target_probes > o.probes)
        throw UsageError("gauge make: --target-probes: expected 0 to --probes");
    if (o.textures.empty()) throw UsageError("gauge make: --textures lists nothing");
    for (std::size_t i = 0; i < o.textures.size(); ++i) {
        const std::string& t = o.textures[i];
        if (t != "opaque" && !find_texture_kind(t))
            throw UsageError("gauge make: --textures: unknown '" + t + "'; expected opaque or " +
                             texture_type_names());
        if (std::count(o.textures.begin(), o.textures.end(), t) > 1)
            throw UsageError("gauge make: --textures: '" + t + "' twice");
    }
    for (const std::string& v : o.views) {
        CameraEntry scratch;
        if (!apply_named_view(scratch, v))
            throw UsageError("gauge make: --views: unknown '" + v + "'; expected " +
                             named_view_names());
    }
    // The kit's folder: new, empty, or an earlier kit's (which it replaces).
    const fs::path out = fs::absolute(o.output).lexically_normal();
    if (fs::exists(out) &&
        (!fs::is_directory(out) || (!fs::is_empty(out) && !fs::exists(out / "key.json"))))
        throw InputError(o.output + ": exists and is not a gauge kit's folder; give a new one");
    json doc = o.scene_doc ? *o.scene_doc : read_scene_json(o.scene);
    for (const std::string& s : o.sets) apply_override(doc, s);
    const Scene base = parse_scene(
        doc, o.scene, o.scene_doc ? o.scene_dir : fs::path(o.scene).parent_path().string());
    // By default the transparent surface the scene textures (a plan figure's stroked level),
    // else the first transparent one.
    int surface = o.surface;
    for (int pass = 0; pass < 2 && o.surface < 0 && surface < 0; ++pass)
        for (std::size_t i = 0; i < base.surfaces.size() && surface < 0; ++i)
            if (base.surfaces[i].opacity < 1.0 &&
                (pass == 1 || base.surfaces[i].texture.type != TextureType::none))
                surface = int(i);
    if (surface < 0 || surface >= int(base.surfaces.size()) ||
        !(base.surfaces[std::size_t(surface)].opacity < 1.0))
        throw InputError(o.scene + ": " +
                         (o.surface < 0 ? std::string("no transparent surface to probe")
                                        : "surfaces[" + std::to_string(o.surface) +
                                              "] is not a transparent surface") +
                         " (a gauge study asks for the shape of a transparent surface)");
    int target = -1;
    if (o.target_probes > 0) {
        // A structure marked as a target (a PTV) if one is opaque, else the first opaque one.
        for (int pass = 0; pass < 2 && target < 0; ++pass)
            for (std::size_t i = 0; i < base.surfaces.size() && target < 0; ++i)
                if (base.surfaces[i].opacity >= 1.0 && (pass == 1 || base.surfaces[i].target))
                    target = int(i);
        if (target < 0)
            throw InputError(o.scene + ": --target-probes: the scene has no opaque surface");
    }

    fs::create_directories(out.parent_path());
    StagingFolder staging;
    {
        std::uint64_t r =
            std::uint64_t(::getpid()) * 0x9E3779B97F4A7C15ull ^ std::uint64_t(time(nullptr));
        char suffix[48];
        std::snprintf(suffix, sizeof suffix, ".tmp-%d-%016llx", int(::getpid()),
                      (unsigned long long)splitmix64(r));
        staging.path = out.parent_path() / ("." + out.filename().string() + suffix);
    }
    fs::create_directories(staging.path / "stimuli");

    Report load_report;
    const LoadedVolumes loaded = load_volumes(base, load_report);
    TextureCache cache;
    const std::vector<std::string> views =
        o.views.empty() ? std::vector<std::string>{"scene"} : o.views;
    json renders = json::array(), probes_json = json::array(), trials = json::array();
    json page_trials = json::array(), practice = json::array();
    std::vector<GaugeProbe> practice_probes;
    json warnings = json::array();
    std::vector<std::string> images;
    int width = 0, height = 0, probe_count = 0;
    for (std::size_t v = 0; v < views.size(); ++v) {
        Scene view_scene = base;
        if (!o.views.empty()) apply_named_view(view_scene.camera, views[v]);
        std::vector<std::string> view_images;
        std::optional<Camera> camera;
        // The first texture's scene and its plan, for the probes (the plan points into its
        // scene's surfaces: both kept for the view).
        Scene probe_scene;
        FramePlan probe_plan;
        Film probe_film(1, 1);
        std::optional<Annotations> probe_annotations;
        for (const std::string& t : o.textures) {
            Scene scene = view_scene;
            set_panel_texture(scene, std::size_t(surface), t, "gauge make");
            Report report;
            report.set_echo(v == 0 && t == o.textures.front());
            PipelineOptions options;
            options.progress = isatty(STDERR_FILENO);
            const FramePlan plan = plan_frame(scene, loaded.facts);
            RenderProducts p = render_frame(scene, loaded, plan, report, options, &cache);
            const std::string image = "stimuli/" + views[v] + "_" + t + ".png";
            write_image(p.film, (staging.path / image).string());
            view_images.push_back(image);
            images.push_back(image);
            json r = report.to_json();
            r["view"] = views[v];
            r["texture"] = t;
            renders.push_back(r);
            if (!camera) {
                camera = p.camera;
                probe_scene = scene;
                probe_plan = plan_frame(probe_scene, loaded.facts);
                probe_film = std::move(p.film);
                probe_annotations = p.annotations;
                width = probe_film.width();
                height = probe_film.height();
            }
        }
        // The plan's indices of the surfaces probed.
        const auto plan_index = [&](int scene_index) {
            for (std::size_t i = 0; i < probe_plan.surfaces.size(); ++i)
                if (probe_plan.surfaces[i].index == scene_index) return int(i);
            return -1;
        };
        ProbeOptions po;
        po.count = o.probes;
        po.surface = plan_index(surface);
        po.target = target >= 0 ? plan_index(target) : -1;
        po.target_count = o.target_probes;
        po.seed = o.seed + 1000003ull * v;
        if (probe_annotations) {
            const AnnotationBoxes boxes = annotation_boxes(*probe_annotations, width, height);
            po.free = boxes.free;
            for (const auto& box : {boxes.legend, boxes.orientation, boxes.scale_bar})
                if (box) po.keep_out.push_back(*box);
        }
        const std::vector<GaugeProbe> chosen =
            choose_probes(loaded, probe_plan, *camera, probe_film, po);
        if (chosen.empty()) {
            // Say which transparent surfaces are in front somewhere: the ones a study can probe.
            std::vector<std::uint64_t> front(probe_plan.surfaces.size(), 0);
            for (int y = 0; y < probe_film.height(); ++y)
                for (int x = 0; x < probe_film.width(); ++x) {
                    const int id = int(probe_film.surface_id(x, y));
                    if (id >= 0 && id < int(front.size())) ++front[std::size_t(id)];
                }
            std::string others;
            for (std::size_t i = 0; i < front.size(); ++i) {
                const PlannedSurface& ps = probe_plan.surfaces[i];
                if (ps.index == surface || !(ps.opacity < 1.0) ||
                    front[i] * 100 < std::uint64_t(probe_film.width()) * probe_film.height())
                    continue;
                others += std::string(others.empty() ? "" : ", ") + std::to_string(ps.index) +
                          (ps.legend.empty() ? "" : " (" + ps.legend + ")");
            }
            const PlannedSurface* probed = nullptr;
            for (const PlannedSurface& ps : probe_plan.surfaces)
                if (ps.index == surface) probed = &ps;
            throw InputError(
                o.scene + ": view '" + views[v] + "': no point of surfaces[" +
                std::to_string(surface) + "]" +
                (probed && !probed->legend.empty() ? " (" + probed->legend + ")" : "") +
                " is seen (not behind an opaque surface or a CT plane) clear of the image's edges, "
                "silhouettes and annotations to set a gauge on" +
                (others.empty() ? std::string(" (no transparent surface is in front anywhere)")
                                : "; transparent surfaces in front: " + others +
                                      " — choose one with --surface N"));
        }
        const int on_target = int(std::count_if(chosen.begin(), chosen.end(),
                                                [](const GaugeProbe& g) { return g.on_target; }));
        if (int(chosen.size()) < o.probes || on_target < o.target_probes) {
            char text[400];
            std::snprintf(text, sizeof text,
                          "view '%s': %d probes fit (%d on the target) of the %d asked for (%d on "
                          "the target): each keeps apart from the others and clear of edges, "
                          "silhouettes and annotations; give fewer or a larger image",
                          views[v].c_str(), int(chosen.size()), on_target, o.probes,
                          o.target_probes);
            warnings.push_back(text);
        }
        if (v == 0 && o.practice > 0) {
            ProbeOptions pp = po;
            pp.count = o.practice;
            pp.target_count = 0;
            pp.seed = o.seed + 77;
            pp.avoid = chosen;
            practice_probes = choose_probes(loaded, probe_plan, *camera, probe_film, pp);
            for (std::size_t k = 0; k < practice_probes.size(); ++k)
                practice.push_back(
                    {{"image", view_images[k % view_images.size()]},
                     {"pixel", {practice_probes[k].pixel_x, practice_probes[k].pixel_y}},
                     {"normal_view", view_vector(practice_probes[k].normal_view)}});
        }
        for (const GaugeProbe& g : chosen) {
            char pid[16];
            std::snprintf(pid, sizeof pid, "P%02d", ++probe_count);
            probes_json.push_back({{"id", pid},
                                   {"view", views[v]},
                                   {"pixel", {g.pixel_x, g.pixel_y}},
                                   {"world_mm", view_vector(g.world)},
                                   {"normal_view", view_vector(g.normal_view)},
                                   {"k1", g.k1},
                                   {"k2", g.k2},
                                   {"on_target", g.on_target}});
            for (std::size_t t = 0; t < o.textures.size(); ++t)
                for (int r = 0; r < o.repeats; ++r) {
                    char id[16];
                    std::snprintf(id, sizeof id, "T%04zu", trials.size() + 1);
                    trials.push_back({{"id", id},
                                      {"texture", o.textures[t]},
                                      {"view", views[v]},
                                      {"image", view_images[t]},
                                      {"pixel", {g.pixel_x, g.pixel_y}},
                                      {"probe", pid},
                                      {"repeat", r},
                                      {"normal_view", view_vector(g.normal_view)},
                                      {"k1", g.k1},
                                      {"k2", g.k2},
                                      {"on_target", g.on_target}});
                    page_trials.push_back(
                        {{"id", id}, {"image", view_images[t]}, {"pixel", {g.pixel_x, g.pixel_y}}});
                }
        }
    }
    json key = {{"format", "isoink gauge key 1"}, {"scene", o.scene},       {"seed", o.seed},
                {"image_size", {width, height}},  {"textures", o.textures}, {"views", views},
                {"repeats", o.repeats},           {"probes", probes_json},  {"trials", trials}};
    char kit_id[32];
    std::snprintf(kit_id, sizeof kit_id, "gk-%016llx",
                  (unsigned long long)StageKey().add(key.dump()).value());
    key["kit"] = kit_id;
    write_file(staging.path / "key.json", key.dump(1) + "\n");
    const json data = {{"kit", kit_id},
                       {"seed", std::string(kit_id) + ":" + std::to_string(o.seed)},
                       {"image_size", {width, height}},
                       {"trials", page_trials},
                       {"practice", practice}};
    write_file(staging.path / "index.html", page_html(data));
    // Into place: an earlier kit out first, then the new one renamed over.
    if (fs::exists(out)) fs::remove_all(out);
    fs::rename(staging.path, out);
    staging.kept = true;
    return {{"kit", kit_id},
            {"folder", out.string()},
            {"trials", trials.size()},
            {"probes", probes_json.size()},
            {"practice", practice.size()},
            {"images", images},
            {"warnings", warnings},
            {"load", load_report.to_json()["stages"]},
            {"renders", renders}};
}

}  // namespace isoink
