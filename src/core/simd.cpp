#include "core/simd.h"

#include "core/error.h"

#include <hwy/highway.h>
#include <hwy/targets.h>

#include <cstdint>
#include <cstdlib>

namespace isoink {
namespace {

// Highway's x86 targets from best to worst, with our names. AVX3 is AVX-512 (F, VL, DQ, BW);
// HWY_AVX3_DL is a superset dispatch treats as the same family here.
struct Target {
    std::int64_t bits;
    const char* key;
};
constexpr std::int64_t scalar_bits = HWY_EMU128 | HWY_SCALAR;
const Target targets[] = {
    {HWY_AVX3_DL | HWY_AVX3, "avx512"},
    {HWY_AVX2, "avx2"},
    {HWY_SSE4 | HWY_SSSE3, "sse4"},
    {scalar_bits, "scalar"},
};

std::string current_limit = "best";  // what limit_simd was last given

std::string name_of(std::int64_t bits) {
    for (const Target& t : targets)
        if (bits & t.bits) return t.key;
    return hwy::TargetName(bits);
}

}  // namespace

std::string simd_target() {
    const std::int64_t supported = hwy::SupportedTargets() & HWY_TARGETS;
    return name_of(supported & -supported);  // the lowest bit is the best target
}

std::vector<std::string> simd_targets_available() {
    std::vector<std::string> out;
    hwy::DisableTargets(0);
    const std::int64_t supported = hwy::SupportedTargets() & HWY_TARGETS;
    limit_simd(current_limit);
    for (const Target& t : targets)
        if (supported & t.bits) out.push_back(t.key);
    return out;
}

void limit_simd(const std::string& name) {
    std::int64_t disabled = 0;
    for (const Target& t : targets) {
        if (name == "best" || name == t.key) {
            if (name != "best") {
                hwy::DisableTargets(0);
                if (!(hwy::SupportedTargets() & HWY_TARGETS & t.bits))
                    throw UsageError("SIMD instruction set '" + name +
                                     "' is not available on this CPU (it has: " +
                                     name_of(hwy::SupportedTargets() & HWY_TARGETS) + " at best)");
            }
            // The scalar family stays enabled (dispatch must always have a target); so does the
            // static one, which Highway keeps whatever is disabled.
            hwy::DisableTargets(disabled & ~scalar_bits);
            if (name == "scalar") hwy::DisableTargets(~scalar_bits);
            current_limit = name;
            return;
        }
        disabled |= t.bits;
    }
    throw UsageError("unknown SIMD instruction set '" + name +
                     "'; expected avx512, avx2, sse4, scalar or best");
}

void limit_simd_from_environment() {
    const char* v = std::getenv("ISOINK_SIMD");
    if (!v || !*v) return;
    try {
        limit_simd(v);
    } catch (const UsageError& e) {
        throw UsageError(std::string("ISOINK_SIMD: ") + e.what());
    }
}

}  // namespace isoink
