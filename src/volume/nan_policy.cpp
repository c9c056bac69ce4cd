// Non-finite samples: refused by default, or replaced by a value the user names.
#include "core/error.h"
#include "volume/finite_scan.h"
#include "volume/load_volume.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace isoink {
namespace {

// In fixed chunks, in parallel: the count and the first bad sample do not depend on the
// thread count. A chunk is read sample by sample only when it holds a bad one.
template <class T>
std::uint64_t scan(Volume& volume, const NanPolicy& policy) {
    T* s = volume.samples<T>();
    const std::uint64_t n = volume.grid().voxel_count();
    constexpr std::uint64_t chunk = 1 << 16;
    const std::uint64_t chunks = (n + chunk - 1) / chunk;
    std::vector<std::uint64_t> count(chunks, 0), first_in(chunks, 0);
    tbb::parallel_for(std::uint64_t(0), chunks, [&](std::uint64_t c) {
        const std::uint64_t end = std::min(n, (c + 1) * chunk);
        if (!any_non_finite(s + c * chunk, end - c * chunk)) return;
        for (std::uint64_t i = c * chunk; i < end; ++i) {
            if (std::isfinite(s[i])) continue;
            if (count[c]++ == 0) first_in[c] = i;
            if (policy.replace) s[i] = T(policy.replacement);
        }
    });
    std::uint64_t bad = 0, first = 0;
    for (std::uint64_t c = 0; c < chunks; ++c) {
        if (count[c] && bad == 0) first = first_in[c];
        bad += count[c];
    }
    if (bad && !policy.replace) {
        const ivec3 d = volume.dims();
        const std::uint64_t i = first % d.x, j = (first / d.x) % d.y,
                            k = first / (std::uint64_t(d.x) * d.y);
        throw InputError(volume.source + ": " + std::to_string(bad) +
                         " samples are NaN or infinite (first at voxel " + std::to_string(i) + "," +
                         std::to_string(j) + "," + std::to_string(k) +
                         "); expected finite values, or set \"nan\": <value> on the volume to "
                         "replace them");
    }
    return bad;
}

}  // namespace

std::uint64_t apply_nan_policy(Volume& volume, const NanPolicy& policy) {
    if (!std::isfinite(policy.replacement))
        throw InputError(volume.source + ": the NaN replacement value must be finite");
    if (volume.known_finite) return 0;  // the reader tested each chunk as it read it
    if (volume.type() == SampleType::float32) return scan<float>(volume, policy);
    if (volume.type() == SampleType::float64) return scan<double>(volume, policy);
    return 0;
}

}  // namespace isoink
