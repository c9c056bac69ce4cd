#include "volume/finite_scan.h"

#include <bit>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "volume/finite_scan.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace isoink {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// A sample is NaN or infinite exactly when its exponent bits are all set. Four vectors per step
// OR their tests together (independent chains), then single vectors, then the last few samples
// one by one; nothing branches on the data until the end.
template <class T, class U>
bool AnyNonFinite(const T* samples, std::uint64_t n) {
    const hn::ScalableTag<U> du;
    const U exponent = sizeof(U) == 4 ? U(0x7f800000u) : U(0x7ff0000000000000ull);
    const auto e = hn::Set(du, exponent);
    const U* bits = reinterpret_cast<const U*>(samples);
    const std::uint64_t lanes = hn::Lanes(du);
    auto bad0 = hn::Zero(du), bad1 = bad0, bad2 = bad0, bad3 = bad0;
    auto test = [&](auto v) { return hn::VecFromMask(du, hn::Eq(hn::And(v, e), e)); };
    std::uint64_t i = 0;
    for (; i + 4 * lanes <= n; i += 4 * lanes) {
        bad0 = hn::Or(bad0, test(hn::LoadU(du, bits + i)));
        bad1 = hn::Or(bad1, test(hn::LoadU(du, bits + i + lanes)));
        bad2 = hn::Or(bad2, test(hn::LoadU(du, bits + i + 2 * lanes)));
        bad3 = hn::Or(bad3, test(hn::LoadU(du, bits + i + 3 * lanes)));
    }
    for (; i + lanes <= n; i += lanes) bad0 = hn::Or(bad0, test(hn::LoadU(du, bits + i)));
    bool bad =
        !hn::AllTrue(du, hn::Eq(hn::Or(hn::Or(bad0, bad1), hn::Or(bad2, bad3)), hn::Zero(du)));
    for (; i < n; ++i) bad |= (std::bit_cast<U>(samples[i]) & exponent) == exponent;
    return bad;
}

bool AnyNonFiniteFloat(const float* s, std::uint64_t n) {
    return AnyNonFinite<float, std::uint32_t>(s, n);
}
bool AnyNonFiniteDouble(const double* s, std::uint64_t n) {
    return AnyNonFinite<double, std::uint64_t>(s, n);
}

}  // namespace HWY_NAMESPACE
}  // namespace isoink
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace isoink {

HWY_EXPORT(AnyNonFiniteFloat);
HWY_EXPORT(AnyNonFiniteDouble);

bool any_non_finite(const float* samples, std::uint64_t n) {
    return HWY_DYNAMIC_DISPATCH(AnyNonFiniteFloat)(samples, n);
}
bool any_non_finite(const double* samples, std::uint64_t n) {
    return HWY_DYNAMIC_DISPATCH(AnyNonFiniteDouble)(samples, n);
}

}  // namespace isoink
#endif
