// `isoink render`: a scene file (or the flag-only quick look) to an image and a JSON report.
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "app/render_pipeline.h"
#include "app/scene_overrides.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "io/line_drawing.h"
#include "io/image_writer.h"

namespace isoink {
namespace {

struct RenderArgs {
    std::string scene, output, report, volume;
    std::vector<double> isovalues;
    std::vector<std::string> sets;
    int threads = 0;
    bool quiet = false;
};

// The flag-only form as a scene: the highest isovalue opaque (the innermost surface of a blob
// or the bone of a CT), lower ones transparent around it.
json quick_look_scene(const RenderArgs& a) {
    std::vector<double> isos = a.isovalues;
    std::sort(isos.begin(), isos.end());
    static const double palette[][3] = {{0.55, 0.7, 1.0}, {1.0, 0.8, 0.55}, {0.6, 0.9, 0.6}, {0.9, 0.6, 0.9}};
    static const double inner_color[3] = {0.92, 0.9, 0.85};
    json surfaces = json::array();
    for (std::size_t i = 0; i < isos.size(); ++i) {
        const bool inner = i + 1 == isos.size();
        const double* c = inner ? inner_color : palette[i % 4];
        surfaces.push_back({{"volume", "volume"}, {"isovalue", isos[i]},
                            {"color", {c[0], c[1], c[2]}}, {"opacity", inner ? 1.0 : 0.35}});
    }
    return {{"volumes", {{"volume", {{"file", a.volume}}}}},
            {"surfaces", surfaces},
            {"image", {{"width", 800}, {"height", 800}, {"samples", 4}}}};
}

void run_render(const RenderArgs& a) {
    json doc;
    std::string context = "command line", base_dir;
    if (!a.scene.empty()) {
        if (!a.volume.empty() || !a.isovalues.empty())
            throw UsageError("render: give a scene file or --volume/--iso, not both");
        doc = read_scene_json(a.scene);
        context = a.scene;
        base_dir = std::filesystem::path(a.scene).parent_path().string();
    } else {
        if (a.volume.empty() || a.isovalues.empty())
            throw UsageError("render: expected SCENE.json, or --volume FILE with at least one --iso VALUE");
        doc = quick_look_scene(a);
    }
    for (const std::string& s : a.sets) apply_override(doc, s);
    Scene scene = parse_scene(doc, context, base_dir);
    const std::string output = a.output.empty() ? scene.output : a.output;
    if (output.empty()) throw UsageError("render: no output image: give -o FILE or \"output\" in the scene");

    std::unique_ptr<tbb::global_control> threads;
    if (a.threads > 0)
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, a.threads);
    Report report;
    PipelineOptions options;
    options.progress = !a.quiet && isatty(STDERR_FILENO);
    const std::string ext = file_extension(output);
    options.lines_only = ext == ".svg" || ext == ".pdf";
    if (options.lines_only && !scene.lines.enabled)
        throw InputError(context + ": an " + ext + " output holds the lines alone, and the scene has no \"lines\"");
    const RenderProducts products = render_products(scene, report, options);
    report.begin_stage("write");
    if (options.lines_only) write_vector_lines(products.lines, scene.lines.style, products.camera, output);
    else write_image(products.film, output);
    report.end_stage()["output"] = output;
    report.extra()["threads"] = a.threads > 0 ? a.threads : tbb::info::default_concurrency();
    if (!a.report.empty()) report.write(a.report);
}

}  // namespace

void add_render_command(CLI::App& root) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* cmd = root.add_subcommand("render", "Render a scene (or a quick look at a volume) to an image");
    cmd->add_option("scene", args->scene, "Scene file (JSON; see docs/scene.md)");
    cmd->add_option("-o,--output", args->output, "Output image: .png (sRGB), .exr (float RGBA + Z + id), .tif");
    cmd->add_option("--set", args->sets, "Override a scene key: key.path=value (repeatable)");
    cmd->add_option("--threads", args->threads, "Worker threads (default: all cores); the image is the same")
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--report", args->report, "Write a JSON report of stages, counters and settings");
    cmd->add_option("--volume", args->volume, "Quick look: the volume file to render");
    cmd->add_option("--iso", args->isovalues, "Quick look: an isovalue (repeatable)");
    cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
    cmd->callback([args] { run_render(*args); });
}

}  // namespace isoink
