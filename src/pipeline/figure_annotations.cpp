#include "pipeline/figure_annotations.h"

#include <algorithm>

namespace isoink {

Annotations build_annotations(const Scene& scene, const FramePlan& plan, const FigureFacts& facts,
                              const std::vector<bool>& reached, const std::string& slice_name) {
    const AnnotationsEntry& e = scene.annotations;
    Annotations a;
    a.font_px = e.font_px.value_or(std::max(11.0, scene.image.height / 40.0));
    if (e.legend) {
        // Isodose levels from the highest down, then structures, then labelled surfaces.
        std::vector<const PlannedSurface*> order;
        for (SurfaceRole role : {SurfaceRole::isodose, SurfaceRole::structure, SurfaceRole::plain})
            for (const PlannedSurface& s : plan.surfaces)
                if (scene.surfaces[std::size_t(s.index)].role == role && !s.legend.empty())
                    order.push_back(&s);
        const auto isodoses_end =
            std::find_if(order.begin(), order.end(), [&](const PlannedSurface* s) {
                return scene.surfaces[std::size_t(s->index)].role != SurfaceRole::isodose;
            });
        std::stable_sort(order.begin(), isodoses_end,
                         [](const auto* x, const auto* y) { return x->isovalue > y->isovalue; });
        for (const PlannedSurface* s : order) {
            const bool ok = reached[std::size_t(s->index)];
            const SurfaceEntry& e = scene.surfaces[std::size_t(s->index)];
            LegendItem item{s->color, s->legend + (ok ? "" : " (not reached)"), !ok};
            if (e.outline && !(s->opacity > 0.0)) {
                item.swatch = e.outline_dash_px.empty() ? Swatch::outline : Swatch::dashed;
                item.color = e.outline_color.value_or(0.45 * e.color);
            } else if (s->texture && s->texture->marks()) {
                item.swatch = Swatch::marks;
                item.mark_color = s->texture_color;
            }
            a.legend.push_back(item);
        }
    }
    a.legend_at = e.legend_at;
    a.orientation = e.orientation;
    a.orientation_at = e.orientation_at;
    a.orientation_note = facts.patient_position;
    a.scale_bar = e.scale_bar;
    a.scale_bar_at = e.scale_bar_at;
    a.scale_bar_mm = e.scale_bar_mm.value_or(0.0);
    a.title = e.title;
    a.caption = e.caption;
    // "{slice}": the first slice plane's orientation as drawn (a "facing" plane follows the view).
    for (std::size_t at; (at = a.caption.find("{slice}")) != std::string::npos;)
        a.caption.replace(at, 7, slice_name.empty() ? "no" : slice_name);
    if (e.patient && !facts.patient.empty())
        a.caption = "Patient: " + facts.patient + (a.caption.empty() ? "" : " · " + a.caption);
    return a;
}

}  // namespace isoink
