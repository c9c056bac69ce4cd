#include "metrics/curvature_error.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace isoink {
namespace {

// Sums (not means) over one list.
void accumulate(const std::vector<Curvature>& b, const std::vector<Curvature>& a,
                CurvatureError& e) {
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (!a[i].valid || !b[i].valid || a[i].umbilic || b[i].umbilic) continue;
        e.k1 += std::abs(b[i].k1 - a[i].k1) / std::max(std::abs(a[i].k1), 1e-3);
        e.k2 += std::abs(b[i].k2 - a[i].k2) / std::max(std::abs(a[i].k2), 1e-3);
        e.e1_deg += std::atan2(glm::length(glm::cross(a[i].e1, b[i].e1)),
                               std::abs(glm::dot(a[i].e1, b[i].e1))) *
                    180.0 / std::numbers::pi;
        ++e.compared;
    }
}

void to_means(CurvatureError& e) {
    if (!e.compared) return;
    e.k1 /= double(e.compared);
    e.k2 /= double(e.compared);
    e.e1_deg /= double(e.compared);
}

}  // namespace

CurvatureError curvature_error(const std::vector<Curvature>& measured,
                               const std::vector<Curvature>& reference) {
    if (measured.size() != reference.size())
        throw InputError("curvature error: " + std::to_string(measured.size()) +
                         " measured centres against " + std::to_string(reference.size()) +
                         " reference centres");
    CurvatureError e;
    accumulate(measured, reference, e);
    to_means(e);
    return e;
}

CurvatureError curvature_error(const std::vector<std::vector<Curvature>>& measured,
                               const std::vector<std::vector<Curvature>>& reference) {
    CurvatureError e;
    for (std::size_t s = 0; s < measured.size() && s < reference.size(); ++s)
        if (measured[s].size() == reference[s].size()) accumulate(measured[s], reference[s], e);
    to_means(e);
    return e;
}

}  // namespace isoink
