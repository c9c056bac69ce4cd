// A cumulative dose–volume histogram plot with cairo (PNG, SVG or PDF; atomic): volume (% of
// each ROI) against dose (Gy, with % of the prescription along the top when there is one), each
// ROI in its colour — targets thick, organs at risk thinner — each plan in its own line style (the
// first solid, the second dashed, the third dotted, the fourth dash-dotted), the prescription and
// the isodose levels marked, a legend beside the axes: with several plans each ROI once and each
// plan's line style once.
#pragma once

#include "core/math.h"

#include <cairo.h>

#include <string>
#include <vector>

namespace isoink {

struct DvhCurve {
    std::string label;
    vec3 color{0.5};  // linear RGB
    bool target = false;
    int plan = 0;             // its plan's index in DvhPlot::plans: the line style
    std::vector<double> gy;   // doses, increasing
    std::vector<double> pct;  // volume receiving at least each, %
};

struct DvhPlot {
    std::vector<DvhCurve> curves;
    double prescription_gy = 0.0;                             // 0: none
    std::string prescription_axis = "% of the prescription";  // the top axis's caption
    std::vector<double> levels_pct;  // isodose levels to mark, % of the prescription
    std::vector<std::string> plans;  // the plans' labels, when there are several
    std::string title;
    int width = 1000, height = 640;
};

// Throws InputError when the format is not .png, .svg or .pdf or the write fails.
void write_dvh_plot(const DvhPlot& plot, const std::string& path);

// Draws the plot into `cr`'s current user space, a plot.width × plot.height box at the origin
// (a page's part: `isoink figure --dvh`).
void draw_dvh_plot(cairo_t* cr, const DvhPlot& plot);

}  // namespace isoink
