#include "pipeline/plan_dvh.h"

#include "core/error.h"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace isoink {
namespace {

struct Structure {
    std::string name, volume;
    vec3 color;
    bool target;
};

std::vector<Structure> chosen(const Scene& scene, const std::vector<std::string>& rois) {
    std::vector<Structure> all;
    for (const SurfaceEntry& e : scene.surfaces)
        if (e.role == SurfaceRole::structure && e.volume.rfind("structure:", 0) == 0)
            all.push_back({e.volume.substr(10), e.volume, e.color, e.target});
    if (all.empty())
        throw InputError((scene.path.empty() ? std::string("scene") : scene.path) +
                         ": no structures to histogram (the scene has no \"structures\")");
    if (rois.empty()) return all;
    std::vector<Structure> out;
    for (const std::string& pattern : rois) {
        bool any = false;
        for (const Structure& s : all)
            if (fnmatch(pattern.c_str(), s.name.c_str(), FNM_CASEFOLD) == 0) {
                any = true;
                if (std::none_of(out.begin(), out.end(),
                                 [&](const Structure& o) { return o.name == s.name; }))
                    out.push_back(s);
            }
        if (!any) {
            std::string names;
            for (const Structure& s : all) names += (names.empty() ? "" : ", ") + s.name;
            throw InputError("--rois " + pattern +
                             ": no ROI matches; the structure set has: " + names);
        }
    }
    return out;
}

}  // namespace

std::vector<PlanDvh> scene_dvhs(const Scene& scene, const LoadedVolumes& loaded,
                                const std::vector<std::string>& rois, Report& report,
                                const DvhOptions& options) {
    const std::vector<Structure> structures = chosen(scene, rois);
    // The doses: each isodose set's volume, in the scene's order.
    std::vector<std::pair<std::string, std::string>> doses;  // volume, label
    for (const SurfaceEntry& e : scene.surfaces)
        if (e.role == SurfaceRole::isodose &&
            std::none_of(doses.begin(), doses.end(),
                         [&](const auto& d) { return d.first == e.volume; }))
            doses.push_back({e.volume, e.set_label});
    if (doses.empty())
        throw InputError((scene.path.empty() ? std::string("scene") : scene.path) +
                         ": no dose to histogram (the scene has no \"isodoses\")");
    std::vector<PlanDvh> out;
    for (const auto& [name, label] : doses) {
        PlanDvh p;
        p.dose = name;
        const VolumeFacts& f = loaded.facts.at(name);
        p.label = !label.empty() ? label : !f.plan_label.empty() ? f.plan_label : name;
        p.prescription_gy = f.prescription_gy.value_or(0.0);
        const Volume& dose = loaded.volumes.at(name);
        std::vector<RegionDose> regions;
        double max_gy = p.prescription_gy * 1.1;
        for (const Structure& s : structures) {
            regions.push_back(region_dose(loaded.volumes.at(s.volume), dose, options));
            if (regions.back().covered_mm3() > 0.0)
                max_gy = std::max(max_gy, regions.back().max_gy);
        }
        // The curves' doses: 0 to a round step above the highest, 500 steps.
        const double step =
            max_gy > 0.0 ? std::pow(10.0, std::floor(std::log10(max_gy / 500.0))) : 0.01;
        const int bins = std::max(1, int(std::ceil(max_gy * 1.02 / step)));
        for (int b = 0; b <= bins; ++b) p.curve_gy.push_back(b * step);
        double piv = -1.0;  // the prescription isodose's volume, once
        for (std::size_t i = 0; i < structures.size(); ++i) {
            const Structure& s = structures[i];
            const RegionDose& r = regions[i];
            RoiDvh d;
            d.name = s.name;
            d.color = s.color;
            d.target = s.target;
            d.stats = dvh_stats(r, p.prescription_gy);
            d.curve_pct = cumulative_dvh(r, bins * step, bins);
            if (s.target && p.prescription_gy > 0.0) {
                if (piv < 0.0) piv = isodose_volume_mm3(dose, p.prescription_gy);
                d.paddick_ci = paddick_conformity(r, p.prescription_gy, piv);
                d.homogeneity = homogeneity_index(d.stats);
            }
            char text[256];
            if (!(d.stats.volume_cc > 0.0)) {
                std::snprintf(text, sizeof text, "ROI '%s': no volume inside its field",
                              s.name.c_str());
                report.warn(text);
            } else if (d.stats.coverage_pct < 99.9) {
                std::snprintf(
                    text, sizeof text,
                    "ROI '%s': %.1f %% of its %.1f cm³ lies outside the dose grid of '%s'; "
                    "its statistics are over the rest",
                    s.name.c_str(), 100.0 - d.stats.coverage_pct, d.stats.volume_cc, name.c_str());
                report.warn(text);
            }
            p.rois.push_back(std::move(d));
        }
        out.push_back(std::move(p));
    }
    return out;
}

namespace {

nlohmann::json roi_json(const RoiDvh& r) {
    const DvhStats& s = r.stats;
    nlohmann::json j = {{"name", r.name},
                        {"target", r.target},
                        {"volume_cc", s.volume_cc},
                        {"min_gy", s.min_gy},
                        {"mean_gy", s.mean_gy},
                        {"max_gy", s.max_gy},
                        {"D98_gy", s.d98_gy},
                        {"D95_gy", s.d95_gy},
                        {"D50_gy", s.d50_gy},
                        {"D2_gy", s.d2_gy},
                        {"V95_pct", s.v95_pct ? nlohmann::json(*s.v95_pct) : nlohmann::json()},
                        {"V100_pct", s.v100_pct ? nlohmann::json(*s.v100_pct) : nlohmann::json()},
                        {"coverage_pct", s.coverage_pct}};
    if (r.paddick_ci) j["paddick_ci"] = *r.paddick_ci;
    if (r.homogeneity) j["homogeneity_index"] = *r.homogeneity;
    return j;
}

nlohmann::json plan_json(const PlanDvh& p) {
    nlohmann::json rois = nlohmann::json::array();
    for (const RoiDvh& r : p.rois) rois.push_back(roi_json(r));
    return {{"dose", p.dose},
            {"label", p.label},
            {"prescription_gy",
             p.prescription_gy > 0.0 ? nlohmann::json(p.prescription_gy) : nlohmann::json()},
            {"rois", rois}};
}

}  // namespace

nlohmann::json dvh_json(const std::vector<PlanDvh>& plans) {
    nlohmann::json j = plans.empty() ? nlohmann::json::object() : plan_json(plans.front());
    j["plans"] = nlohmann::json::array();
    for (const PlanDvh& p : plans) j["plans"].push_back(plan_json(p));
    j["method"] =
        "the trilinear interpolant of the stored dose over each ROI's trilinear field "
        "{φ > 0}: cells crossed by the surface or the dose grid's edge sampled at 4³ "
        "points, cells inside at 2³";
    return j;
}

std::string dvh_csv(const std::vector<PlanDvh>& plans) {
    std::ostringstream out;
    out << "plan,roi,dose_gy,dose_pct,volume_pct,volume_cc\n";
    char row[512];
    for (const PlanDvh& p : plans)
        for (const RoiDvh& r : p.rois)
            for (std::size_t i = 0; i < p.curve_gy.size(); ++i) {
                const double gy = p.curve_gy[i], v = r.curve_pct[i];
                std::string pct;
                if (p.prescription_gy > 0.0) {
                    char t[32];
                    std::snprintf(t, sizeof t, "%.4g", 100.0 * gy / p.prescription_gy);
                    pct = t;
                }
                // Names are quoted (a ROI's name may hold commas); quotes doubled.
                std::string name = r.name, label = p.label;
                for (std::string* s : {&name, &label})
                    for (std::size_t at = 0; (at = s->find('"', at)) != std::string::npos; at += 2)
                        s->insert(at, 1, '"');
                std::snprintf(row, sizeof row, "\"%s\",\"%s\",%.6g,%s,%.6g,%.6g\n", label.c_str(),
                              name.c_str(), gy, pct.c_str(), v,
                              v / 100.0 * r.stats.volume_cc * r.stats.coverage_pct / 100.0);
                out << row;
            }
    return out.str();
}

}  // namespace isoink
