// The trilinear interpolant of a cell along a ray segment, in SIMD lanes (one cell segment per
// lane, see CellSegment): what both packet_roots.cpp and packet_walk.cpp evaluate, with the
// operations of trilinear_roots.cpp's value_at in its order, so each lane has its bits.
// Highway's per-target header: include it after <hwy/highway.h>, outside any namespace, in a
// file compiled once per target (foreach_target.h).

#if defined(ISOINK_SURFACE_LANE_CELL_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef ISOINK_SURFACE_LANE_CELL_INL_H_
#undef ISOINK_SURFACE_LANE_CELL_INL_H_
#else
#define ISOINK_SURFACE_LANE_CELL_INL_H_
#endif

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace isoink {
namespace HWY_NAMESPACE {
namespace lane_cell {
namespace hn = hwy::HWY_NAMESPACE;

// value_at: the interpolant of corner values v (less the isovalue) at the point entry + s dir,
// clamped to the cell.
template <class V>
HWY_INLINE V value_at(const V* v, const V* entry, const V* dir, V s) {
    const hn::DFromV<V> d;
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
    V u[3];
    for (int a = 0; a < 3; ++a) {
        const V x = hn::Add(entry[a], hn::Mul(s, dir[a]));
        u[a] = hn::IfThenElse(hn::Lt(x, zero), zero, hn::IfThenElse(hn::Lt(one, x), one, x));
    }
    auto lerp = [](V a, V b, V t) { return hn::Add(a, hn::Mul(hn::Sub(b, a), t)); };
    const V x0 = lerp(v[0], v[1], u[0]), x4 = lerp(v[4], v[5], u[0]);
    const V x2 = lerp(v[2], v[3], u[0]), x6 = lerp(v[6], v[7], u[0]);
    const V y0 = lerp(x0, x2, u[1]), y1 = lerp(x4, x6, u[1]);
    return lerp(y0, y1, u[2]);
}

}  // namespace lane_cell
}  // namespace HWY_NAMESPACE
}  // namespace isoink
HWY_AFTER_NAMESPACE();

#endif
