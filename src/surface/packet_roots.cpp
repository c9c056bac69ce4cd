#include "surface/packet_roots.h"

#include "surface/trilinear_roots.h"

#include <algorithm>
#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "surface/packet_roots.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
// clang-format off: a per-target header, after Highway's
#include "surface/lane_cell-inl.h"
// clang-format on

HWY_BEFORE_NAMESPACE();
namespace isoink {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

// One chunk of Lanes(d) cells of the packet, from lane `base`. The comments name the lines of
// trilinear_roots.cpp each step mirrors.
struct Chunk {
    D d;
    V v[8], e[3], dir[3], s_max;
    V c0, c1, c2, c3;

    Chunk(const CellPacket& p, int base) {
        for (int n = 0; n < 8; ++n) v[n] = hn::Load(d, p.v[n] + base);
        for (int a = 0; a < 3; ++a) {
            e[a] = hn::Load(d, p.entry[a] + base);
            dir[a] = hn::Load(d, p.dir[a] + base);
        }
        s_max = hn::Load(d, p.s_max + base);
    }
    // A chunk of brackets: their cells and cubics.
    Chunk(const BracketPacket& p, int base) : Chunk(p.cells, base) {
        c0 = hn::Load(d, p.c[0] + base);
        c1 = hn::Load(d, p.c[1] + base);
        c2 = hn::Load(d, p.c[2] + base);
        c3 = hn::Load(d, p.c[3] + base);
    }

    // value_at: the trilinear interpolant at the clamped point entry + s dir.
    V value_at(V s) const { return lane_cell::value_at(v, e, dir, s); }

    V cubic(V s) const {
        return hn::Add(hn::Mul(hn::Add(hn::Mul(hn::Add(hn::Mul(c3, s), c2), s), c1), s), c0);
    }
    V cubic_slope(V s) const {
        const V t = hn::Add(hn::Mul(hn::Mul(hn::Set(d, 3.0), c3), s), hn::Mul(hn::Set(d, 2.0), c2));
        return hn::Add(hn::Mul(t, s), c1);
    }

    // cell_cubic: each corner weight's three linear factors (a + b s), summed corner by corner in
    // the scalar order.
    void coefficients() {
        const V one = hn::Set(d, 1.0);
        V lo_a[3], lo_b[3];
        for (int a = 0; a < 3; ++a) {
            lo_a[a] = hn::Sub(one, e[a]);
            lo_b[a] = hn::Neg(dir[a]);
        }
        c0 = c1 = c2 = c3 = hn::Zero(d);
        for (int n = 0; n < 8; ++n) {
            const V ax = (n & 1) ? e[0] : lo_a[0], bx = (n & 1) ? dir[0] : lo_b[0];
            const V ay = (n & 2) ? e[1] : lo_a[1], by = (n & 2) ? dir[1] : lo_b[1];
            const V az = (n & 4) ? e[2] : lo_a[2], bz = (n & 4) ? dir[2] : lo_b[2];
            const V w = v[n];
            c0 = hn::Add(c0, hn::Mul(hn::Mul(hn::Mul(w, ax), ay), az));
            c3 = hn::Add(c3, hn::Mul(hn::Mul(hn::Mul(w, bx), by), bz));
            const V s1 =
                hn::Add(hn::Add(hn::Mul(hn::Mul(bx, ay), az), hn::Mul(hn::Mul(ax, by), az)),
                        hn::Mul(hn::Mul(ax, ay), bz));
            const V s2 =
                hn::Add(hn::Add(hn::Mul(hn::Mul(ax, by), bz), hn::Mul(hn::Mul(bx, ay), bz)),
                        hn::Mul(hn::Mul(bx, by), az));
            c1 = hn::Add(c1, hn::Mul(w, s1));
            c2 = hn::Add(c2, hn::Mul(w, s2));
        }
    }

    // refine: Newton steps kept inside [lo, hi] (bisection when a step would leave it), each
    // lane of `act` until its own bracket or step is within the tolerance, at most 60 steps.
    V refine(M act, V lo, V hi, M lo_positive) const {
        const V half = hn::Set(d, 0.5), zero = hn::Zero(d);
        const V tol = hn::Mul(hn::Set(d, 1e-12), hn::Max(s_max, hn::Set(d, 1e-300)));
        V s = hn::Mul(half, hn::Add(lo, hi));
        act = hn::And(act, hn::Gt(hn::Sub(hi, lo), tol));
        for (int it = 0; it < 60 && !hn::AllFalse(d, act); ++it) {
            const M nonneg = hn::Ge(value_at(s), zero);
            // (value ≥ 0) == lo_positive: the root lies above s.
            const M above = hn::Not(hn::Xor(nonneg, lo_positive));
            lo = hn::IfThenElse(hn::And(act, above), s, lo);
            hi = hn::IfThenElse(hn::AndNot(above, act), s, hi);
            const V slope = cubic_slope(s);
            const M flat = hn::Eq(slope, zero);
            const V next =
                hn::Sub(s, hn::Div(cubic(s), hn::IfThenElse(flat, hn::Set(d, 1.0), slope)));
            // A step within the tolerance is the answer wherever it lands; else a step inside
            // the bracket is taken, and anything else bisects.
            const M done = hn::AndNot(flat, hn::Le(hn::Abs(hn::Sub(next, s)), tol));
            const M inside = hn::AndNot(flat, hn::And(hn::Gt(next, lo), hn::Lt(next, hi)));
            const M step = hn::And(act, hn::Or(done, inside));
            const M bisect = hn::AndNot(step, act);
            s = hn::IfThenElse(bisect, hn::Mul(half, hn::Add(lo, hi)), s);
            s = hn::IfThenElse(step, next, s);
            act = hn::AndNot(done, act);
            act = hn::And(act, hn::Gt(hn::Sub(hi, lo), tol));
        }
        return hn::IfThenElse(hn::Lt(s, lo), lo, hn::IfThenElse(hn::Lt(hi, s), hi, s));
    }
};

// Per lane, `yes` where m holds, else `no`.
HWY_INLINE M select(M m, M yes, M no) { return hn::Or(hn::And(m, yes), hn::AndNot(m, no)); }

// What cell_roots finds before it refines: each lane's count of roots, and for each of its
// roots (slot 0, 1, 2, nearest first) the bracket [lo, hi] with the side at lo, and whether the
// field rises through it; `pos` the side at the exit.
struct Brackets {
    V count;
    V lo[3], hi[3];
    M lo_positive[3], rising[3];
    M pos;
};

Brackets FindBrackets(Chunk& k, const CellPacket& p, int base, const std::uint8_t* positive_in) {
    const D d;
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
    const int lanes = int(hn::Lanes(d));
    double in_pos[packet_cells];
    for (int i = 0; i < lanes; ++i) in_pos[i] = positive_in[base + i] ? 1.0 : 0.0;
    M pos = hn::Gt(hn::LoadU(d, in_pos), hn::Set(d, 0.5));
    // cell_roots: corners on one side give no root inside, or the entry crossing.
    M any_pos = hn::Ge(k.v[0], zero), any_neg = hn::Lt(k.v[0], zero);
    for (int n = 1; n < 8; ++n) {
        any_pos = hn::Or(any_pos, hn::Ge(k.v[n], zero));
        any_neg = hn::Or(any_neg, hn::Lt(k.v[n], zero));
    }
    // Lanes past the packet's count hold no cell: they find nothing.
    const M valid = hn::FirstN(d, std::size_t(std::max(0, p.count - base)));
    const M mixed = hn::And(valid, hn::And(any_pos, any_neg));
    const M entry_flip = hn::And(valid, hn::AndNot(mixed, hn::Xor(pos, any_pos)));
    const M none = hn::FirstN(d, 0);
    // The entry crossing is a root at 0 (a bracket of zero width, never refined).
    Brackets b{hn::IfThenElseZero(entry_flip, one),
               {zero, zero, zero},
               {zero, zero, zero},
               {none, none, none},
               {hn::And(entry_flip, any_pos), none, none},
               none};
    pos = select(mixed, pos, any_pos);
    M live = mixed;
    k.c0 = k.c1 = k.c2 = k.c3 = zero;
    if (!hn::AllFalse(d, live)) {
        k.coefficients();
        // The Bernstein bound: all four coefficients clearly on the carried side, no root.
        const V h = k.s_max, a1 = hn::Mul(k.c1, h), a2 = hn::Mul(hn::Mul(k.c2, h), h);
        const V a3 = hn::Mul(hn::Mul(hn::Mul(k.c3, h), h), h);
        const V three = hn::Set(d, 3.0);
        const V b1 = hn::Add(k.c0, hn::Div(a1, three));
        const V b2 = hn::Add(k.c0, hn::Div(hn::Add(hn::Mul(hn::Set(d, 2.0), a1), a2), three));
        const V b3 = hn::Add(hn::Add(hn::Add(k.c0, a1), a2), a3);
        V scale = zero;
        for (int n = 0; n < 8; ++n) scale = hn::Max(scale, hn::Abs(k.v[n]));
        const V m = hn::Mul(hn::Set(d, 1e-9), scale);
        const V lo = hn::Min(hn::Min(k.c0, b1), hn::Min(b2, b3));
        const V hi = hn::Max(hn::Max(k.c0, b1), hn::Max(b2, b3));
        const M clear = select(pos, hn::Gt(lo, m), hn::Lt(hi, hn::Neg(m)));
        live = hn::AndNot(clear, live);
    }
    if (!hn::AllFalse(d, live)) {
        // derivative_roots: 3 c3 s² + 2 c2 s + c1 inside (0, s_max), ascending.
        const V a = hn::Mul(hn::Set(d, 3.0), k.c3), bb = hn::Mul(hn::Set(d, 2.0), k.c2), cc = k.c1;
        const V abs_a_s = hn::Mul(hn::Abs(a), k.s_max);
        const V scale = hn::Add(abs_a_s, hn::Abs(bb));
        const M linear = hn::Le(
            abs_a_s, hn::Mul(hn::Set(d, 1e-14), hn::Add(scale, hn::Div(hn::Abs(cc), k.s_max))));
        const M b_nonzero = hn::Ne(bb, zero);
        const V safe_b = hn::IfThenElse(b_nonzero, bb, one);
        const V r_lin = hn::Div(hn::Neg(cc), safe_b);
        const V disc = hn::Sub(hn::Mul(bb, bb), hn::Mul(hn::Mul(hn::Set(d, 4.0), a), cc));
        const M real = hn::Ge(disc, zero);
        const V root_disc = hn::Sqrt(hn::IfThenElse(real, disc, zero));
        const V q = hn::Mul(hn::Set(d, -0.5), hn::Add(bb, hn::CopySign(root_disc, bb)));
        const M q_nonzero = hn::Ne(q, zero);
        const V safe_a = hn::IfThenElse(hn::Eq(a, zero), one, a);
        const V r_q0 = hn::Div(q, safe_a);
        const V r_q1 = hn::Div(cc, hn::IfThenElse(q_nonzero, q, one));
        // Candidates as the scalar code lists them: r0 (and r1) with their existence.
        const V r0 = hn::IfThenElse(linear, r_lin, r_q0);
        const M has0 = select(linear, b_nonzero, real);
        const M has1 = hn::AndNot(linear, hn::And(real, q_nonzero));
        auto usable = [&](V r, M has) {
            // r > 0, r < s_max and finite (a NaN fails the comparisons; an infinity the second
            // or the first).
            return hn::And(has, hn::And(hn::Gt(r, zero), hn::Lt(r, k.s_max)));
        };
        const M ok0 = usable(r0, has0), ok1 = usable(r_q1, has1);
        const M both = hn::And(ok0, ok1);
        const V first = hn::IfThenElse(both, hn::Min(r0, r_q1), hn::IfThenElse(ok0, r0, r_q1));
        const V second = hn::Max(r0, r_q1);
        const M has_first = hn::Or(ok0, ok1);
        // The breaks in order, each a masked step over every lane: the first root, the second,
        // s_max. At each, the sign by the robust form; a change is a root in [a, b], in the
        // lane's next slot.
        V at = zero;
        const V breaks[3] = {first, second, k.s_max};
        const M where[3] = {hn::And(live, has_first), hn::And(live, both), live};
        for (int j = 0; j < 3; ++j) {
            const M act = where[j];
            if (hn::AllFalse(d, act)) continue;
            const V b_at = breaks[j];
            const M b_pos = hn::Ge(k.value_at(b_at), zero);
            const M change = hn::And(act, hn::Xor(b_pos, pos));
            if (!hn::AllFalse(d, change)) {
                for (int slot = 0; slot < 3; ++slot) {
                    const M here = hn::And(change, hn::Eq(b.count, hn::Set(d, double(slot))));
                    b.lo[slot] = hn::IfThenElse(here, at, b.lo[slot]);
                    b.hi[slot] = hn::IfThenElse(here, b_at, b.hi[slot]);
                    b.lo_positive[slot] = select(here, pos, b.lo_positive[slot]);
                    b.rising[slot] = select(here, b_pos, b.rising[slot]);
                }
                b.count = hn::Add(b.count, hn::IfThenElseZero(change, one));
                pos = select(change, b_pos, pos);
            }
            at = hn::IfThenElse(act, b_at, at);
        }
    }
    b.pos = pos;
    return b;
}

// Stores a chunk's count, rising flags and exit sides.
void StoreCounts(const Brackets& b, int base, std::uint8_t* count,
                 std::uint8_t (*rising)[packet_cells], std::uint8_t* positive_out) {
    const D d;
    const V one = hn::Set(d, 1.0);
    const int lanes = int(hn::Lanes(d));
    double tmp[packet_cells];
    hn::StoreU(b.count, d, tmp);
    for (int i = 0; i < lanes; ++i) count[base + i] = std::uint8_t(tmp[i]);
    for (int slot = 0; slot < 3; ++slot) {
        hn::StoreU(hn::IfThenElseZero(b.rising[slot], one), d, tmp);
        for (int i = 0; i < lanes; ++i) rising[slot][base + i] = tmp[i] > 0.5;
    }
    hn::StoreU(hn::IfThenElseZero(b.pos, one), d, tmp);
    for (int i = 0; i < lanes; ++i) positive_out[base + i] = tmp[i] > 0.5;
}

void RootsChunk(const CellPacket& p, int base, std::uint8_t* positive_io, PacketRoots& out) {
    const D d;
    Chunk k(p, base);
    const Brackets b = FindBrackets(k, p, base, positive_io);
    // Each slot's roots refined together: refine is each lane's own, so the order of the
    // searches does not change a root.
    for (int slot = 0; slot < 3; ++slot) {
        // (The entry crossing's bracket has no width: refine gives back its end, 0.)
        const M has = hn::Gt(b.count, hn::Set(d, double(slot)));
        const V r = hn::AllFalse(d, has)
                        ? hn::Zero(d)
                        : k.refine(has, b.lo[slot], b.hi[slot], b.lo_positive[slot]);
        hn::StoreU(hn::IfThenElseZero(has, r), d, out.roots[slot] + base);
    }
    StoreCounts(b, base, out.count, out.rising, positive_io);
}

void BracketsChunk(const CellPacket& p, int base, std::uint8_t* positive_io, PacketBrackets& out) {
    const D d;
    Chunk k(p, base);
    const Brackets b = FindBrackets(k, p, base, positive_io);
    const V one = hn::Set(d, 1.0);
    for (int slot = 0; slot < 3; ++slot) {
        hn::StoreU(b.lo[slot], d, out.lo[slot] + base);
        hn::StoreU(b.hi[slot], d, out.hi[slot] + base);
        hn::StoreU(hn::IfThenElseZero(b.lo_positive[slot], one), d, out.lo_positive[slot] + base);
    }
    hn::StoreU(k.c0, d, out.c[0] + base);
    hn::StoreU(k.c1, d, out.c[1] + base);
    hn::StoreU(k.c2, d, out.c[2] + base);
    hn::StoreU(k.c3, d, out.c[3] + base);
    StoreCounts(b, base, out.count, out.rising, positive_io);
}

void PacketCellBrackets(const CellPacket& cells, std::uint8_t* positive, PacketBrackets& out) {
    const int lanes = int(hn::Lanes(D()));
    for (int base = 0; base < cells.count; base += lanes) BracketsChunk(cells, base, positive, out);
}

void PacketRefine(const BracketPacket& p, double* roots) {
    const D d;
    const int lanes = int(hn::Lanes(d));
    for (int base = 0; base < p.cells.count; base += lanes) {
        const Chunk k(p, base);
        const M valid = hn::FirstN(d, std::size_t(p.cells.count - base));
        const M lo_positive = hn::Gt(hn::Load(d, p.lo_positive + base), hn::Set(d, 0.5));
        const V lo = hn::Load(d, p.lo + base), hi = hn::Load(d, p.hi + base);
        hn::StoreU(k.refine(valid, lo, hi, lo_positive), d, roots + base);
    }
}

void PacketCellRoots(const CellPacket& cells, std::uint8_t* positive, PacketRoots& out) {
    const int lanes = int(hn::Lanes(D()));
    for (int base = 0; base < cells.count; base += lanes) RootsChunk(cells, base, positive, out);
}

}  // namespace HWY_NAMESPACE
}  // namespace isoink
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace isoink {

HWY_EXPORT(PacketCellRoots);
HWY_EXPORT(PacketCellBrackets);
HWY_EXPORT(PacketRefine);

// Below this many cells the lanes cost more than they save: the scalar function lane by lane
// (measured on the bench still: 1.19× one ray at a time with every packet in lanes, 1.25× from
// four cells up; bench/README.md).
constexpr int simd_from = 4;

// A few cells: lane by lane with the scalar function itself (the same answers).
void scalar_lanes(const CellPacket& cells, std::uint8_t* positive, PacketRoots& out) {
    for (int i = 0; i < cells.count; ++i) {
        CellSegment seg;
        for (int n = 0; n < 8; ++n) seg.v[n] = cells.v[n][i];
        for (int a = 0; a < 3; ++a) {
            seg.entry[a] = cells.entry[a][i];
            seg.dir[a] = cells.dir[a][i];
        }
        seg.s_max = cells.s_max[i];
        bool side = positive[i] != 0;
        double roots[3];
        bool rising[3];
        const int n = cell_roots(seg, side, roots, rising);
        positive[i] = side;
        out.count[i] = std::uint8_t(n);
        for (int k = 0; k < 3; ++k) {
            out.roots[k][i] = k < n ? roots[k] : 0.0;
            out.rising[k][i] = k < n && rising[k];
        }
    }
}

void packet_cell_roots(const CellPacket& cells, std::uint8_t positive[packet_cells],
                       PacketRoots& out) {
    std::uint8_t kept[packet_cells];
    std::memcpy(kept, positive, sizeof kept);
    if (cells.count < simd_from)
        scalar_lanes(cells, positive, out);
    else
        HWY_DYNAMIC_DISPATCH(PacketCellRoots)(cells, positive, out);
    // The last chunk may run past `count`: those lanes' answers are not anyone's.
    for (int i = cells.count; i < packet_cells; ++i) {
        positive[i] = kept[i];
        out.count[i] = 0;
        for (int slot = 0; slot < 3; ++slot) {
            out.roots[slot][i] = 0.0;
            out.rising[slot][i] = 0;
        }
    }
}

void packet_cell_brackets(const CellPacket& cells, std::uint8_t positive[packet_cells],
                          PacketBrackets& out) {
    HWY_DYNAMIC_DISPATCH(PacketCellBrackets)(cells, positive, out);
}

void packet_refine(const BracketPacket& brackets, double roots[packet_cells]) {
    HWY_DYNAMIC_DISPATCH(PacketRefine)(brackets, roots);
}

}  // namespace isoink
#endif
