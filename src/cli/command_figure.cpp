// `isoink figure DIR`: the standard figure of a plan from its export folder. The folder's files
// are told apart by their headers and chosen by following their references
// (dicom/dicom_catalog.h); the figure is an ordinary scene — isodose levels of the
// prescription, the structures in their colours, a CT plane through the isocentre, legend,
// orientation and scale — which `--write-scene` saves for `isoink render`.
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "figure/figure_scene.h"
#include "pipeline/plan_dvh.h"
#include "scene/scene.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace isoink {
namespace {

namespace fs = std::filesystem;

struct FigureArgs {
    FigureOptions figure;
    std::string output = "figure.png", write_scene, report;
    bool dvh = false;
    CommonFlags common;
};

void run_figure(const FigureArgs& a) {
    // Every output checked before the folder is read; the scene, image and report appear
    // together or not at all.
    prepare_output(a.output, "image", image_formats());
    if (!a.write_scene.empty()) prepare_output(a.write_scene, "scene", {".json"});
    if (!a.report.empty()) prepare_output(a.report, "report");
    OutputGroup outputs;
    FigureOptions o = a.figure;
    o.output = a.output;
    // Paths relative to the scene file when it is written, else absolute.
    if (!a.write_scene.empty()) o.scene_dir = fs::absolute(a.write_scene).parent_path().string();
    FigureScene figure = figure_scene(o);
    json& doc = figure.doc;
    const std::vector<std::string>& choices = figure.choices;
    if (!a.write_scene.empty()) {
        AtomicOutput out(a.write_scene);
        std::ofstream f(out.temp_path());
        // How the files were chosen, as comments (scenes allow them).
        f << "// isoink figure " << o.folder << "\n";
        for (const std::string& c : choices) f << "// " << c << "\n";
        f << doc.dump(2) << "\n";
        f.close();
        if (!f) throw InputError(a.write_scene + ": cannot write the scene");
        out.commit();
    }
    if (!a.common.quiet)
        for (const std::string& c : choices) std::fprintf(stderr, "isoink: %s\n", c.c_str());
    for (const std::string& w : figure.warnings)
        std::fprintf(stderr, "isoink: warning: %s\n", w.c_str());
    if (a.dvh) {
        // The view and its DVH on one page (the written scene is the view's alone).
        const Scene scene = parse_scene(doc, "figure " + o.folder, o.scene_dir);
        const ThreadLimit threads(a.common.threads);
        Report report;
        for (const std::string& c : choices) report.extra()["figure"]["choices"].push_back(c);
        PipelineOptions options;
        const std::string ext = file_extension(a.output);
        options.overlays_on_film = ext != ".svg" && ext != ".pdf";
        write_figure_with_dvh(scene, fs::absolute(a.output).string(), report, options);
        if (!a.report.empty()) report.write(a.report);
        outputs.commit();
        return;
    }
    RenderRequest request;
    request.output = fs::absolute(a.output).string();
    request.report = a.report;
    request.threads = a.common.threads;
    request.quiet = a.common.quiet;
    request.extra["figure"] = {
        {"folder", o.folder}, {"choices", choices}, {"warnings", figure.warnings}};
    render_document(doc, "figure " + o.folder, o.scene_dir, request);
    outputs.commit();
}

}  // namespace

void add_figure_command(CLI::App& root) {
    auto args = std::make_shared<FigureArgs>();
    CLI::App* cmd =
        root.add_subcommand("figure",
                            "The standard figure of a plan from its export folder (RT Dose, Plan, "
                            "Structure Set, CT)");
    cmd->add_option("folder", args->figure.folder,
                    "The plan's export folder (searched recursively)")
        ->required();
    cmd->add_option("-o,--output", args->output,
                    "Output: .png, .exr, .tif, or .svg/.pdf (vector text over the image)");
    CLI::Option* view =
        cmd->add_option("--view", args->figure.view,
                        "anterior, posterior, left, right, superior, inferior or oblique")
            ->check(CLI::IsMember(
                {"anterior", "posterior", "left", "right", "superior", "inferior", "oblique"}));
    cmd->add_option("--views", args->figure.views,
                    "A sheet of views on one page, e.g. anterior,left,superior,oblique: one "
                    "legend, a marker per panel, one scale (page 1800×1350 unless given)")
        ->delimiter(',')
        ->check(CLI::IsMember(
            {"anterior", "posterior", "left", "right", "superior", "inferior", "oblique"}))
        ->excludes(view);
    cmd->add_option("--plane", args->figure.plane,
                    "CT plane: auto (the one facing the view), axial, coronal, sagittal, none")
        ->check(CLI::IsMember({"auto", "axial", "coronal", "sagittal", "none"}));
    cmd->add_option("--levels", args->figure.levels,
                    "Isodose levels in % (default 107,100,95,90,80,50)")
        ->delimiter(',');
    cmd->add_option("--stroke-level", args->figure.stroke_level,
                    "The level (in %) drawn with principal-direction strokes, the others by "
                    "their outlines (default 100; 0: every level a plain shell)")
        ->check(CLI::Range(0.0, 1000.0));
    cmd->add_option("--prescription-gy", args->figure.prescription_gy,
                    "The prescription, when the folder's RT Plan states none (or there is none)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--dose", args->figure.dose,
                    "The dose to draw, when the folder holds none or several");
    CLI::Option* width =
        cmd->add_option("--width", args->figure.width, "Pixels")->check(CLI::Range(16, 32768));
    CLI::Option* height =
        cmd->add_option("--height", args->figure.height, "Pixels")->check(CLI::Range(16, 32768));
    cmd->add_option("--samples", args->figure.samples, "Rays per pixel")
        ->check(CLI::Range(1, 4096));
    cmd->add_flag("--dvh", args->dvh,
                  "The dose–volume histogram beside the view, on one page (as isoink dvh computes "
                  "it)")
        ->excludes("--views");
    cmd->add_option("--write-scene", args->write_scene,
                    "Also write the scene used, to edit and render again with isoink render");
    cmd->add_option("--report", args->report, "Write a JSON report (with the files chosen)");
    add_common_flags(cmd, args->common);
    cmd->callback([args, width, height] {
        // A sheet's page is larger than one view's unless its size is given.
        if (!args->figure.views.empty()) {
            if (!width->count()) args->figure.width = 1800;
            if (!height->count()) args->figure.height = 1350;
        }
        run_figure(*args);
    });
}

}  // namespace isoink
