// compute_stats against brute force: every percentile is the sample of its rank in the sorted
// samples, for the histogram path (8 and 16 bits, signed too) and the selection path.
#include "volume/volume_stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace isoink {
namespace {

template <class T>
void check_type(SampleType type, double lo, double hi) {
    Grid g;
    g.dims = ivec3(37, 23, 19);
    Volume v(g, type);
    T* s = v.samples<T>();
    std::uint64_t state = 5;
    const std::uint64_t n = g.voxel_count();
    for (std::uint64_t i = 0; i < n; ++i) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        const double u = double(state >> 11) / 9007199254740992.0;
        // Skewed, with repeats, so ranks fall inside runs of equal values.
        s[i] = T(std::floor(lo + (hi - lo) * u * u));
    }
    std::vector<double> sorted(s, s + n);
    std::sort(sorted.begin(), sorted.end());
    const VolumeStats st = compute_stats(v);
    EXPECT_EQ(st.percentile_samples, n);
    ASSERT_EQ(st.percentiles.size(), 7u);
    for (const auto& [p, value] : st.percentiles) {
        const std::size_t rank =
            std::min<std::size_t>(n - 1, std::size_t(std::llround(p / 100.0 * double(n - 1))));
        EXPECT_EQ(value, sorted[rank]) << sample_type_name(type) << " " << p;
    }
    EXPECT_EQ(st.min, sorted.front());
    EXPECT_EQ(st.max, sorted.back());
}

TEST(VolumeStats, PercentilesAreTheSamplesOfTheirRank) {
    check_type<std::uint8_t>(SampleType::uint8, 0, 255);
    check_type<std::int8_t>(SampleType::int8, -128, 127);
    check_type<std::uint16_t>(SampleType::uint16, 0, 65535);
    check_type<std::int16_t>(SampleType::int16, -1024, 3071);
    check_type<std::int32_t>(SampleType::int32, -100000, 100000);
    check_type<float>(SampleType::float32, -3.5, 90.25);
    check_type<double>(SampleType::float64, 0.0, 1.0);
}

TEST(VolumeStats, OneSampleAndAConstantVolume) {
    Grid g;
    g.dims = ivec3(1);
    Volume one(g, SampleType::float32);
    one.set_value(0, 0, 0, 4.5);
    for (const auto& [p, value] : compute_stats(one).percentiles) EXPECT_EQ(value, 4.5) << p;
    g.dims = ivec3(8);
    Volume flat(g, SampleType::int16);
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) flat.set_value(i, j, k, -7);
    for (const auto& [p, value] : compute_stats(flat).percentiles) EXPECT_EQ(value, -7.0) << p;
}

}  // namespace
}  // namespace isoink
