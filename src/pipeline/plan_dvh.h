// The dose–volume histograms of a scene's structures (its `structures` ROIs) against each of its
// doses (the volumes of its `isodoses` sets), from the loaded volumes: each ROI's field and the
// dose as stored (metrics/dose_volume.h), with the statistics a plan review reads, the Paddick
// and ICRU 83 indices of each target, and the cumulative curves — as JSON, CSV or a plot
// (`isoink dvh`).
#pragma once

#include "io/dvh_plot.h"
#include "io/report.h"
#include "metrics/dose_volume.h"
#include "pipeline/render_pipeline.h"
#include "pipeline/scene_volumes.h"
#include "scene/scene.h"

#include <string>
#include <vector>

namespace isoink {

struct RoiDvh {
    std::string name;
    vec3 color{0.8};  // linear RGB, the structure's
    bool target = false;
    DvhStats stats;
    std::optional<double> paddick_ci, homogeneity;  // targets, with a prescription
    std::vector<double> curve_pct;                  // the cumulative DVH at PlanDvh::curve_gy
};

struct PlanDvh {
    std::string dose, label;       // the dose volume's name, the plan's label
    double prescription_gy = 0.0;  // 0: none (no percentages)
    std::vector<double> curve_gy;  // the doses of every curve, from 0
    std::vector<RoiDvh> rois;
};

// Every structure against every dose; `rois` (names or globs, any case; empty: all) chooses.
// Warns (through `report`) of a ROI partly outside a dose grid and of one with no volume.
// Throws InputError when the scene has no structures or no dose, or a name matches no ROI.
std::vector<PlanDvh> scene_dvhs(const Scene& scene, const LoadedVolumes& loaded,
                                const std::vector<std::string>& rois, Report& report,
                                const DvhOptions& options = {});

// {"prescription_gy", "rois": [{"name", "volume_cc", "min_gy", …}], "plans": [...]} (the first
// plan's numbers at the top level, every plan's under "plans").
nlohmann::json dvh_json(const std::vector<PlanDvh>& plans);
// The plot of the plans' curves (the first plan's prescription and the default levels marked, a
// second plan's curves dashed), width × height pixels.
DvhPlot dvh_plot(const std::vector<PlanDvh>& plans, int width, int height);

// The figure with its DVH beside it on one page (`isoink figure --dvh`): the scene's view on the
// left at the scene's size, the plot on the right (as tall, 1.1 × as wide), written atomically
// as a raster image or an .svg/.pdf page (vector lines and text over the view's image).
// `report` gets the render's stages and the DVH's JSON under "dvh".
void write_figure_with_dvh(const Scene& scene, const std::string& output, Report& report,
                           const PipelineOptions& options);

// One row per plan, ROI and dose of the curve: plan,roi,dose_gy,dose_pct,volume_pct,volume_cc.
std::string dvh_csv(const std::vector<PlanDvh>& plans);

}  // namespace isoink
