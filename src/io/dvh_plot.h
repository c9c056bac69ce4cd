// A cumulative dose–volume histogram plot with cairo (PNG, SVG or PDF; atomic): volume (% of
// each ROI) against dose (Gy, with % of the prescription along the top when there is one), each
// ROI in its colour — targets solid and thick, organs at risk thinner — a second plan's curves
// dashed, the prescription and the isodose levels marked, a legend beside the axes.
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
    bool dashed = false;      // a second plan's
    std::vector<double> gy;   // doses, increasing
    std::vector<double> pct;  // volume receiving at least each, %
};

struct DvhPlot {
    std::vector<DvhCurve> curves;
    double prescription_gy = 0.0;    // 0: none
    std::vector<double> levels_pct;  // isodose levels to mark, % of the prescription
    std::string title;
    int width = 1000, height = 640;
};

// Throws InputError when the format is not .png, .svg or .pdf or the write fails.
void write_dvh_plot(const DvhPlot& plot, const std::string& path);

// Draws the plot into `cr`'s current user space, a plot.width × plot.height box at the origin
// (a page's part: `isoink figure --dvh`).
void draw_dvh_plot(cairo_t* cr, const DvhPlot& plot);

}  // namespace isoink
