#include "io/srgb8.h"

#include "core/color.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

namespace isoink {
namespace {

constexpr int buckets = 4096;

struct Srgb8Table {
    // step[k]: the least q ∈ [0, 1] whose byte is at least k (k = 1 … 255); step[256] = +∞.
    std::array<double, 257> step{};
    // first[b]: the byte of b / buckets, where the count for q in bucket b starts.
    std::array<std::uint8_t, buckets + 1> first{};

    Srgb8Table() {
        step[0] = 0.0;
        for (int k = 1; k <= 255; ++k) {
            // Non-negative doubles order as their bit patterns: bisect on those.
            std::uint64_t lo = std::bit_cast<std::uint64_t>(step[k - 1]);
            std::uint64_t hi = std::bit_cast<std::uint64_t>(1.0);
            while (lo < hi) {
                const std::uint64_t mid = lo + (hi - lo) / 2;
                if (srgb8_reference(std::bit_cast<double>(mid)) >= k)
                    hi = mid;
                else
                    lo = mid + 1;
            }
            step[k] = std::bit_cast<double>(lo);
        }
        step[256] = INFINITY;
        for (int b = 0; b <= buckets; ++b) first[b] = srgb8_reference(double(b) / buckets);
    }
};

const Srgb8Table& table() {
    static const Srgb8Table t;
    return t;
}

}  // namespace

std::uint8_t srgb8_reference(double q) {
    q = std::clamp(q, 0.0, 1.0);
    return std::uint8_t(std::lround(255.0 * double(float(linear_to_srgb(q)))));
}

std::uint8_t srgb8_encode(double q) {
    if (!(q > 0.0)) return 0;
    if (q >= 1.0) return 255;
    const Srgb8Table& t = table();
    // q / buckets's byte is a lower bound (the function does not decrease); step up from it.
    int k = t.first[std::size_t(q * buckets)];
    while (q >= t.step[std::size_t(k) + 1]) ++k;
    return std::uint8_t(k);
}

}  // namespace isoink
