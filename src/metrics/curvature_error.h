// Curvature error at the stroke centres against a reference measurement of the same centres
// (the centres do not depend on the curvature kernel): mean relative error of k1 and k2 (each
// relative to max(|k_ref|, 1e-3 / mm), so flat points do not dominate) and the mean angle of e1
// (degrees, sign-free), over centres valid and non-umbilic in both.
#pragma once

#include "surface/curvature.h"

#include <vector>

namespace isoink {

struct CurvatureError {
    std::size_t compared = 0;  // centres valid and non-umbilic in both
    double k1 = 0.0, k2 = 0.0, e1_deg = 0.0;
};

// Throws InputError when the lists differ in length.
CurvatureError curvature_error(const std::vector<Curvature>& measured,
                               const std::vector<Curvature>& reference);
// Accumulates several surfaces' lists into one mean (lists of unequal length are skipped).
CurvatureError curvature_error(const std::vector<std::vector<Curvature>>& measured,
                               const std::vector<std::vector<Curvature>>& reference);

}  // namespace isoink
