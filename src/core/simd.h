// Which SIMD instruction set the vectorised loops run on. One baseline x86-64 binary holds each
// loop compiled for SSE4, AVX2 and AVX-512 (Google Highway's dynamic dispatch) and picks the best
// the CPU has on first use; ISOINK_SIMD (or limit_simd) caps it, to measure each instruction set
// or to compare the vector paths with the scalar ones.
#pragma once

#include <string>
#include <vector>

namespace isoink {

// The instruction set dispatch uses now: "avx512", "avx2", "sse4" or "scalar" (Highway's
// emulated 128-bit target, or its scalar one).
std::string simd_target();
// Every instruction set this CPU can run, best first, whatever the cap.
std::vector<std::string> simd_targets_available();
// Caps dispatch at `name` (one of "avx512", "avx2", "sse4", "scalar", or "best" to lift the cap).
// Throws UsageError naming the choices for any other name, or for one this CPU lacks. The cap is
// the process's: set it (and call simd_targets_available) only while nothing else runs.
void limit_simd(const std::string& name);
// Applies ISOINK_SIMD when it is set (what `isoink` does at start-up); its errors name the
// variable.
void limit_simd_from_environment();

}  // namespace isoink
