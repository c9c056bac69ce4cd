// `isoink dvh PLAN_DIR | SCENE`: the cumulative dose–volume histogram of every structure (or
// those --rois names) against the plan's dose, with the statistics a plan review reads
// (pipeline/plan_dvh.h): a table on stdout, and as asked a JSON, a CSV of the curves and a plot.
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "figure/figure_scene.h"
#include "io/dvh_plot.h"
#include "pipeline/plan_dvh.h"
#include "pipeline/scene_volumes.h"
#include "scene/scene.h"
#include "scene/scene_overrides.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace isoink {
namespace {

namespace fs = std::filesystem;

struct DvhArgs {
    std::string target, plot, csv, json_out, dose;
    std::vector<std::string> rois, sets;
    double prescription_gy = 0.0, spacing_mm = 0.0;
    CommonFlags common;
};

// The scene the histograms read: a plan folder's (figure/figure_scene.h, dvh_scene) or the
// scene file's, with what a DVH does not draw left out.
json dvh_scene_doc(const DvhArgs& a, std::string& context, std::string& base_dir,
                   std::vector<std::string>& notes) {
    json doc;
    if (fs::is_directory(a.target)) {
        FigureOptions o;
        o.folder = a.target;
        o.dose = a.dose;
        o.prescription_gy = a.prescription_gy;
        FigureScene f = dvh_scene(o, a.rois, a.spacing_mm);
        doc = std::move(f.doc);
        notes = f.choices;
        notes.insert(notes.end(), f.warnings.begin(), f.warnings.end());
        context = "dvh " + a.target;
    } else {
        if (!a.dose.empty() || a.prescription_gy > 0.0)
            throw UsageError(
                "dvh: --dose and --prescription-gy are for a plan folder; a scene "
                "names its dose and prescription");
        doc = read_scene_json(a.target);
        context = a.target;
        base_dir = fs::path(a.target).parent_path().string();
        strip_for_dvh(doc, a.rois, a.spacing_mm);
    }
    for (const std::string& s : a.sets) apply_override(doc, s);
    return doc;
}

void print_table(const std::vector<PlanDvh>& plans) {
    for (const PlanDvh& p : plans) {
        if (p.prescription_gy > 0.0)
            std::printf("%s: dose '%s', prescription %g Gy\n", p.label.c_str(), p.dose.c_str(),
                        p.prescription_gy);
        else
            std::printf("%s: dose '%s', no prescription (Gy only)\n", p.label.c_str(),
                        p.dose.c_str());
        std::printf("%-20s %9s %7s %7s %7s %7s %7s %7s %7s %6s %6s %6s\n", "ROI", "cm³", "min",
                    "mean", "max", "D98", "D95", "D50", "D2", "V95%", "V100%", "cov%");
        for (const RoiDvh& r : p.rois) {
            const DvhStats& s = r.stats;
            const auto pct = [](const std::optional<double>& v) {
                char t[16];
                if (v)
                    std::snprintf(t, sizeof t, "%6.1f", *v);
                else
                    std::snprintf(t, sizeof t, "%6s", "-");
                return std::string(t);
            };
            std::printf("%-20.20s %9.2f %7.2f %7.2f %7.2f %7.2f %7.2f %7.2f %7.2f %s %s %6.1f\n",
                        r.name.c_str(), s.volume_cc, s.min_gy, s.mean_gy, s.max_gy, s.d98_gy,
                        s.d95_gy, s.d50_gy, s.d2_gy, pct(s.v95_pct).c_str(),
                        pct(s.v100_pct).c_str(), s.coverage_pct);
            if (r.paddick_ci)
                std::printf("%-20s Paddick CI %.3f, homogeneity (D2 − D98)/D50 %.3f\n", "",
                            *r.paddick_ci, r.homogeneity.value_or(0.0));
        }
    }
}

void run_dvh(const DvhArgs& a) {
    if (!a.plot.empty()) prepare_output(a.plot, "plot", {".png", ".svg", ".pdf"});
    if (!a.csv.empty()) prepare_output(a.csv, "CSV", {".csv"});
    if (!a.json_out.empty()) prepare_output(a.json_out, "JSON", {".json"});
    const ThreadLimit threads(a.common.threads);
    std::string context, base_dir;
    std::vector<std::string> notes;
    const json doc = dvh_scene_doc(a, context, base_dir, notes);
    if (!a.common.quiet)
        for (const std::string& n : notes) std::fprintf(stderr, "isoink: %s\n", n.c_str());
    const Scene scene = parse_scene(doc, context, base_dir);
    const auto start = std::chrono::steady_clock::now();
    Report report;
    for (const std::string& w : scene.warnings) report.warn(w);  // e.g. ROIs without contours
    const LoadedVolumes loaded = load_volumes(scene, report);
    const double load_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::vector<PlanDvh> plans = scene_dvhs(scene, loaded, a.rois, report);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    OutputGroup outputs;
    if (!a.json_out.empty()) {
        json j = dvh_json(plans);
        j["seconds"] = seconds;
        j["load_seconds"] = load_seconds;  // the dose and the ROIs' fields
        j["stages"] = report.to_json()["stages"];
        j["warnings"] = report.to_json().value("warnings", json::array());
        write_text_file(a.json_out, j.dump(2) + "\n");
    }
    if (!a.csv.empty()) write_text_file(a.csv, dvh_csv(plans));
    if (!a.plot.empty()) write_dvh_plot(dvh_plot(plans, 1000, 640), a.plot);
    outputs.commit();
    if (a.json_out.empty() && a.csv.empty() && a.plot.empty())
        print_table(plans);
    else if (!a.common.quiet)
        print_table(plans);
    if (!a.common.quiet) std::fprintf(stderr, "isoink: %.2f s (load and histograms)\n", seconds);
}

}  // namespace

void add_dvh_command(CLI::App& root) {
    auto args = std::make_shared<DvhArgs>();
    CLI::App* cmd = root.add_subcommand(
        "dvh", "Dose–volume histograms and plan statistics of a plan folder's or scene's ROIs");
    cmd->add_option("target", args->target, "A plan's export folder, or a scene file")->required();
    cmd->add_option("--rois", args->rois, "ROIs by name or glob, any case (default: all)")
        ->delimiter(',');
    cmd->add_option("-o,--output", args->plot, "The plot: .png, .svg or .pdf");
    cmd->add_option("--csv", args->csv, "The cumulative curves as CSV");
    cmd->add_option("--json", args->json_out, "The statistics as JSON");
    cmd->add_option("--dose", args->dose, "A plan folder's dose, when it holds none or several");
    cmd->add_option("--prescription-gy", args->prescription_gy,
                    "A plan folder's prescription, when its RT Plan states none")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--spacing-mm", args->spacing_mm,
                    "The ROIs' field spacing (default 1 mm, as the figures)")
        ->check(CLI::Range(0.1, 10.0));
    cmd->add_option("--set", args->sets, "Override a scene key: key.path=value (repeatable)");
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_dvh(*args); });
}

}  // namespace isoink
