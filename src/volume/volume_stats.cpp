#include "volume/volume_stats.h"

#include <algorithm>
#include <cmath>

namespace isoink {

VolumeStats compute_stats(const Volume& volume) {
    VolumeStats st;
    const std::uint64_t n = volume.grid().voxel_count();
    if (n == 0) return st;
    const std::uint64_t cap = std::uint64_t(1) << 22;
    const std::uint64_t stride = (n + cap - 1) / cap;
    std::vector<double> subset;
    subset.reserve(n / stride + 1);
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        double lo = double(s[0]), hi = double(s[0]), sum = 0.0;
        for (std::uint64_t i = 0; i < n; ++i) {
            const double v = double(s[i]);
            lo = std::min(lo, v);
            hi = std::max(hi, v);
            sum += v;
            if (i % stride == 0) subset.push_back(v);
        }
        st.min = lo;
        st.max = hi;
        st.mean = sum / double(n);
        return 0;
    });
    std::sort(subset.begin(), subset.end());
    st.percentile_samples = subset.size();
    for (double p : {1.0, 5.0, 25.0, 50.0, 75.0, 95.0, 99.0}) {
        const std::size_t idx =
            std::min(subset.size() - 1, std::size_t(std::llround(p / 100.0 * (subset.size() - 1))));
        st.percentiles.emplace_back(p, subset[idx]);
    }
    return st;
}

}  // namespace isoink
