#include "volume/volume_stats.h"

#include "core/memory.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

namespace isoink {
namespace {

constexpr double percents[] = {1.0, 5.0, 25.0, 50.0, 75.0, 95.0, 99.0};

// The rank (0-based, in ascending order) of percentile p among n samples.
std::uint64_t rank_of(double p, std::uint64_t n) {
    return std::min(n - 1, std::uint64_t(std::llround(p / 100.0 * double(n - 1))));
}

// Samples of 8 and 16 bits: a histogram over every value the type holds, one pass.
template <class T>
void percentiles_by_histogram(const T* s, std::uint64_t n, VolumeStats& st) {
    constexpr std::int64_t lo = std::numeric_limits<T>::min();
    constexpr std::size_t bins = std::size_t(std::int64_t(std::numeric_limits<T>::max()) - lo + 1);
    std::vector<std::uint64_t> count(bins, 0);
    for (std::uint64_t i = 0; i < n; ++i) ++count[std::size_t(std::int64_t(s[i]) - lo)];
    std::uint64_t below = 0;
    std::size_t bin = 0;
    for (double p : percents) {
        const std::uint64_t r = rank_of(p, n);
        while (below + count[bin] <= r) below += count[bin++];
        st.percentiles.emplace_back(p, double(std::int64_t(bin) + lo));
    }
}

// Wider samples: selection on a copy in the samples' own type, each percentile's rank found by
// nth_element in the part above the previous one (expected O(n) in all).
template <class T>
void percentiles_by_selection(const T* s, std::uint64_t n, VolumeStats& st,
                              const std::string& what) {
    check_allocation(n * sizeof(T), what + " percentiles");
    std::vector<T> copy(s, s + n);
    auto from = copy.begin();
    for (double p : percents) {
        const auto at = copy.begin() + std::ptrdiff_t(rank_of(p, n));
        std::nth_element(from, at, copy.end());
        st.percentiles.emplace_back(p, double(*at));
        from = at;
    }
}

}  // namespace

VolumeStats compute_stats(const Volume& volume) {
    VolumeStats st;
    const std::uint64_t n = volume.grid().voxel_count();
    if (n == 0) return st;
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        double lo = double(s[0]), hi = double(s[0]), sum = 0.0;
        for (std::uint64_t i = 0; i < n; ++i) {
            const double v = double(s[i]);
            lo = std::min(lo, v);
            hi = std::max(hi, v);
            sum += v;
        }
        st.min = lo;
        st.max = hi;
        st.mean = sum / double(n);
        if constexpr (std::is_integral_v<T> && sizeof(T) <= 2)
            percentiles_by_histogram(s, n, st);
        else
            percentiles_by_selection(s, n, st, volume.source);
        return 0;
    });
    st.percentile_samples = n;
    return st;
}

}  // namespace isoink
