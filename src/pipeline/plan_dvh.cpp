#include "pipeline/plan_dvh.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "dicom/dicom_rt.h"
#include "io/annotations.h"
#include "io/image_writer.h"
#include "io/line_drawing.h"
#include "pipeline/frame_plan.h"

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
        // The set's label, else the RT Plan's (read here: the loader reads it only for a legend
        // of several plans), else the volume's name.
        std::string plan_label = f.plan_label;
        for (const VolumeEntry& v : scene.volumes)
            if (v.name == name && plan_label.empty() && !v.plan.empty())
                plan_label = read_plan_label(v.plan);
        p.label = !label.empty() ? label : !plan_label.empty() ? plan_label : name;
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

DvhPlot dvh_plot(const std::vector<PlanDvh>& plans, int width, int height) {
    DvhPlot plot;
    plot.width = width;
    plot.height = height;
    if (plans.empty()) return plot;
    plot.prescription_gy = plans.front().prescription_gy;
    plot.levels_pct = default_isodose_levels();
    plot.title = "Dose–volume histogram · " + plans.front().label;
    if (plans.size() > 1) {
        plot.title = "Dose–volume histograms";
        for (const PlanDvh& p : plans) {
            plot.plans.push_back(p.label);
            // Plans of different prescriptions: the top axis is the first one's.
            if (std::abs(p.prescription_gy - plot.prescription_gy) > 1e-9)
                plot.prescription_axis = "% of " + plans.front().label + "'s prescription";
        }
    }
    for (std::size_t k = 0; k < plans.size(); ++k)
        for (const RoiDvh& r : plans[k].rois) {
            DvhCurve c;
            c.label = r.name;
            c.color = r.color;
            c.target = r.target;
            c.plan = int(k);
            c.gy = plans[k].curve_gy;
            c.pct = r.curve_pct;
            plot.curves.push_back(std::move(c));
        }
    return plot;
}

void write_figure_with_dvh(const Scene& scene, const std::string& output, Report& report,
                           const PipelineOptions& options) {
    const LoadedVolumes loaded = load_volumes(scene, report);
    const FramePlan plan = plan_frame(scene, loaded.facts, 0, options.lines_only);
    const RenderProducts p = render_frame(scene, loaded, plan, report, options);
    report.begin_stage("dvh");
    const std::vector<PlanDvh> plans = scene_dvhs(scene, loaded, {}, report);
    report.end_stage();
    report.extra()["dvh"] = dvh_json(plans);
    const int W = scene.image.width, H = scene.image.height;
    const DvhPlot plot = dvh_plot(plans, int(std::lround(1.1 * H)), H);
    const std::string ext = file_extension(output);
    report.begin_stage("write");
    const auto draw_plot = [&](cairo_t* cr) {
        cairo_save(cr);
        cairo_translate(cr, W, 0);
        draw_dvh_plot(cr, plot);
        cairo_restore(cr);
    };
    if (ext == ".svg" || ext == ".pdf") {
        VectorPanel v;
        v.camera = &p.camera;
        if (p.film.width() == W) v.raster = &p.film;
        v.lines = &p.lines;
        v.style = &scene.lines.style;
        if (p.annotations) v.annotations = &*p.annotations;
        write_vector_page(output, W + plot.width, H, {v}, draw_plot);
    } else {
        Film page(W + plot.width, H);
        const fvec4 bg = scene.render.background;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < page.width(); ++x) {
                page.rgba(x, y) = fvec4(fvec3(bg) * bg.a, bg.a);
                page.surface_id(x, y) = -1.0f;
            }
        for (int y = 0; y < std::min(H, p.film.height()); ++y)
            for (int x = 0; x < std::min(W, p.film.width()); ++x) {
                page.rgba(x, y) = p.film.rgba(x, y);
                page.depth(x, y) = p.film.depth(x, y);
                page.surface_id(x, y) = p.film.surface_id(x, y);
            }
        draw_on_film(page, draw_plot, "the dose–volume histogram");
        write_image(page, output);
    }
    report.end_stage()["output"] = output;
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
