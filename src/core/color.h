// sRGB's transfer function: display values (what a PNG holds, what DICOM's ROI Display Color and
// a CT window give) to linear light (what the film holds) and back.
#pragma once

#include <cmath>

namespace isoink {

// sRGB encoding of a linear value in [0, 1].
inline double linear_to_srgb(double v) {
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

// The linear value of an sRGB-encoded one in [0, 1].
inline double srgb_to_linear(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

}  // namespace isoink
