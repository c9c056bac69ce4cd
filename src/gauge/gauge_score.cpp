#include "gauge/gauge_score.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/gauge_plots.h"
#include "metrics/gauge_stats.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace isoink {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

json read_json(const std::string& path, const std::string& what) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open the " + what);
    std::stringstream s;
    s << in.rdbuf();
    try {
        return json::parse(s.str());
    } catch (const json::parse_error& e) {
        throw InputError(path + ": the " + what + " is not JSON: " + e.what());
    }
}

vec3 as_vec3(const json& j, const std::string& where) {
    if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() ||
        !j[2].is_number())
        throw InputError(where + ": expected [x, y, z], found " + j.dump());
    return vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

struct Trial {
    std::string id, texture, view, probe;
    vec3 truth;
    double k1, k2;
    bool on_target;
};

struct Setting {
    const Trial* trial;
    std::string observer;
    vec3 set;
    double ms;
    double error = 0.0, affine = 0.0;
};

// What one group of settings (a texture's, a view's, …) scores.
json summary(const std::vector<const Setting*>& group, const std::map<std::string, double>& chance,
             const GaugeScoreOptions& o) {
    std::vector<double> errors, affine, slant, tilt, chance_of;
    for (const Setting* s : group) {
        errors.push_back(s->error);
        affine.push_back(s->affine);
        slant.push_back(std::abs(slant_deg(s->set) - slant_deg(s->trial->truth)));
        // Tilt is undefined facing the eye: only where the truth slants by 10° or more.
        if (slant_deg(s->trial->truth) >= 10.0)
            tilt.push_back(tilt_difference_deg(tilt_deg(s->set), tilt_deg(s->trial->truth)));
        chance_of.push_back(chance.at(s->trial->probe));
    }
    // Consistency: the angle between an observer's settings of one trial's repeats (same probe
    // and texture), averaged over the pairs.
    std::map<std::string, std::vector<vec3>> repeats;
    for (const Setting* s : group)
        repeats[s->observer + "|" + s->trial->probe + "|" + s->trial->texture + "|" +
                s->trial->view]
            .push_back(s->set);
    std::vector<double> pairs;
    for (const auto& [k, v] : repeats)
        for (std::size_t a = 0; a < v.size(); ++a)
            for (std::size_t b = a + 1; b < v.size(); ++b) pairs.push_back(angle_deg(v[a], v[b]));
    const Interval ci = bootstrap_mean_ci(errors, o.resamples, o.seed);
    json j = {{"n", errors.size()},
              {"mean_deg", mean(errors)},
              {"median_deg", median(errors)},
              {"ci95_deg", {ci.lo, ci.hi}},
              {"slant_mean_deg", mean(slant)},
              {"tilt_mean_deg", tilt.empty() ? json() : json(mean(tilt))},
              {"affine_mean_deg", mean(affine)},
              {"chance_mean_deg", mean(chance_of)},
              {"consistency_deg", pairs.empty() ? json() : json(mean(pairs))},
              {"repeat_pairs", pairs.size()}};
    return j;
}

}  // namespace

json score_gauge_kit(const GaugeScoreOptions& o) {
    if (o.answers.empty()) throw UsageError("gauge score: give at least one answers file");
    const std::string key_path = (fs::path(o.kit) / "key.json").string();
    const json key = read_json(key_path, "answer key");
    if (!key.is_object() || key.value("format", "") != "isoink gauge key 1" ||
        !key.contains("kit") || !key.contains("trials"))
        throw InputError(key_path + ": not an isoink gauge key (format \"isoink gauge key 1\")");
    const std::string kit = key["kit"].get<std::string>();
    std::map<std::string, Trial> trials;
    for (const json& t : key["trials"]) {
        Trial tr{t["id"],
                 t["texture"],
                 t["view"],
                 t["probe"],
                 as_vec3(t["normal_view"], key_path + ": trial " + t["id"].get<std::string>()),
                 t["k1"],
                 t["k2"],
                 t.value("on_target", false)};
        trials.emplace(tr.id, tr);
    }
    // The chance error of each probe's truth, once.
    std::map<std::string, double> chance;
    for (const auto& [id, t] : trials)
        if (!chance.count(t.probe)) chance[t.probe] = chance_error_deg(t.truth);

    std::vector<Setting> settings;
    std::map<std::string, std::string> observer_file;
    for (const std::string& path : o.answers) {
        const json a = read_json(path, "answers file");
        if (!a.is_object() || !a.contains("answers") || !a["answers"].is_array())
            throw InputError(path + ": expected {\"observer\", \"kit\", \"answers\": [...]}");
        const std::string observer = a.value("observer", "");
        if (observer.empty()) throw InputError(path + ": no \"observer\"");
        const std::string theirs = a.value("kit", "");
        if (theirs != kit)
            throw InputError(path + ": answers to kit '" + theirs + "', but " + key_path +
                             " is kit '" + kit +
                             "' (another kit's answers, or another make of it)");
        if (observer_file.count(observer))
            throw InputError(path + ": observer '" + observer + "' is also in " +
                             observer_file[observer] + " (one file per observer)");
        observer_file[observer] = path;
        std::set<std::string> seen;
        for (const json& s : a["answers"]) {
            const std::string id = s.is_object() ? s.value("id", "") : "";
            const std::string where = path + ": answer '" + id + "'";
            const auto t = trials.find(id);
            if (t == trials.end())
                throw InputError(path + ": answer to trial '" + id + "', which the kit has not");
            if (!seen.insert(id).second) throw InputError(where + ": answered twice");
            const vec3 n = as_vec3(s.value("normal_view", json()), where + ": normal_view");
            const double len = glm::length(n);
            if (!(std::abs(len - 1.0) <= 1e-3))
                throw InputError(where + ": normal_view has length " + std::to_string(len) +
                                 "; expected a unit vector");
            if (n.z < -1e-9)
                throw InputError(where + ": normal_view faces away from the eye (z = " +
                                 std::to_string(n.z) + "); a gauge's normal has z ≥ 0");
            const double ms = s.value("ms", 0.0);
            settings.push_back({&t->second, observer, n / len, ms});
        }
    }
    for (Setting& s : settings) s.error = angle_deg(s.trial->truth, s.set);
    // The bas-relief correction per observer and image (texture and view), as Cole et al.
    json observers = json::object();
    std::map<std::string, std::vector<Setting*>> by_image;
    for (Setting& s : settings)
        by_image[s.observer + "|" + s.trial->texture + "|" + s.trial->view].push_back(&s);
    for (auto& [k, group] : by_image) {
        std::vector<vec3> truth, set;
        for (const Setting* s : group) {
            truth.push_back(s->trial->truth);
            set.push_back(s->set);
        }
        const BasRelief b = fit_bas_relief(truth, set);
        double before = 0.0, after = 0.0;
        for (Setting* s : group) {
            s->affine = angle_deg(s->trial->truth, apply_bas_relief(b, s->set));
            before += s->error;
            after += s->affine;
        }
        const Setting& first = *group.front();
        observers[first.observer]["affine"]
                 [first.trial->texture +
                  (first.trial->view == "scene" ? "" : " · " + first.trial->view)] = {
                     {"lambda", b.lambda},
                     {"mu", b.mu},
                     {"nu", b.nu},
                     {"pairs", b.pairs},
                     {"mean_deg", before / double(group.size())},
                     {"affine_mean_deg", after / double(group.size())}};
    }
    const auto group_of = [&](auto keep) {
        std::vector<const Setting*> g;
        for (const Setting& s : settings)
            if (keep(s)) g.push_back(&s);
        return g;
    };
    json score = {{"kit", kit}, {"settings", settings.size()}};
    score["observers_list"] = json::array();
    for (const auto& [id, file] : observer_file) {
        score["observers_list"].push_back(id);
        const json s =
            summary(group_of([&](const Setting& x) { return x.observer == id; }), chance, o);
        for (const auto& [k, v] : s.items()) observers[id][k] = v;
        observers[id]["file"] = file;
    }
    score["observers"] = observers;
    const json all = summary(group_of([](const Setting&) { return true; }), chance, o);
    score["mean_deg"] = all["mean_deg"];
    score["chance_mean_deg"] = all["chance_mean_deg"];
    for (const std::string t : key["textures"]) {
        const auto g = group_of([&](const Setting& s) { return s.trial->texture == t; });
        if (!g.empty()) score["textures"][t] = summary(g, chance, o);
    }
    for (const std::string v : key["views"]) {
        const auto g = group_of([&](const Setting& s) { return s.trial->view == v; });
        if (!g.empty()) score["views"][v] = summary(g, chance, o);
        if (key["views"].size() > 1)
            for (const std::string t : key["textures"]) {
                const auto gt = group_of(
                    [&](const Setting& s) { return s.trial->view == v && s.trial->texture == t; });
                if (!gt.empty()) score["by_view"][v][t] = summary(gt, chance, o);
            }
    }
    for (const bool target : {false, true}) {
        const auto g = group_of([&](const Setting& s) { return s.trial->on_target == target; });
        if (!g.empty())
            score["surfaces"][target ? "target" : "transparent"] = summary(g, chance, o);
    }
    score["trials"] = json::array();
    for (const Setting& s : settings)
        score["trials"].push_back({{"observer", s.observer},
                                   {"id", s.trial->id},
                                   {"texture", s.trial->texture},
                                   {"view", s.trial->view},
                                   {"probe", s.trial->probe},
                                   {"error_deg", s.error},
                                   {"affine_error_deg", s.affine},
                                   {"k1", s.trial->k1},
                                   {"k2", s.trial->k2},
                                   {"ms", s.ms}});
    if (!o.output.empty()) {
        fs::create_directories(o.output);
        OutputGroup outputs;
        write_text_file((fs::path(o.output) / "score.json").string(), score.dump(1) + "\n");
        GaugePlotData plot;
        for (const std::string t : key["textures"]) {
            if (!score["textures"].contains(t)) continue;
            const json& s = score["textures"][t];
            plot.textures.push_back({t, s["mean_deg"], s["ci95_deg"][0], s["ci95_deg"][1],
                                     s["affine_mean_deg"], s["chance_mean_deg"]});
        }
        for (const Setting& s : settings) {
            const auto it =
                std::find(key["textures"].begin(), key["textures"].end(), s.trial->texture);
            plot.points.push_back(
                {int(it - key["textures"].begin()),
                 std::sqrt(0.5 * (s.trial->k1 * s.trial->k1 + s.trial->k2 * s.trial->k2)),
                 s.error});
        }
        for (const char* ext : {".png", ".svg"}) {
            write_gauge_error_by_texture(plot,
                                         (fs::path(o.output) / "error_by_texture").string() + ext);
            write_gauge_error_vs_curvature(
                plot, (fs::path(o.output) / "error_vs_curvature").string() + ext);
        }
        outputs.commit();
    }
    return score;
}

}  // namespace isoink
