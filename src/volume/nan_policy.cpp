// Non-finite samples: refused by default, or replaced by a value the user names.
#include "core/error.h"
#include "volume/load_volume.h"

#include <cmath>

namespace isoink {
namespace {

template <class T>
std::uint64_t scan(Volume& volume, const NanPolicy& policy) {
    T* s = volume.samples<T>();
    const std::uint64_t n = volume.grid().voxel_count();
    std::uint64_t bad = 0, first = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
        if (std::isfinite(s[i])) continue;
        if (bad++ == 0) first = i;
        if (policy.replace) s[i] = T(policy.replacement);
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
    if (volume.type() == SampleType::float32) return scan<float>(volume, policy);
    if (volume.type() == SampleType::float64) return scan<double>(volume, policy);
    return 0;
}

}  // namespace isoink
