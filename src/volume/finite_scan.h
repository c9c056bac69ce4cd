// Whether a run of float samples holds a NaN or an infinity: a SIMD pass over the exponent bits
// (Highway's dynamic dispatch picks SSE4, AVX2 or AVX-512), fast enough to run on each chunk of
// a file right after it is read, while the chunk is still in cache.
#pragma once

#include <cstdint>

namespace isoink {

bool any_non_finite(const float* samples, std::uint64_t n);
bool any_non_finite(const double* samples, std::uint64_t n);

}  // namespace isoink
