// `isoink gauge make SCENE -o KIT/` and `isoink gauge score KIT ANSWERS.json… [-o REPORT/]`: a
// perception study of how well each texture conveys a transparent surface's shape, with gauge
// figures set in a browser (src/gauge/, docs/gauge.md).
#include "cli/commands.h"
#include "core/error.h"
#include "figure/figure_scene.h"
#include "gauge/gauge_kit.h"
#include "gauge/gauge_score.h"
#include "strokes/texture_table.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

namespace isoink {
namespace {

using json = nlohmann::json;

std::vector<std::string> split_list(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream s(text);
    std::string item;
    while (std::getline(s, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

struct MakeArgs {
    GaugeKitOptions kit;
    std::string textures = "strokes,spots,contours,none", views;
    CommonFlags common;
};

struct ScoreArgs {
    GaugeScoreOptions score;
    CommonFlags common;
};

void run_make(MakeArgs& a) {
    const ThreadLimit limit(a.common.threads);
    a.kit.textures = split_list(a.textures);
    a.kit.views = split_list(a.views);
    // A plan's export folder: its standard figure (the prescription's level a transparent shell,
    // structures, the CT plane), as `isoink figure DIR` draws it.
    if (std::filesystem::is_directory(a.kit.scene)) {
        FigureOptions f;
        f.folder = a.kit.scene;
        FigureScene figure = figure_scene(f);
        if (!a.common.quiet)
            for (const std::string& c : figure.choices)
                std::fprintf(stderr, "isoink: %s\n", c.c_str());
        for (const std::string& w : figure.warnings)
            std::fprintf(stderr, "isoink: warning: %s\n", w.c_str());
        a.kit.scene_doc = figure.doc;
    }
    const json r = make_gauge_kit(a.kit);
    for (const json& w : r["warnings"])
        std::fprintf(stderr, "isoink: warning: %s\n", w.get<std::string>().c_str());
    if (!a.common.quiet)
        std::fprintf(
            stderr,
            "isoink: gauge kit %s: %d trials on %d probes (+%d practice), %zu images in %s\n",
            r["kit"].get<std::string>().c_str(), r["trials"].get<int>(), r["probes"].get<int>(),
            r["practice"].get<int>(), r["images"].size(), r["folder"].get<std::string>().c_str());
}

void print_score(const json& s) {
    std::printf("kit %s: %d settings by %zu observer%s; chance %.1f°\n",
                s["kit"].get<std::string>().c_str(), s["settings"].get<int>(),
                s["observers_list"].size(), s["observers_list"].size() == 1 ? "" : "s",
                s["chance_mean_deg"].get<double>());
    std::printf("%-16s %5s %8s %8s %17s %8s %8s %9s %8s\n", "texture", "n", "mean°", "median°",
                "95 % CI°", "slant°", "tilt°", "affine°", "repeat°");
    for (const auto& [name, t] : s["textures"].items()) {
        const auto num = [](const json& v) { return v.is_number() ? v.get<double>() : 0.0 / 0.0; };
        std::printf("%-16s %5d %8.2f %8.2f %8.2f – %6.2f %8.2f %8.2f %9.2f %8.2f\n", name.c_str(),
                    t["n"].get<int>(), num(t["mean_deg"]), num(t["median_deg"]),
                    num(t["ci95_deg"][0]), num(t["ci95_deg"][1]), num(t["slant_mean_deg"]),
                    num(t["tilt_mean_deg"]), num(t["affine_mean_deg"]), num(t["consistency_deg"]));
    }
}

void run_score(const ScoreArgs& a) {
    const ThreadLimit limit(a.common.threads);
    const json s = score_gauge_kit(a.score);
    if (!a.common.quiet || a.score.output.empty()) print_score(s);
}

}  // namespace

void add_gauge_command(CLI::App& root) {
    CLI::App* gauge = root.add_subcommand(
        "gauge", "A gauge-figure study: stimuli, a browser task and its scoring (docs/gauge.md)");
    gauge->require_subcommand(1);

    auto m = std::make_shared<MakeArgs>();
    CLI::App* make = gauge->add_subcommand(
        "make", "Render the scene once per texture, choose probes, write KIT/ (index.html, key)");
    make->add_option("scene", m->kit.scene, "Scene file, or a plan's export folder (its figure)")
        ->required();
    make->add_option("-o,--output", m->kit.output, "The kit's folder")->required();
    make->add_option(
        "--textures", m->textures,
        "Comma list of opaque, " + texture_type_names() + " (default strokes,spots,contours,none)");
    make->add_option("--views", m->views,
                     "Comma list of named views (default: the scene's camera)");
    make->add_option("--probes", m->kit.probes, "Probes per view (default 12)");
    make->add_option("--practice", m->kit.practice, "Practice trials, with feedback (default 3)");
    make->add_option("--repeats", m->kit.repeats, "Showings of each trial (default 2)");
    make->add_option("--target-probes", m->kit.target_probes,
                     "Of the probes, how many on the opaque target (default 0)");
    make->add_option("--surface", m->kit.surface,
                     "Index of the surface to probe (default: the first textured transparent "
                     "one, else the first transparent one)");
    make->add_option("--seed", m->kit.seed, "Seed of the probes and the page's orders (default 1)");
    make->add_option("--set", m->kit.sets, "Override a scene key: key.path=value (repeatable)");
    add_common_flags(make, m->common);
    make->callback([m] { run_make(*m); });

    auto s = std::make_shared<ScoreArgs>();
    CLI::App* score = gauge->add_subcommand(
        "score", "Score observers' answer files against the kit's key (REPORT/score.json, plots)");
    score->add_option("kit", s->score.kit, "The kit's folder")->required();
    score->add_option("answers", s->score.answers, "Answer files (one per observer)")->required();
    score->add_option("-o,--output", s->score.output,
                      "REPORT folder: score.json, error_by_texture and error_vs_curvature "
                      "(.png, .svg); without it the table alone");
    score->add_option("--resamples", s->score.resamples, "Bootstrap resamples (default 4000)");
    add_common_flags(score, s->common);
    score->callback([s] { run_score(*s); });
}

}  // namespace isoink
