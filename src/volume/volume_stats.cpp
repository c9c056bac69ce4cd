#include "volume/volume_stats.h"

#include "core/memory.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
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

// Wider samples (32-bit integers, float, double): an order-preserving unsigned key per sample, a
// histogram of its top 16 bits in one parallel pass, then the samples of the few bins that hold a
// percentile's rank gathered and selected among. Counts and selection do not depend on the order
// threads see samples in, so the answer is the same at any thread count; only the candidate bins
// are copied, never the whole volume.
template <class T>
void percentiles_by_key_histogram(const T* s, std::uint64_t n, VolumeStats& st,
                                  const std::string& what) {
    using Key = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
    constexpr int shift = int(8 * sizeof(Key)) - 16;
    auto bin_of = [](T v) {
        Key k;
        std::memcpy(&k, &v, sizeof k);
        const Key sign = Key(1) << (8 * sizeof(Key) - 1);
        if constexpr (std::is_floating_point_v<T>)
            k = (k & sign) ? Key(~k) : Key(k | sign);  // sign and magnitude
        else if constexpr (std::is_signed_v<T>)
            k ^= sign;  // two's complement
        return std::size_t(k >> shift);
    };
    constexpr std::size_t bins = 1 << 16;
    tbb::enumerable_thread_specific<std::vector<std::uint64_t>> local(
        [] { return std::vector<std::uint64_t>(bins, 0); });
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, n, 1 << 16), [&](const auto& r) {
        auto& c = local.local();
        for (std::uint64_t i = r.begin(); i != r.end(); ++i) ++c[bin_of(s[i])];
    });
    std::vector<std::uint64_t> count(bins, 0);
    for (const auto& c : local)
        for (std::size_t b = 0; b < bins; ++b) count[b] += c[b];
    // The bin and the rank inside it of each percentile.
    std::vector<std::pair<std::size_t, std::uint64_t>> where;
    std::uint64_t below = 0;
    std::size_t bin = 0;
    for (double p : percents) {
        const std::uint64_t r = rank_of(p, n);
        while (below + count[bin] <= r) below += count[bin++];
        where.emplace_back(bin, r - below);
    }
    std::vector<std::size_t> wanted;
    for (const auto& w : where)
        if (std::find(wanted.begin(), wanted.end(), w.first) == wanted.end())
            wanted.push_back(w.first);
    std::uint64_t held = 0;
    for (std::size_t b : wanted) held += count[b];
    check_allocation(held * sizeof(T), what + " percentiles");
    std::vector<std::vector<T>> candidates(wanted.size());
    for (std::size_t k = 0; k < wanted.size(); ++k) candidates[k].reserve(count[wanted[k]]);
    tbb::enumerable_thread_specific<std::vector<std::vector<T>>> gathered(
        [&] { return std::vector<std::vector<T>>(wanted.size()); });
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, n, 1 << 16), [&](const auto& r) {
        auto& g = gathered.local();
        for (std::uint64_t i = r.begin(); i != r.end(); ++i) {
            const std::size_t b = bin_of(s[i]);
            for (std::size_t k = 0; k < wanted.size(); ++k)
                if (wanted[k] == b) g[k].push_back(s[i]);
        }
    });
    for (auto& g : gathered)
        for (std::size_t k = 0; k < wanted.size(); ++k)
            candidates[k].insert(candidates[k].end(), g[k].begin(), g[k].end());
    for (std::size_t i = 0; i < where.size(); ++i) {
        const std::size_t k =
            std::size_t(std::find(wanted.begin(), wanted.end(), where[i].first) - wanted.begin());
        auto& c = candidates[k];
        const auto at = c.begin() + std::ptrdiff_t(where[i].second);
        std::nth_element(c.begin(), at, c.end());
        st.percentiles.emplace_back(percents[i], double(*at));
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
        // Range and sum in fixed chunks, summed in chunk order: the same bits at any thread count.
        constexpr std::uint64_t chunk = 1 << 16;
        const std::uint64_t chunks = (n + chunk - 1) / chunk;
        std::vector<double> part_lo(chunks), part_hi(chunks), part_sum(chunks);
        tbb::parallel_for(std::uint64_t(0), chunks, [&](std::uint64_t c) {
            const std::uint64_t end = std::min(n, (c + 1) * chunk);
            double l = double(s[c * chunk]), h = l, sum = 0.0;
            for (std::uint64_t i = c * chunk; i < end; ++i) {
                const double v = double(s[i]);
                l = std::min(l, v);
                h = std::max(h, v);
                sum += v;
            }
            part_lo[c] = l;
            part_hi[c] = h;
            part_sum[c] = sum;
        });
        double lo = part_lo[0], hi = part_hi[0], sum = 0.0;
        for (std::uint64_t c = 0; c < chunks; ++c) {
            lo = std::min(lo, part_lo[c]);
            hi = std::max(hi, part_hi[c]);
            sum += part_sum[c];
        }
        st.min = lo;
        st.max = hi;
        st.mean = sum / double(n);
        if constexpr (std::is_integral_v<T> && sizeof(T) <= 2)
            percentiles_by_histogram(s, n, st);
        else
            percentiles_by_key_histogram(s, n, st, volume.source);
        return 0;
    });
    st.percentile_samples = n;
    return st;
}

}  // namespace isoink
