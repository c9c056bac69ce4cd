// A small log–log scatter plot (cairo → PNG, atomic): error against time for a study, each point
// labelled, the Pareto front (no other point both faster and more accurate) joined and marked.
#pragma once

#include <string>
#include <vector>

namespace isoink {

struct PlotPoint {
    double x, y;  // both > 0 (log axes); non-positive values are drawn on the axis
    std::string label;
};

// Throws InputError when the file cannot be written.
void write_pareto_plot(const std::vector<PlotPoint>& points, const std::string& x_label,
                       const std::string& y_label, const std::string& title,
                       const std::string& path);

// Indices of the Pareto-optimal points (minimal x and y), by increasing x.
std::vector<std::size_t> pareto_front(const std::vector<PlotPoint>& points);

}  // namespace isoink
