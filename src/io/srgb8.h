// 8-bit sRGB encoding of linear values without a pow per channel: the 255 linear values at which
// the encoded byte steps up, found once, by bisection over the doubles, from the very function
// the byte is defined by, lround(255 · float(linear_to_srgb(q))). Since that function does not
// decrease, counting the steps below q gives its byte exactly.
#pragma once

#include <cstdint>

namespace isoink {

// The byte of a linear value q ∈ [0, 1] (values outside are clamped; NaN gives 0): equal to
// lround(255.0 * double(float(linear_to_srgb(q)))) for every q.
std::uint8_t srgb8_encode(double q);

// The defining function, for tests and for building the table.
std::uint8_t srgb8_reference(double q);

}  // namespace isoink
