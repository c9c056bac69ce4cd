// `isoink study SCENE.json --knob NAME=V1,V2,...`: renders the scene at each setting of one
// approximation knob, times it (median of --repeat runs), measures its image error against a
// reference setting, and writes DIR/study.csv, DIR/study.md and DIR/study.png (error against
// time, log–log, the Pareto front marked).
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "io/plot.h"
#include "metrics/curvature_error.h"
#include "metrics/image_error.h"
#include "metrics/line_agreement.h"
#include "metrics/line_drawing_metrics.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene_overrides.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

namespace isoink {
namespace {

struct StudyArgs {
    std::string scene, output, knob, reference;
    std::vector<std::string> sets;
    int repeat = 3;
    CommonFlags common;
};

// The scene keys a knob sets. Aliases: samples, step_mm (the marcher's step; the reference is the
// exact method unless given), method, kernel (every texture's curvature kernel, NAME or
// NAME+prefilter), spacing (every texture's spacing_px), visibility_stride; anything else is a
// scene key path.
std::vector<std::string> assignments(const json& doc, const std::string& knob,
                                     const std::string& value) {
    if (knob == "samples") return {"image.samples=" + value};
    if (knob == "step_mm") return {"render.method=march", "render.step_mm=" + value};
    if (knob == "method") return {"render.method=" + value};
    if (knob == "visibility_stride") return {"lines.visibility_stride=" + value};
    // Every textured surface's texture keys.
    auto textures = [&](const std::vector<std::string>& keys_values) {
        std::vector<std::string> out;
        const json& s = doc.at("surfaces");
        for (std::size_t i = 0; i < s.size(); ++i)
            if (s[i].contains("texture"))
                for (const std::string& kv : keys_values)
                    out.push_back("surfaces[" + std::to_string(i) + "].texture." + kv);
        if (out.empty())
            throw UsageError("study: --knob " + knob +
                             ": no surface of the scene has a texture to set it on");
        return out;
    };
    if (knob == "kernel") {
        // NAME or NAME+prefilter: the kernel and whether its samples are prefiltered.
        const std::string suffix = "+prefilter";
        const bool pre = value.size() > suffix.size() &&
                         value.compare(value.size() - suffix.size(), suffix.size(), suffix) == 0;
        const std::string kernel = pre ? value.substr(0, value.size() - suffix.size()) : value;
        return textures({"kernel=" + kernel, std::string("prefilter=") + (pre ? "true" : "false")});
    }
    if (knob == "spacing") return textures({"spacing_mm=null", "spacing_px=" + value});
    if (knob == "seeding") return {"lines.seeding=" + value};
    if (knob == "probes") return {"lines.seeding=seeded", "lines.probes=" + value};
    return {knob + "=" + value};
}

struct Row {
    std::string value;
    double seconds;
    ImageError image;
    CurvatureError curvature;
    LineAgreement lines;
    DrawingMetrics drawing;  // ink and short pieces of the setting's own drawing
    Coherence coherence;     // under a 1° turn, with lines.coherence
};

Row measure(std::string value, double seconds, const RenderProducts& p,
            const RenderProducts& reference, const LineStyle& style, const Coherence& c) {
    return Row{std::move(value),
               seconds,
               image_error(p.film, reference.film),
               curvature_error(p.curvature, reference.curvature),
               compare_lines(p.lines, reference.lines),
               drawing_metrics(p.lines, style, p.camera),
               c};
}

void run_study(const StudyArgs& a) {
    const ThreadLimit limit(a.common.threads);
    const auto eq = a.knob.find('=');
    if (eq == std::string::npos || eq == 0)
        throw UsageError("study: --knob: expected NAME=V1,V2,...");
    const std::string name = a.knob.substr(0, eq);
    std::vector<std::string> values;
    {
        std::stringstream s(a.knob.substr(eq + 1));
        std::string v;
        while (std::getline(s, v, ','))
            if (!v.empty()) values.push_back(v);
    }
    if (values.empty()) throw UsageError("study: --knob " + name + ": no values");
    json base = read_scene_json(a.scene);
    for (const std::string& s : a.sets) apply_override(base, s);
    const std::string dir = std::filesystem::path(a.scene).parent_path().string();
    auto scene_for = [&](const std::vector<std::string>& sets) {
        json doc = base;
        for (const std::string& s : sets) apply_override(doc, s);
        return parse_scene(doc, a.scene, dir);
    };
    // The reference: --reference NAME=V, else exact intersection for step_mm, else the last value.
    std::vector<std::string> ref_sets;
    std::string ref_label;
    if (!a.reference.empty()) {
        const auto r = a.reference.find('=');
        if (r == std::string::npos) throw UsageError("study: --reference: expected NAME=V");
        ref_sets = assignments(base, a.reference.substr(0, r), a.reference.substr(r + 1));
        ref_label = a.reference;
    } else if (name == "step_mm") {
        ref_sets = {"render.method=exact"};
        ref_label = "method=exact";
    } else if (name == "seeding" || name == "probes") {
        ref_sets = {"lines.seeding=brute_force"};
        ref_label = "seeding=brute_force";
    } else if (name == "visibility_stride") {
        ref_sets = {"lines.visibility_stride=1"};
        ref_label = "visibility_stride=1";
    } else {
        ref_sets = assignments(base, name, values.back());
        ref_label = name + "=" + values.back();
    }
    // Each setting (the reference last) rendered --repeat times; the time is every stage but
    // loading the volumes, the part the knob can change.
    LineFrameStats line_stats;  // the last render's (coherence, with lines.coherence)
    auto timed = [&](const Scene& scene, std::vector<double>& times) {
        std::optional<RenderProducts> products;
        for (int r = 0; r < std::max(1, a.repeat); ++r) {
            Report report;
            PipelineOptions options;
            options.line_stats = &line_stats;
            products.emplace(render_products(scene, report, options));
            double s = 0.0;
            const json j = report.to_json();
            for (const auto& st : j["stages"])
                if (st["name"] != "load" && st["name"] != "line_coherence")
                    s += st["seconds"].get<double>();
            times.push_back(s);
        }
        std::sort(times.begin(), times.end());
        return std::move(*products);
    };
    std::vector<double> ref_times;
    const Scene ref_scene = scene_for(ref_sets);
    const bool has_lines = ref_scene.lines.enabled;
    const bool has_coherence = has_lines && ref_scene.lines.coherence;
    const RenderProducts reference = timed(ref_scene, ref_times);
    const Coherence reference_coherence = line_stats.coherence;
    std::vector<Row> rows;
    for (const std::string& v : values) {
        std::vector<double> times;
        const Scene scene = scene_for(assignments(base, name, v));
        const RenderProducts p = timed(scene, times);
        const Row row = measure(v, times[times.size() / 2], p, reference, scene.lines.style,
                                line_stats.coherence);
        rows.push_back(row);
        std::fprintf(stderr, "study: %s=%s  %.3f s  rmse %.3g  max %.3g\n", name.c_str(), v.c_str(),
                     row.seconds, row.image.rmse, row.image.max);
    }
    rows.push_back(measure("reference (" + ref_label + ")", ref_times[ref_times.size() / 2],
                           reference, reference, ref_scene.lines.style, reference_coherence));
    bool curv = false;
    for (const auto& c : reference.curvature) curv |= !c.empty();
    std::filesystem::create_directories(a.output);
    std::ostringstream csv, md;
    csv.precision(6);
    md.precision(4);
    csv << name << ",seconds,rmse,max_error"
        << (curv ? ",k1_rel_error,k2_rel_error,e1_angle_deg" : "")
        << (has_lines ? ",recall,precision,mislabelled,ink,short_share" : "")
        << (has_coherence ? ",coherence,chance" : "") << "\n";
    md << "# Study of `" << name << "` on " << a.scene << "\n\nReference: " << ref_label
       << ". Seconds: median of " << std::max(1, a.repeat)
       << " renders, every stage but loading the volumes. The reference is the last row. Error: "
          "linear RGB against the reference image"
       << (curv ? "; curvature at the stroke centres against the reference's (mean relative error "
                  "of k1, k2; mean angle of e1; — where the centres differ from the reference's)"
                : "")
       << (has_lines ? "; line vertices against the reference's (recall, precision, share of "
                       "matched vertices whose visibility differs); ink (the share of the image "
                       "the drawn lines cover) and short (the share of drawn length in runs "
                       "under 10 px) of each setting's own drawing"
                     : "")
       << (has_coherence ? "; coherence: the share of drawn vertices within half a voxel of the "
                           "drawing turned 1°, and its chance level"
                         : "")
       << ".\n\n| " << name << " | seconds | RMSE | max error |"
       << (curv ? " k1 rel. | k2 rel. | e1 ° |" : "")
       << (has_lines ? " recall | precision | mislabelled | ink | short |" : "")
       << (has_coherence ? " coherence | chance |" : "") << " Pareto |\n|---|---|---|---|"
       << (curv ? "---|---|---|" : "") << (has_lines ? "---|---|---|---|---|" : "")
       << (has_coherence ? "---|---|" : "") << "---|\n";
    std::vector<PlotPoint> points;
    for (const Row& r : rows)
        points.push_back(PlotPoint{r.seconds, r.image.rmse, name + "=" + r.value});
    const std::vector<std::size_t> front = pareto_front(points);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        csv << r.value << "," << r.seconds << "," << r.image.rmse << "," << r.image.max;
        md << "| " << r.value << " | " << r.seconds << " | " << r.image.rmse << " | " << r.image.max
           << " | ";
        if (curv && r.curvature.compared == 0) {
            // Other centres than the reference's (a spacing): no point to compare at.
            csv << ",,,";
            md << "— | — | — | ";
        } else if (curv) {
            csv << "," << r.curvature.k1 << "," << r.curvature.k2 << "," << r.curvature.e1_deg;
            md << r.curvature.k1 << " | " << r.curvature.k2 << " | " << r.curvature.e1_deg << " | ";
        }
        if (has_lines) {
            const LineAgreement& l = r.lines;
            csv << "," << l.recall() << "," << l.precision() << "," << l.mislabelled_share() << ","
                << r.drawing.ink << "," << r.drawing.short_share;
            md << l.recall() << " | " << l.precision() << " | " << l.mislabelled_share() << " | "
               << r.drawing.ink << " | " << r.drawing.short_share << " | ";
        }
        if (has_coherence) {
            csv << "," << r.coherence.share << "," << r.coherence.chance;
            md << r.coherence.share << " | " << r.coherence.chance << " | ";
        }
        csv << "\n";
        md << (std::find(front.begin(), front.end(), i) != front.end() ? "yes" : "") << " |\n";
    }
    write_text_file(a.output + "/study.csv", csv.str());
    write_text_file(a.output + "/study.md", md.str());
    write_pareto_plot(points, "seconds (median)", "RMSE against the reference",
                      "isoink study: " + name, a.output + "/study.png");
}

}  // namespace

void add_study_command(CLI::App& root) {
    auto args = std::make_shared<StudyArgs>();
    CLI::App* cmd =
        root.add_subcommand("study", "Error against run time for one approximation knob");
    cmd->add_option("scene", args->scene, "Scene file")->required();
    cmd->add_option("--knob", args->knob,
                    "NAME=V1,V2,...: samples, step_mm, method, kernel (NAME or NAME+prefilter), "
                    "spacing (pixels), seeding, probes, visibility_stride, or a scene key path")
        ->required();
    cmd->add_option("--reference", args->reference,
                    "NAME=V of the reference (default: exact for step_mm, else the last value)");
    cmd->add_option("--repeat", args->repeat, "Timed renders per setting (median)")
        ->check(CLI::Range(1, 100));
    cmd->add_option("--set", args->sets, "Override a scene key: key.path=value (repeatable)");
    cmd->add_option("-o,--output", args->output, "Folder for study.csv, study.md, study.png")
        ->required();
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_study(*args); });
}

}  // namespace isoink
