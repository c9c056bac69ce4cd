#include "pipeline/frame_plan.h"

#include "core/error.h"
#include "core/stage_key.h"
#include "lines/line_families.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace isoink {
namespace {

double at(const Range& r, double t) { return r->first + t * (r->second - r->first); }

// The frame's isovalue of surface i in stored units.
double isovalue_of(const Scene& scene, std::size_t i, double t, const VolumeFacts& facts) {
    const SurfaceEntry& s = scene.surfaces[i];
    const AnimationEntry& a = scene.animation;
    std::optional<double> percent = s.isovalue_percent;
    double value = s.isovalue;
    if (a.frames > 0 && i < a.isovalue.size()) {
        if (a.isovalue[i]) {
            value = at(a.isovalue[i], t);
            percent.reset();
        }
        if (a.isovalue_percent[i]) percent = at(a.isovalue_percent[i], t);
    }
    if (!percent) return value;
    if (!facts.prescription_gy)
        throw InputError(scene.path + ": surfaces[" + std::to_string(i) +
                         "].isovalue_percent: volume '" + s.volume +
                         "' states no prescription; give \"prescription_gy\" or an RT \"plan\" "
                         "that has one");
    return *percent / 100.0 * *facts.prescription_gy;
}

// With `centres_key` 0 the centres' key is the still's, from the volume, isovalue and keys.
void keys_of(PlannedSurface& s, const VolumeFacts& facts, std::uint64_t centres_key = 0) {
    const TextureKind& k = *s.texture;
    const TextureParams& p = *s.params;
    if (k.needs.centres)
        s.centres_key = centres_key ? centres_key
                                    : StageKey()
                                          .add(facts.identity)
                                          .add(s.isovalue)
                                          .add(p.spacing_mm)
                                          .add(std::uint64_t(p.seed))
                                          .value();
    if (k.needs.curvature)
        s.curvature_key = StageKey()
                              .add(s.centres_key)
                              .add(std::string_view(kernel_name(p.kernel)))
                              .add(p.prefilter)
                              .value();
    if (!k.marks()) return;
    // Everything the built texture holds: its type, the products it is built from, every key
    // the type reads, and the marks' colour.
    StageKey key;
    key.add(std::string_view(k.name)).add(facts.identity).add(s.isovalue);
    key.add(s.centres_key).add(s.curvature_key);
    for (const TextureKey& tk : texture_keys())
        if (tk.used_by_type(k.type)) key.add(std::string_view(tk.name)).add(tk.value_text(p));
    key.add(s.texture_color.r).add(s.texture_color.g).add(s.texture_color.b);
    s.texture_key = key.value();
}

std::string format_percent(double p) {
    char b[32];
    std::snprintf(b, sizeof b, std::abs(p - std::round(p)) < 1e-9 ? "%.0f %%" : "%.1f %%", p);
    return b;
}

// An isodose level's legend: its percent of the prescription (when known) and its dose.
std::string isodose_legend(double isovalue, const VolumeFacts& facts) {
    char gy[32];
    std::snprintf(gy, sizeof gy, "%.1f Gy", isovalue);
    if (!facts.prescription_gy) return gy;
    return format_percent(100.0 * isovalue / *facts.prescription_gy) + " · " + gy;
}

}  // namespace

bool FramePlan::runs(std::string_view name) const { return stage(name).runs; }

const PlannedStage& FramePlan::stage(std::string_view name) const {
    for (const PlannedStage& s : stages)
        if (s.name == name) return s;
    ISOINK_CHECK(!"a frame stage the plan does not list");
    return stages.front();
}

void rekey_centres(PlannedSurface& s, const VolumeFacts& facts, std::uint64_t centres_key) {
    s.curvature_key = s.texture_key = 0;
    keys_of(s, facts, centres_key);
}

bool uses_percent(const Scene& scene, const std::string& volume) {
    for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
        if (scene.surfaces[i].volume != volume) continue;
        if (scene.surfaces[i].isovalue_percent) return true;
        const AnimationEntry& a = scene.animation;
        if (a.frames > 0 && i < a.isovalue_percent.size() && a.isovalue_percent[i]) return true;
    }
    return false;
}

void resolve_pixel_sizes(FramePlan& plan, const std::map<std::string, VolumeFacts>& facts,
                         double mm_per_pixel, std::vector<TextureParams>& storage) {
    storage.resize(plan.surfaces.size());
    for (std::size_t i = 0; i < plan.surfaces.size(); ++i) {
        PlannedSurface& s = plan.surfaces[i];
        if (!s.texture->marks()) continue;
        storage[i] = *s.params;
        if (!storage[i].resolve_pixel_sizes(mm_per_pixel)) continue;
        s.params = &storage[i];
        s.centres_key = s.curvature_key = s.texture_key = 0;
        keys_of(s, facts.at(s.volume));
    }
}

bool line_setup_smooths(const LinesEntry& lines) {
    return line_functions_read_smoothed(lines.families, lines.style.uses_interior());
}

bool line_setup_scales(const LinesEntry& lines) {
    return line_families_need_scale(lines.families) || lines.coherence;
}

FramePlan plan_frame(const Scene& scene, const std::map<std::string, VolumeFacts>& facts, int frame,
                     bool lines_only) {
    FramePlan plan;
    plan.frame = frame;
    plan.lines_only = lines_only;
    const AnimationEntry& a = scene.animation;
    const double t = a.frames > 1 ? double(frame) / double(a.frames - 1) : 0.0;
    plan.camera = scene.camera;
    if (a.frames > 0) {
        if (a.azimuth_deg) plan.camera.azimuth_deg = at(a.azimuth_deg, t);
        if (a.elevation_deg) plan.camera.elevation_deg = at(a.elevation_deg, t);
        if (a.distance_mm) plan.camera.distance_mm = at(a.distance_mm, t);
    }

    bool mesh = false, curvature = false, slabs = false;
    const int sets = isodose_sets(scene);
    for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
        const SurfaceEntry& e = scene.surfaces[i];
        const auto f = facts.find(e.volume);
        ISOINK_CHECK(f != facts.end());
        PlannedSurface s;
        s.index = int(i);
        s.volume = e.volume;
        s.isovalue = isovalue_of(scene, i, t, f->second);
        s.color = e.color;
        s.opacity = e.opacity;
        s.first_crossing_only = e.first_crossing_only;
        s.params = &e.texture.params;
        // A vector output draws no surfaces, so no texture is built.
        s.texture = &texture_kind(lines_only ? TextureType::none : e.texture.type);
        s.texture_color = e.texture.params.color.value_or(0.35 * e.color);
        s.legend = e.label.empty() && e.role == SurfaceRole::isodose
                       ? isodose_legend(s.isovalue, f->second)
                       : e.label;
        // Several plans' levels in one legend: each names its plan (the set's label, else the
        // RT Plan's, else the dose volume's name).
        if (e.role == SurfaceRole::isodose && sets > 1)
            s.legend += " · " + (!e.set_label.empty()            ? e.set_label
                                 : !f->second.plan_label.empty() ? f->second.plan_label
                                                                 : e.volume);
        keys_of(s, f->second);
        mesh |= s.texture->needs.mesh;
        curvature |= s.texture->needs.curvature;
        slabs |= s.texture->needs.slabs;
        plan.surfaces.push_back(s);
    }

    const LinesEntry& l = scene.lines;
    if (l.enabled && any_line_family_drawn(l.families)) plan.line_surfaces = l.surfaces;
    const bool lines = !plan.line_surfaces.empty();
    // What a surface's line setup reads whatever the view (pipeline/line_stages.cpp,
    // surface_lines).
    for (int i : plan.line_surfaces) {
        PlannedSurface& s = plan.surfaces[std::size_t(i)];
        s.lines_key = StageKey()
                          .add(std::string_view("line setup"))
                          .add(facts.at(s.volume).identity)
                          .add(s.isovalue)
                          .add(std::uint64_t(i))
                          .add(std::string_view(line_kernel_name(l.reconstruction.kernel)))
                          .add(l.reconstruction.scale_mm)
                          .add(line_setup_smooths(l))
                          .add(line_setup_scales(l))
                          .value();
    }

    const std::string texture_reason =
        lines_only ? "the output holds lines only" : "no surface's texture needs it";
    const std::string no_lines = "the scene draws no lines";
    auto add = [&](const char* name, bool runs, const std::string& reason) {
        plan.stages.push_back(PlannedStage{name, runs, runs ? "" : reason});
    };
    add("marching_cubes", mesh, texture_reason);
    add("centres", mesh, texture_reason);
    add("curvature", curvature, texture_reason);
    add("bvh", slabs, texture_reason);
    add("lines", lines, no_lines);
    add("lines_reference", lines && l.recall,
        lines ? "the scene does not ask for recall" : no_lines);
    add("visibility", lines && l.style.uses_visibility(),
        lines ? "hidden and visible lines are drawn alike" : no_lines);
    add("line_coherence", lines && l.coherence,
        lines ? "the scene does not ask for coherence" : no_lines);
    add("raycast", !lines_only, "the output holds lines only");
    add("composite", !lines_only && lines, lines_only ? "the output holds lines only" : no_lines);
    add("annotate", scene.annotations.any(), "the scene has no annotations");
    return plan;
}

}  // namespace isoink
