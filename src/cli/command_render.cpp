// `isoink render`: a scene file (or the flag-only quick look) to an image and a JSON report.
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "io/image_writer.h"
#include "io/line_drawing.h"
#include "pipeline/render_pipeline.h"
#include "pipeline/scene_volumes.h"
#include "pipeline/view_sheet.h"
#include "scene/scene_overrides.h"

#include <tbb/info.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace isoink {
namespace {

struct RenderArgs {
    std::string scene, output, report, volume;
    std::vector<double> isovalues;
    std::vector<std::string> sets;
    std::string frames;
    CommonFlags common;
};

// The flag-only form as a scene: the highest isovalue opaque (the innermost surface of a blob
// or the bone of a CT), lower ones transparent around it.
json quick_look_scene(const RenderArgs& a) {
    std::vector<double> isos = a.isovalues;
    std::sort(isos.begin(), isos.end());
    static const double palette[][3] = {
        {0.55, 0.7, 1.0}, {1.0, 0.8, 0.55}, {0.6, 0.9, 0.6}, {0.9, 0.6, 0.9}};
    static const double inner_color[3] = {0.92, 0.9, 0.85};
    json surfaces = json::array();
    for (std::size_t i = 0; i < isos.size(); ++i) {
        const bool inner = i + 1 == isos.size();
        const double* c = inner ? inner_color : palette[i % 4];
        surfaces.push_back({{"volume", "volume"},
                            {"isovalue", isos[i]},
                            {"color", {c[0], c[1], c[2]}},
                            {"opacity", inner ? 1.0 : 0.35}});
    }
    const json volume = volume_entry_for_path(a.volume, "a quick look");
    return {{"volumes", {{"volume", volume}}},
            {"surfaces", surfaces},
            {"image", {{"width", 800}, {"height", 800}, {"samples", 4}}}};
}

void write_products(const RenderProducts& products, const Scene& scene, const std::string& output,
                    Report& report) {
    report.begin_stage("write");
    if (file_extension(output) == ".svg" || file_extension(output) == ".pdf")
        write_vector_lines(products.lines, scene.lines.style, products.camera, output,
                           scene.image.vector_raster ? &products.film : nullptr,
                           products.annotations ? &*products.annotations : nullptr);
    else
        write_image(products.film, output);
    report.end_stage()["output"] = output;
}

// "A:B" (inclusive) or "A" within [0, frames).
std::pair<int, int> frame_range(const std::string& text, int frames) {
    if (text.empty()) return {0, frames - 1};
    int a = 0, b = 0;
    char colon = 0, extra = 0;
    const int n = std::sscanf(text.c_str(), "%d%c%d%c", &a, &colon, &b, &extra);
    if (n == 1)
        b = a;
    else if (n != 3 || colon != ':')
        throw UsageError("render: --frames " + text + ": expected A:B (inclusive) or A");
    if (a < 0 || b < a || b >= frames)
        throw UsageError("render: --frames " + text + ": expected 0 ≤ A ≤ B < " +
                         std::to_string(frames) + " (the scene's frames)");
    return {a, b};
}

// Every frame of an animation from volumes loaded once, line seeds carried frame to frame; the
// report lists each frame with its stages and line counts.
void render_animation(const Scene& scene, const RenderRequest& a, PipelineOptions options,
                      Report& report) {
    const auto [first, last] = frame_range(a.frames, scene.animation.frames);
    const bool bar = options.progress;
    options.progress = false;
    const LoadedVolumes loaded = load_volumes(scene, report);
    LineSeeds seeds;
    TextureCache cache;
    StrokeCarry strokes;
    strokes.carry = scene.animation.carry_strokes;
    options.strokes = &strokes;
    // Carried centres depend on every earlier frame: a part starting after frame 0 builds the
    // textures of the frames before it first (no lines, no raycast), so its frames are the
    // whole animation's.
    if (strokes.carry && first > 0) {
        PipelineOptions replay = options;
        replay.textures_only = true;
        replay.seeds = nullptr;
        replay.line_stats = nullptr;
        const auto t0 = std::chrono::steady_clock::now();
        for (int f = 0; f < first; ++f) {
            Report scratch;
            const FramePlan plan = plan_frame(scene, loaded.facts, f, options.lines_only);
            cache.keep_only(render_frame(scene, loaded, plan, scratch, replay, &cache).plan);
        }
        report.extra()["strokes_replayed"] = {
            {"frames", first},
            {"seconds",
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
    }
    json frames = json::array();
    for (int f = first; f <= last; ++f) {
        if (bar) {
            std::fprintf(stderr, "\rframe %d of %d (%d … %d)", f - first + 1, last - first + 1,
                         first, last);
            std::fflush(stderr);
        }
        const FramePlan plan = plan_frame(scene, loaded.facts, f, options.lines_only);
        const std::string output = frame_output(scene.output, f);
        Report fr;
        LineFrameStats stats;
        options.seeds = &seeds;
        options.line_stats = &stats;
        const RenderProducts products = render_frame(scene, loaded, plan, fr, options, &cache);
        // Products no later frame can reuse are dropped (the cache holds one frame's).
        cache.keep_only(products.plan);
        write_products(products, scene, output, fr);
        if (f == first) report.settings() = fr.settings();
        json j = {{"index", f}, {"output", output}, {"stages", fr.to_json()["stages"]}};
        bool textured = false;
        for (const auto& c : strokes.frame) textured |= c.has_value();
        if (textured) j["strokes"] = strokes.frame_json();
        if (!plan.line_surfaces.empty()) {
            j["segments"] = stats.segments;
            j["lines_seconds"] = stats.lines_seconds;
            if (stats.reference) {
                j["reference_segments"] = stats.reference_segments;
                j["recall"] = stats.agreement.recall();
                j["reference_seconds"] = stats.reference_seconds;
            }
        }
        frames.push_back(j);
    }
    if (bar) std::fprintf(stderr, "\r%60s\r", "");
    report.extra()["animation"] = {
        {"frames", scene.animation.frames}, {"first", first}, {"last", last}};
    report.extra()["frames"] = frames;
    if (!a.report.empty()) report.write(a.report);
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
            throw UsageError(
                "render: expected SCENE.json, or --volume FILE with at least one --iso VALUE");
        doc = quick_look_scene(a);
    }
    for (const std::string& s : a.sets) apply_override(doc, s);
    RenderRequest request;
    request.output = a.output;
    request.report = a.report;
    request.frames = a.frames;
    request.threads = a.common.threads;
    request.quiet = a.common.quiet;
    render_document(doc, context, base_dir, request);
}

}  // namespace

void render_document(const json& doc, const std::string& context, const std::string& base_dir,
                     const RenderRequest& a) {
    render_parsed(parse_scene(doc, context, base_dir), context, a);
}

void render_parsed(Scene scene, const std::string& context, const RenderRequest& a) {
    const std::string output = a.output.empty() ? scene.output : a.output;
    if (output.empty())
        throw UsageError("render: no output image: give -o FILE or \"output\" in the scene");
    // Every output checked, and its folder made, before anything loads.
    prepare_output(scene.animation.frames > 0 ? frame_output(output, 0) : output, "image",
                   image_formats());
    if (!a.report.empty()) prepare_output(a.report, "report");

    const ThreadLimit threads(a.threads);
    Report report;
    PipelineOptions options;
    options.progress = !a.quiet && isatty(STDERR_FILENO);
    options.cancel = a.cancel;
    const std::string ext = file_extension(output);
    const bool vector = ext == ".svg" || ext == ".pdf";
    // A vector page holds lines and annotations; the raycast image only when asked.
    options.lines_only = vector && !scene.image.vector_raster;
    // A vector page draws the lines and annotations over its image, not also into it.
    options.overlays_on_film = !vector;
    if (options.lines_only && !scene.lines.enabled && !scene.annotations.any())
        throw InputError(context + ": an " + ext +
                         " output holds the lines and annotations, and the scene has neither "
                         "(\"image.vector_raster\": true embeds the rendered image)");
    report.extra()["threads"] = a.threads > 0 ? a.threads : tbb::info::default_concurrency();
    for (auto it = a.extra.begin(); it != a.extra.end(); ++it) report.extra()[it.key()] = *it;
    if (scene.animation.frames > 0) {
        if (!a.output.empty() && frame_output(a.output, 0) == a.output)
            throw UsageError("render: -o " + a.output +
                             ": an animation needs the frame number's place, e.g. frame_%04d.png");
        scene.output = output;
        render_animation(scene, a, options, report);
        return;
    }
    if (!a.frames.empty()) throw UsageError("render: --frames needs a scene with \"animation\"");
    if (!scene.sheet.views.empty()) {
        OutputGroup outputs;
        const SheetProducts sheet = render_sheet(scene, report, options);
        report.begin_stage("write");
        write_sheet(sheet, scene.lines.style, output);
        report.end_stage()["output"] = output;
        if (!a.report.empty()) report.write(a.report);
        outputs.commit();
        return;
    }
    // The image and the report are moved into place together, after both are written: a run
    // that fails leaves neither.
    OutputGroup outputs;
    const RenderProducts products = render_products(scene, report, options, a.shared);
    write_products(products, scene, output, report);
    if (!a.report.empty()) report.write(a.report);
    outputs.commit();
}

const std::vector<std::string>& image_formats() {
    static const std::vector<std::string> formats = {".png",  ".exr", ".tif",
                                                     ".tiff", ".svg", ".pdf"};
    return formats;
}

void add_render_command(CLI::App& root) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* cmd =
        root.add_subcommand("render", "Render a scene (or a quick look at a volume) to an image");
    cmd->add_option("scene", args->scene, "Scene file (JSON; see docs/scene.md)");
    cmd->add_option("-o,--output", args->output,
                    "Output image: .png (sRGB), .exr (float RGBA + Z + id), .tif");
    cmd->add_option("--set", args->sets, "Override a scene key: key.path=value (repeatable)");
    cmd->add_option("--report", args->report,
                    "Write a JSON report of stages, counters and settings");
    cmd->add_option("--frames", args->frames,
                    "Animation: render frames A:B only (inclusive, from 0)");
    cmd->add_option("--volume", args->volume, "Quick look: the volume file to render");
    cmd->add_option("--iso", args->isovalues, "Quick look: an isovalue (repeatable)");
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_render(*args); });
}

}  // namespace isoink
