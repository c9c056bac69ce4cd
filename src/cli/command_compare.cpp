// `isoink compare SCENE.json -o MONTAGE.png`: the same view once per texture on one surface,
// laid out and labelled, as in the strokes paper's figures 3–5.
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "io/annotations.h"
#include "io/montage.h"
#include "pipeline/frame_plan.h"
#include "pipeline/plan_dvh.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene_overrides.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

namespace isoink {
namespace {

struct CompareArgs {
    std::string scene, output, report, textures = "none,opaque,strokes,random_strokes";
    std::vector<std::string> sets, with, rois;
    int surface = -1, columns = 0;
    bool dvh = false;
    CommonFlags common;
};

// The last panel of `--dvh`: every plan's DVH on one plot, a panel's size.
Film dvh_panel(const std::vector<PlanDvh>& plans, int width, int height) {
    Film film(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) film.rgba(x, y) = fvec4(1.0f);
    DvhPlot plot = dvh_plot(plans, width, height);
    plot.title.clear();  // the montage labels the panel
    draw_on_film(
        film, [&](cairo_t* cr) { draw_dvh_plot(cr, plot); }, "the dose–volume histograms");
    return film;
}

// Plans side by side: each scene as it is, all through the first one's camera (its resolved
// eye, target and up), each panel with its own legend and labelled with its title or name; with
// `--dvh` a last panel overlays every plan's DVH, each plan in its line style.
void run_compare_scenes(const CompareArgs& a) {
    std::vector<std::string> paths{a.scene};
    paths.insert(paths.end(), a.with.begin(), a.with.end());
    std::vector<Film> films;
    std::vector<std::string> labels;
    std::vector<PlanDvh> plans;
    json reports = json::array();
    std::optional<CameraSpec> shared;
    std::string shared_view;  // the first scene's named view: what a "facing" CT plane faces
    for (const std::string& path : paths) {
        json doc = read_scene_json(path);
        for (const std::string& s : a.sets) apply_override(doc, s);
        Scene scene = parse_scene(doc, path, std::filesystem::path(path).parent_path().string());
        if (shared) {
            CameraEntry& c = scene.camera;
            c.orbit = false;
            c.view = shared_view;  // not an orbit any more: it only names what planes face
            c.projection = shared->projection;
            c.eye = shared->eye;
            c.target = shared->target;
            c.up = shared->up;
            c.fov_deg = shared->fov_deg;
            c.height_mm = shared->height_mm;
        }
        Report report;
        PipelineOptions options;
        options.progress = isatty(STDERR_FILENO);
        const LoadedVolumes loaded = load_volumes(scene, report);
        const FramePlan plan = plan_frame(scene, loaded.facts);
        RenderProducts p = render_frame(scene, loaded, plan, report, options);
        if (!shared) {
            shared = p.camera.spec();
            shared_view = scene.camera.view;
        }
        films.push_back(std::move(p.film));
        // Its title, else its file's name; a title another panel has, with the file's name.
        const std::string stem = std::filesystem::path(path).stem().string();
        std::string label = scene.annotations.title.empty() ? stem : scene.annotations.title;
        if (std::find(labels.begin(), labels.end(), label) != labels.end())
            label += " (" + stem + ")";
        labels.push_back(label);
        if (a.dvh) {
            report.begin_stage("dvh");
            std::vector<PlanDvh> own = scene_dvhs(scene, loaded, a.rois, report);
            report.end_stage();
            // A scene's one dose is known by its panel's label; several as "panel · dose".
            for (PlanDvh& d : own)
                d.label = own.size() == 1 ? labels.back() : labels.back() + " · " + d.label;
            plans.insert(plans.end(), own.begin(), own.end());
        }
        json r = report.to_json();
        r["scene"] = path;
        reports.push_back(r);
    }
    if (a.dvh) {
        films.push_back(dvh_panel(plans, films.front().width(), films.front().height()));
        labels.push_back(plans.size() > 1 ? "Dose–volume histograms" : "Dose–volume histogram");
    }
    std::vector<const Film*> ptrs;
    for (const Film& f : films) ptrs.push_back(&f);
    write_montage(ptrs, labels, a.columns > 0 ? a.columns : int(films.size()), a.output);
    if (!a.report.empty()) {
        Report r;
        r.extra()["renders"] = reports;
        if (a.dvh) r.extra()["dvh"] = dvh_json(plans);
        r.write(a.report);
    }
}

// A panel: a texture of the table, or "opaque" (the surface made opaque, untextured).
const char* label(const std::string& t) {
    const TextureKind* kind = find_texture_kind(t);
    return kind ? kind->label : "opaque";
}

// One panel per texture of one scene.
void run_compare_textures(const CompareArgs& a) {
    json doc = read_scene_json(a.scene);
    for (const std::string& s : a.sets) apply_override(doc, s);
    const Scene base =
        parse_scene(doc, a.scene, std::filesystem::path(a.scene).parent_path().string());
    int surface = a.surface;
    if (surface < 0) {
        // The first transparent surface is the one the textures are for.
        surface = 0;
        for (std::size_t i = 0; i < base.surfaces.size(); ++i)
            if (base.surfaces[i].opacity < 1.0) {
                surface = int(i);
                break;
            }
    }
    if (surface >= int(base.surfaces.size()))
        throw UsageError("compare: --surface " + std::to_string(surface) + ": the scene has " +
                         std::to_string(base.surfaces.size()) + " surfaces");
    std::vector<std::string> names;
    {
        std::stringstream s(a.textures);
        std::string t;
        while (std::getline(s, t, ',')) {
            if (t != "opaque" && !find_texture_kind(t))
                throw UsageError("compare: --textures: unknown '" + t + "'; expected opaque or " +
                                 texture_type_names());
            names.push_back(t);
        }
    }
    if (names.empty()) throw UsageError("compare: --textures lists nothing");
    // The volumes load once; panels share the texture products their keys share (strokes,
    // random strokes and spots of one surface share its marching cubes and centres).
    Report load_report;
    const LoadedVolumes loaded = load_volumes(base, load_report);
    TextureCache cache;
    std::vector<Film> films;
    json reports = json::array();
    for (const std::string& t : names) {
        Scene scene = base;
        set_panel_texture(scene, std::size_t(surface), t, "compare");
        Report report;
        PipelineOptions options;
        options.progress = isatty(STDERR_FILENO);
        const FramePlan plan = plan_frame(scene, loaded.facts);
        films.push_back(std::move(render_frame(scene, loaded, plan, report, options, &cache).film));
        json r = report.to_json();
        r["texture"] = t;
        reports.push_back(r);
    }
    std::vector<const Film*> ptrs;
    std::vector<std::string> labels;
    for (std::size_t i = 0; i < films.size(); ++i) {
        ptrs.push_back(&films[i]);
        labels.push_back(label(names[i]));
    }
    const int columns = a.columns > 0 ? a.columns : (names.size() == 4 ? 2 : 3);
    write_montage(ptrs, labels, columns, a.output);
    if (!a.report.empty()) {
        Report r;
        r.extra()["load"] = load_report.to_json()["stages"];
        r.extra()["renders"] = reports;
        r.write(a.report);
    }
}

const std::vector<std::string> montage_formats = {".png", ".jpg", ".jpeg", ".tif", ".tiff"};

// Outputs checked before anything loads; the montage and the report appear together or not at
// all.
void run_compare(const CompareArgs& a) {
    const ThreadLimit limit(a.common.threads);
    prepare_output(a.output, "montage", montage_formats);
    if (!a.report.empty()) prepare_output(a.report, "report");
    if (a.dvh && a.with.empty())
        throw UsageError(
            "compare: --dvh overlays the DVHs of plans compared with --with; the texture panels "
            "of one scene share one DVH (isoink dvh SCENE)");
    if (!a.rois.empty() && !a.dvh) throw UsageError("compare: --rois chooses the ROIs of --dvh");
    OutputGroup outputs;
    if (a.with.empty())
        run_compare_textures(a);
    else
        run_compare_scenes(a);
    outputs.commit();
}

}  // namespace

void add_compare_command(CLI::App& root) {
    auto args = std::make_shared<CompareArgs>();
    CLI::App* cmd =
        root.add_subcommand("compare", "Render one view per texture and lay them out, labelled");
    cmd->add_option("scene", args->scene, "Scene file")->required();
    cmd->add_option("-o,--output", args->output, "Montage image (.png)")->required();
    cmd->add_option("--textures", args->textures,
                    "Comma list of opaque, " + texture_type_names() +
                        " (default none,opaque,strokes,random_strokes)");
    cmd->add_option("--surface", args->surface,
                    "Index of the surface to texture (default: the first transparent one)");
    cmd->add_option("--columns", args->columns, "Images per row");
    cmd->add_option("--set", args->sets, "Override a scene key: key.path=value (repeatable)");
    cmd->add_option("--with", args->with,
                    "Other scenes (e.g. a second plan) side by side with SCENE, through SCENE's "
                    "camera, each as it is (no texture panels)");
    cmd->add_option("--report", args->report,
                    "JSON with the report of each render (and, with --dvh, the DVHs' statistics)");
    cmd->add_flag("--dvh", args->dvh,
                  "With --with: a last panel overlays every plan's dose-volume histogram (the "
                  "first plan solid, the second dashed, the third dotted)");
    cmd->add_option("--rois", args->rois, "With --dvh: the ROIs to plot (names or globs, any case)")
        ->delimiter(',');
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_compare(*args); });
}

}  // namespace isoink
