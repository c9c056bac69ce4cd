#include "surface/packet_walk.h"

#include "surface/dda.h"
#include "surface/packet_roots.h"
#include "surface/skip_map.h"
#include "volume/voxel_view.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "surface/packet_walk.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
// clang-format off: a per-target header, after Highway's
#include "surface/lane_cell-inl.h"
// clang-format on

#ifndef ISOINK_SURFACE_PACKET_WALK_COMPRESS_TABLE
#define ISOINK_SURFACE_PACKET_WALK_COMPRESS_TABLE
namespace isoink {
// For each mask of up to 8 lanes, its lanes in order and then the others: the permutation that
// compresses a vector (Highway 1.0's Compress of 64-bit lanes copies its own table to the stack
// at every call).
struct CompressTable {
    std::int64_t lanes[256][8];
};
constexpr CompressTable make_compress_table() {
    CompressTable t{};
    for (int m = 0; m < 256; ++m) {
        int k = 0;
        for (int i = 0; i < 8; ++i)
            if (m & (1 << i)) t.lanes[m][k++] = i;
        for (int i = 0; i < 8; ++i)
            if (!(m & (1 << i))) t.lanes[m][k++] = i;
    }
    return t;
}
inline constexpr CompressTable compress_table = make_compress_table();
}  // namespace isoink
#endif

HWY_BEFORE_NAMESPACE();
namespace isoink {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

constexpr int B = Macrocells::block_cells;
constexpr int L = packet_rays;

// std::min and std::max to the bit (which operand a tie returns, so the sign of a zero too).
HWY_INLINE V min_of(V a, V b) { return hn::IfThenElse(hn::Lt(b, a), b, a); }
HWY_INLINE V max_of(V a, V b) { return hn::IfThenElse(hn::Lt(a, b), b, a); }

// A lane's small non-negative integer held in a double (below 2^52), as an unsigned integer:
// added to 2^52 its bits are 2^52's with the integer in the mantissa. Two operations, where
// ConvertTo guards against overflow with several more.
HWY_INLINE hn::Vec<hn::RebindToUnsigned<D>> exact_index(V x) {
    const D d;
    const hn::RebindToUnsigned<D> du;
    return hn::Xor(hn::BitCast(du, hn::Add(x, hn::Set(d, 0x1p52))),
                   hn::Set(du, 0x4330000000000000ull));
}

// And back: an unsigned integer below 2^52 as a double, exactly.
HWY_INLINE V exact_double(hn::Vec<hn::RebindToUnsigned<D>> n) {
    const D d;
    const hn::RebindToUnsigned<D> du;
    return hn::Sub(hn::BitCast(d, hn::Or(n, hn::Set(du, 0x4330000000000000ull))),
                   hn::Set(d, 0x1p52));
}

// The nearest exit of a DDA (Dda::axis: ties to x, then y) in each lane: which axis, and when.
struct Exit {
    M axis[3];
    V t;
};
HWY_INLINE Exit nearest_exit_of(const V* t) {
    const V t0 = t[0], t1 = t[1], t2 = t[2];
    const M le01 = hn::Le(t0, t1), le02 = hn::Le(t0, t2), le12 = hn::Le(t1, t2);
    Exit e;
    e.axis[0] = hn::And(le01, le02);
    e.axis[1] = hn::AndNot(le01, le12);
    e.axis[2] = hn::Not(hn::Or(e.axis[0], e.axis[1]));
    e.t = hn::IfThenElse(e.axis[0], t0, hn::IfThenElse(e.axis[1], t1, t2));
    return e;
}
HWY_INLINE Exit nearest_exit(const double (*t_next)[L]) {
    const D d;
    const V t[3] = {hn::Load(d, t_next[0]), hn::Load(d, t_next[1]), hn::Load(d, t_next[2])};
    return nearest_exit_of(t);
}

// Dda::exit_time for cells of edge `size`: the time the ray leaves cell k along an axis.
HWY_INLINE V exit_time(V k, V o, V inv, V step, double size) {
    const D d;
    const V zero = hn::Zero(d);
    const V plane = hn::IfThenElse(hn::Gt(step, zero), hn::Add(k, hn::Set(d, 1.0)), k);
    const V t = hn::Mul(hn::Sub(hn::Mul(plane, hn::Set(d, size)), o), inv);
    return hn::IfThenElse(hn::Eq(step, zero), hn::Set(d, walk::inf), t);
}

// The walk of a list of queries through the lanes, every level in the lanes: at the macrocell
// level the macrocell's word (distance, side, mask) gathered, a visit's one-sided test or its
// entry into the cells (Dda::start in the lanes), the step; at the cell level the nearest exit,
// the mask's bits gathered, the one-sided test, the step (over a whole cube of one-sided cells
// where the mask gives one: leap_cells, the one-cell steps' end to the bit, which the one ray
// walk takes cell by cell). Lane by lane only what is rare: a leap over a cube of empty
// macrocells (walk::leap_cube), a crossing, the corners of a mixed cell — whose roots are found
// with the other lanes' at once — and a new query.
template <class T>
class LaneWalk {
public:
    LaneWalk(const PacketWalkInput& in, std::span<RayQuery> rays, CrossingCounters& counters)
        : in_(in), view_(*in.volume), rays_(rays), counters_(counters) {
        const ivec3 nb = in.blocks->blocks(), cells = in.volume->dims() - 1;
        for (int a = 0; a < 3; ++a) {
            blocks_hi_[a] = nb[a] - 1;
            cells_[a] = double(cells[a]);
        }
        blocks_x_ = double(nb.x);
        blocks_y_ = double(nb.y);
    }

    // Every query through the lanes: a lane whose walk is over takes the next query at the top
    // of the next step, so the lanes stay full while queries remain.
    void run() {
        const D d;
        const int lanes = int(hn::Lanes(d));
        for (int i = 0; i < L; ++i) {
            live_[i] = in_cell_[i] = pos_[i] = word_[i] = 0.0;
            tcell_[i] = tb_[i] = tblk_[i] = t1_[i] = 0.0;
            for (int a = 0; a < 3; ++a) {
                o_[a][i] = d_[a][i] = inv_[a][i] = step_[a][i] = 0.0;
                cc_[a][i] = ct_[a][i] = lo_[a][i] = hi_[a][i] = bc_[a][i] = bt_[a][i] = 0.0;
            }
        }
        start_lanes();
        for (;;) {
            if (next_ < rays_.size())
                for (int i = 0; i < lanes; ++i)
                    while (live_[i] == 0.0 && next_ < rays_.size()) {
                        if (pending_[i] > 0) flush();
                        start_lane(i, next_++);
                    }
            if (hn::AllFalse(d, live())) break;
            // Each lane meets at most one one-sided region per step (an empty macrocell, or a
            // cell its mask passes), and then may go on to the next macrocell: both in one
            // pass over the lanes of the two levels, in that order.
            const M none = hn::FirstN(d, 0);
            Step step{none, none, none, hn::Zero(d)};
            block_events(step);
            cell_events(step);
            if (!hn::AllFalse(d, step.enter)) {
                alignas(64) double t[L];
                hn::Store(step.t, d, t);
                enter_one_sided(step.enter, step.side, t);
            }
            advance_blocks(hn::And(step.advance, live()));
        }
        flush();
        while (refining_.cells.count > 0) refine();
    }

private:
    // What a step leaves for its end: the lanes entering a one-sided region (on which side, at
    // what time), and those going on to the next macrocell.
    struct Step {
        M enter, side, advance;
        V t;
    };

    M live() const {
        const D d;
        return hn::Gt(hn::Load(d, live_), hn::Zero(d));
    }
    M in_cell() const {
        const D d;
        return hn::Gt(hn::Load(d, in_cell_), hn::Zero(d));
    }
    // The lanes of m, one at a time, in ascending order.
    template <class F>
    static void each(M m, F&& f) {
        const D d;
        std::uint8_t bits[8] = {};
        hn::StoreMaskBits(d, m, bits);  // lanes ≤ 8: one byte
        for (unsigned b = bits[0]; b != 0; b &= b - 1) f(__builtin_ctz(b));
    }

    void start_lane(int i, std::size_t query) {
        RayQuery& q = rays_[query];
        q.found = 0;
        if (q.hits.empty() ||
            !walk::to_index_ray(*in_.volume, in_.world_to_index, q.ray, q.t_min, q.t_max, ray_[i]))
            return;
        query_[i] = query;
        pending_[i] = 0;
        in_cell_[i] = 0.0;
        const walk::IndexRay& r = ray_[i];
        pos_[i] = view_.value(r.o + r.t0 * r.d) - in_.isovalue >= 0.0 ? 1.0 : 0.0;
        walk::Dda g(r.o, r.d, B);
        g.start(r.t0, ivec3(0), in_.blocks->blocks() - 1);
        tblk_[i] = r.t0;
        t1_[i] = r.t1;
        for (int a = 0; a < 3; ++a) {
            o_[a][i] = g.o[a];
            d_[a][i] = g.d[a];
            inv_[a][i] = g.inv[a];
            step_[a][i] = double(g.step[a]);
            bc_[a][i] = double(g.c[a]);
            bt_[a][i] = g.t_next[a];
        }
        live_[i] = 1.0;
    }

    // start_lane for the first queries, one per lane, all at once: walk::to_index_ray (the ray
    // into index space, clipped to the lattice and its span), the side at its entry (the
    // trilinear value: VoxelView::value's cell and weights) and Dda::start over the macrocells,
    // each in the lanes with the scalar code's operations in its order. A query whose ray misses
    // the lattice leaves its lane free for the next.
    void start_lanes() {
        const D d;
        const std::size_t lanes = hn::Lanes(d), n = std::min(lanes, rays_.size());
        const Grid& grid = in_.volume->grid();
        const ivec3 dims = in_.volume->dims();
        if (dims.x < 2 || dims.y < 2 || dims.z < 2) {
            for (std::size_t i = 0; i < n; ++i) rays_[i].found = 0;
            next_ = n;
            return;
        }
        alignas(64) double from[3][L] = {}, dir[3][L] = {}, t_min[L] = {}, t_max[L] = {};
        alignas(64) double wanted[L] = {};
        for (std::size_t i = 0; i < n; ++i) {
            RayQuery& q = rays_[i];
            q.found = 0;
            const vec3 rel = q.ray.origin - grid.origin;
            for (int a = 0; a < 3; ++a) {
                from[a][i] = rel[a];
                dir[a][i] = q.ray.dir[a];
            }
            t_min[i] = q.t_min;
            t_max[i] = q.t_max;
            wanted[i] = q.hits.empty() ? 0.0 : 1.0;
        }
        next_ = n;
        const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
        // w2i * v, glm's order: (m[0] x + m[1] y) + m[2] z.
        const mat3& m = in_.world_to_index;
        V o[3], dv[3];
        auto to_index = [&](const double(*v)[L], V* out) {
            const V x = hn::Load(d, v[0]), y = hn::Load(d, v[1]), z = hn::Load(d, v[2]);
            for (int r = 0; r < 3; ++r)
                out[r] = hn::Add(
                    hn::Add(hn::Mul(hn::Set(d, m[0][r]), x), hn::Mul(hn::Set(d, m[1][r]), y)),
                    hn::Mul(hn::Set(d, m[2][r]), z));
        };
        to_index(from, o);
        to_index(dir, dv);
        // clip_ray_to_box over [0, dims − 1]: an axis the ray runs along rejects an origin
        // outside it; the others narrow [t0, t1] (a failure on any axis is final).
        V t0 = hn::Load(d, t_min), t1 = hn::Load(d, t_max);
        M ok = hn::And(hn::FirstN(d, n), hn::Gt(hn::Load(d, wanted), zero));
        for (int a = 0; a < 3; ++a) {
            const V lo = zero, hi = hn::Set(d, double(dims[a] - 1));
            const M along = hn::Eq(dv[a], zero);
            ok = hn::AndNot(hn::And(along, hn::Or(hn::Lt(o[a], lo), hn::Gt(o[a], hi))), ok);
            const V inv = hn::Div(one, dv[a]);
            V a0 = hn::Mul(hn::Sub(lo, o[a]), inv), a1 = hn::Mul(hn::Sub(hi, o[a]), inv);
            const M swap = hn::Gt(a0, a1);
            const V s0 = hn::IfThenElse(swap, a1, a0), s1 = hn::IfThenElse(swap, a0, a1);
            const M across = hn::Not(along);
            t0 = hn::IfThenElse(hn::And(across, hn::Gt(s0, t0)), s0, t0);
            t1 = hn::IfThenElse(hn::And(across, hn::Lt(s1, t1)), s1, t1);
            ok = hn::AndNot(hn::And(across, hn::Gt(t0, t1)), ok);
        }
        if (hn::AllFalse(d, ok)) return;
        // The side at the entry: VoxelView::locate's cell and weights, the corners lane by lane.
        V u[3];
        alignas(64) double cell[3][L];
        for (int a = 0; a < 3; ++a) {
            const V p = hn::Add(o[a], hn::Mul(t0, dv[a]));
            const V top = hn::Set(d, double(dims[a] - 1));
            const V lo = hn::IfThenElse(hn::Gt(p, zero), p, zero);
            const V x = hn::IfThenElse(hn::Lt(lo, top), lo, top);
            const V c = min_of(hn::Floor(x), hn::Set(d, double(dims[a] - 2)));
            u[a] = hn::Sub(x, c);
            hn::Store(c, d, cell[a]);
        }
        alignas(64) double corner[8][L] = {};
        each(ok, [&](int i) {
            double v[8];
            view_.cell(ivec3(int(cell[0][i]), int(cell[1][i]), int(cell[2][i])), v);
            for (int k = 0; k < 8; ++k) corner[k][i] = v[k];
        });
        auto lerp = [](V a, V b, V t) { return hn::Add(a, hn::Mul(hn::Sub(b, a), t)); };
        V c[8];
        for (int k = 0; k < 8; ++k) c[k] = hn::Load(d, corner[k]);
        const V x0 = lerp(c[0], c[1], u[0]), x4 = lerp(c[4], c[5], u[0]);
        const V x2 = lerp(c[2], c[3], u[0]), x6 = lerp(c[6], c[7], u[0]);
        const V value = lerp(lerp(x0, x2, u[1]), lerp(x4, x6, u[1]), u[2]);
        const M positive = hn::Ge(hn::Sub(value, hn::Set(d, in_.isovalue)), zero);
        // Dda(o, d, B) and its start at t0 over the macrocells.
        const ivec3 nb = in_.blocks->blocks();
        const V size = hn::Set(d, double(B));
        for (int a = 0; a < 3; ++a) {
            const V inv = hn::Div(one, dv[a]);
            const V step = hn::IfThenElse(hn::Gt(dv[a], zero), one,
                                          hn::IfThenElseZero(hn::Lt(dv[a], zero), hn::Neg(one)));
            const V p = hn::Add(o[a], hn::Mul(t0, dv[a]));
            V k = hn::Floor(hn::Div(p, size));
            k = hn::IfThenElse(hn::And(hn::Lt(dv[a], zero), hn::Eq(hn::Mul(k, size), p)),
                               hn::Sub(k, one), k);
            const V hi = hn::Set(d, double(nb[a] - 1));
            k = hn::IfThenElse(hn::Lt(k, zero), zero, hn::IfThenElse(hn::Lt(hi, k), hi, k));
            hn::Store(hn::IfThenElseZero(ok, o[a]), d, o_[a]);
            hn::Store(hn::IfThenElseZero(ok, dv[a]), d, d_[a]);
            hn::Store(hn::IfThenElseZero(ok, inv), d, inv_[a]);
            hn::Store(hn::IfThenElseZero(ok, step), d, step_[a]);
            hn::Store(hn::IfThenElseZero(ok, k), d, bc_[a]);
            hn::Store(hn::IfThenElseZero(ok, exit_time(k, o[a], inv, step, B)), d, bt_[a]);
        }
        hn::Store(hn::IfThenElseZero(ok, t0), d, tblk_);
        hn::Store(hn::IfThenElseZero(ok, t1), d, t1_);
        hn::Store(hn::IfThenElseZero(hn::And(ok, positive), one), d, pos_);
        hn::Store(hn::IfThenElseZero(ok, one), d, live_);
        each(ok, [&](int i) {
            query_[i] = std::size_t(i);
            pending_[i] = 0;
            walk::IndexRay& r = ray_[i];
            r.o = vec3(o_[0][i], o_[1][i], o_[2][i]);
            r.d = vec3(d_[0][i], d_[1][i], d_[2][i]);
            r.t0 = tblk_[i];
            r.t1 = t1_[i];
        });
    }

    // A crossing at t of a query's index-space ray o + t d; false when its hits are full (the
    // walk of its lane is over).
    bool add_hit(std::size_t query, const vec3& o, const vec3& dir, double t, bool rising) {
        RayQuery& q = rays_[query];
        SurfaceHit& h = q.hits[std::size_t(q.found++)];
        h.t_world = t;
        h.p_index = o + t * dir;
        h.rising = rising;
        return q.found < int(q.hits.size());
    }
    bool add_hit(int i, double t, bool rising) {
        return add_hit(query_[i], ray_[i].o, ray_[i].d, t, rising);
    }
    void stop(int i) { live_[i] = in_cell_[i] = 0.0; }

    // Whether lane i's roots in one more mixed cell can wait: its hits cannot fill before they
    // are found (each cell holds at most 3), so its walk would not have ended there.
    bool can_defer(int i) const {
        const RayQuery& q = rays_[query_[i]];
        return q.found + 3 * (pending_[i] + 1) < int(q.hits.size());
    }

    // The waiting cells' brackets, packet_cells at a time (every waiting cell, or while a full
    // packet waits): each root takes its place in its query's hits (in the order the cells were
    // met: a lane's cells wait in its order, and nothing else adds to a lane's hits while it has
    // cells waiting), and its bracket joins refining_, which gives the time and point.
    void flush(bool all = true) {
        const D d;
        const int lanes = int(hn::Lanes(d));
        WaitingCells& w = waiting_;
        while (w.count >= (all ? 1 : packet_cells)) {
            const int n = std::min(w.count, packet_cells), rest = w.count - n;
            w.cells.count = n;
            std::uint8_t side[packet_cells] = {};
            for (int k = 0; k < n; ++k) side[k] = w.side[k] != 0.0;
            PacketBrackets b;
            packet_cell_brackets(w.cells, side, b);
            // Each cell's hits, in order: the first of them, and their counts as doubles.
            alignas(64) double count[packet_cells] = {};
            SurfaceHit* first[packet_cells];
            for (int k = 0; k < n; ++k) {
                --pending_[int(w.lane[k])];
                RayQuery& q = rays_[std::size_t(w.query[k])];
                first[k] = q.hits.data() + q.found;
                q.found += b.count[k];
                for (int j = 0; j < b.count[k]; ++j) first[k][j].rising = b.rising[j][k];
                count[k] = double(b.count[k]);
            }
            // The j-th roots of the cells that have one, compressed into refining_.
            BracketPacket& r = refining_;
            for (int j = 0; j < 3; ++j)
                for (int base = 0; base < n; base += lanes) {
                    const M m = hn::And(hn::FirstN(d, std::size_t(n - base)),
                                        hn::Gt(hn::Load(d, count + base), hn::Set(d, double(j))));
                    if (hn::AllFalse(d, m)) continue;
                    const auto order = compression(m);
                    const int at = r.cells.count;
                    auto put = [&](const double* from, double* to) HWY_ATTR {
                        hn::StoreU(hn::TableLookupLanes(hn::Load(d, from + base), order), d,
                                   to + at);
                    };
                    for (int k = 0; k < 8; ++k) put(w.cells.v[k], r.cells.v[k]);
                    for (int a = 0; a < 3; ++a) {
                        put(w.cells.entry[a], r.cells.entry[a]);
                        put(w.cells.dir[a], r.cells.dir[a]);
                        put(w.o[a], refining_o_[a]);
                    }
                    put(w.cells.s_max, r.cells.s_max);
                    put(w.t, refining_t_);
                    for (int k = 0; k < 4; ++k) put(b.c[k], r.c[k]);
                    put(b.lo[j], r.lo);
                    put(b.hi[j], r.hi);
                    put(b.lo_positive[j], r.lo_positive);
                    int slot = at;
                    each(m, [&](int i) { refining_hit_[slot++] = first[base + i] + j; });
                    r.cells.count = slot;
                    if (r.cells.count >= packet_cells) refine();
                }
            // The rest (fewer than packet_cells) to the front.
            auto keep = [&](double* col) { to_front(col, n, rest); };
            for (int k = 0; k < 8; ++k) keep(w.cells.v[k]);
            for (int a = 0; a < 3; ++a) {
                keep(w.cells.entry[a]);
                keep(w.cells.dir[a]);
                keep(w.o[a]);
            }
            keep(w.cells.s_max);
            keep(w.side);
            keep(w.t);
            keep(w.query);
            keep(w.lane);
            w.count = rest;
        }
        w.cells.count = w.count;
    }

    // A queue's column after its first n entries are taken: the next `rest` moved to the front
    // (whole vectors: the columns have packet_room entries).
    static void to_front(double* col, int n, int rest) {
        const D d;
        const int lanes = int(hn::Lanes(d));
        for (int k = 0; k < rest; k += lanes) hn::StoreU(hn::LoadU(d, col + n + k), d, col + k);
    }

    // The first packet_cells waiting brackets' roots (or all, when fewer wait), together: each
    // hit's time and point.
    void refine() {
        BracketPacket& r = refining_;
        const int total = r.cells.count, n = std::min(total, packet_cells), rest = total - n;
        if (n == 0) return;
        r.cells.count = n;
        alignas(64) double roots[packet_cells];
        packet_refine(r, roots);
        for (int k = 0; k < n; ++k) {
            SurfaceHit& h = *refining_hit_[k];
            h.t_world = refining_t_[k] + roots[k];
            const vec3 o(refining_o_[0][k], refining_o_[1][k], refining_o_[2][k]);
            const vec3 dir(r.cells.dir[0][k], r.cells.dir[1][k], r.cells.dir[2][k]);
            h.p_index = o + h.t_world * dir;
        }
        auto keep = [&](double* col) { to_front(col, n, rest); };
        for (int k = 0; k < 8; ++k) keep(r.cells.v[k]);
        for (int a = 0; a < 3; ++a) {
            keep(r.cells.entry[a]);
            keep(r.cells.dir[a]);
            keep(refining_o_[a]);
        }
        keep(r.cells.s_max);
        keep(refining_t_);
        for (int k = 0; k < 4; ++k) keep(r.c[k]);
        keep(r.lo);
        keep(r.hi);
        keep(r.lo_positive);
        for (int k = 0; k < rest; ++k) refining_hit_[k] = refining_hit_[n + k];
        r.cells.count = rest;
    }

    // Per lane, `yes` where m holds, else `no`.
    static M select(M m, M yes, M no) { return hn::Or(hn::And(m, yes), hn::AndNot(m, no)); }

    // The lanes of m enter a region all on one side (`side`) at time t: those whose carried side
    // is the other cross at t (lane by lane, as rare), and all carry `side` on.
    void enter_one_sided(M m, M side, const double* t) {
        const D d;
        const M positive = hn::Gt(hn::Load(d, pos_), hn::Zero(d));
        const M flip = hn::And(m, hn::Xor(side, positive));
        const M now = hn::Or(hn::And(m, side), hn::AndNot(m, positive));
        hn::Store(hn::IfThenElseZero(now, hn::Set(d, 1.0)), d, pos_);
        if (hn::AllFalse(d, flip)) return;
        each(flip, [&](int i) {
            if (pending_[i] > 0) flush();
        });
        each(flip, [&](int i) {
            if (!add_hit(i, t[i], pos_[i] != 0.0)) stop(i);
        });
    }

    // One step at the macrocell level for each lane there (walk_leaping's loop body).
    void block_events(Step& step) {
        const D d;
        const hn::RebindToUnsigned<D> du;
        const hn::RebindToSigned<D> di;
        const M here = hn::AndNot(in_cell(), live());
        if (hn::AllFalse(d, here)) return;
        V bc[3];
        for (int a = 0; a < 3; ++a) bc[a] = hn::Load(d, bc_[a]);
        const V linear = hn::Add(
            bc[0],
            hn::Mul(hn::Set(d, blocks_x_), hn::Add(bc[1], hn::Mul(hn::Set(d, blocks_y_), bc[2]))));
        const auto word =
            hn::GatherIndex(du, in_.skip->block_words(),
                            hn::BitCast(di, exact_index(hn::IfThenElseZero(here, linear))));
        const V distance = exact_double(hn::And(word, hn::Set(du, 0xff)));
        const M above = hn::RebindMask(
            d, hn::Eq(hn::And(hn::ShiftRight<8>(word), hn::Set(du, 1)), hn::Set(du, 1)));
        const V mask = exact_double(hn::ShiftRight<32>(word));
        const M leap = hn::And(here, hn::Ge(distance, hn::Set(d, 2.0)));
        const M visit = hn::AndNot(leap, here);
        if (!hn::AllFalse(d, leap)) leap_lanes(leap, hn::Sub(distance, hn::Set(d, 1.0)));
        if (hn::AllFalse(d, visit)) return;
        counters_.blocks += hn::CountTrue(d, visit);
        const Exit e = nearest_exit(bt_);
        const V tblk = hn::Load(d, tblk_);
        const V t_exit = max_of(tblk, min_of(e.t, hn::Load(d, t1_)));
        const M spans = hn::And(visit, hn::Eq(distance, hn::Zero(d)));
        const M empty = hn::AndNot(spans, visit);
        // A spanning macrocell: its cells from tblk to t_exit (Dda::start with cells of 1).
        if (!hn::AllFalse(d, spans)) {
            const V eight = hn::Set(d, double(B)), one = hn::Set(d, 1.0);
            for (int a = 0; a < 3; ++a) {
                const V lo = hn::Mul(bc[a], eight);
                const V hi = hn::Sub(min_of(hn::Add(lo, eight), hn::Set(d, cells_[a])), one);
                const V o = hn::Load(d, o_[a]), dir = hn::Load(d, d_[a]);
                const V p = hn::Add(o, hn::Mul(tblk, dir));
                V c = hn::Floor(p);
                c = hn::IfThenElse(hn::And(hn::Lt(dir, hn::Zero(d)), hn::Eq(c, p)), hn::Sub(c, one),
                                   c);
                c = hn::IfThenElse(hn::Lt(c, lo), lo, hn::IfThenElse(hn::Lt(hi, c), hi, c));
                const V t = exit_time(c, o, hn::Load(d, inv_[a]), hn::Load(d, step_[a]), 1.0);
                hn::Store(hn::IfThenElse(spans, lo, hn::Load(d, lo_[a])), d, lo_[a]);
                hn::Store(hn::IfThenElse(spans, hi, hn::Load(d, hi_[a])), d, hi_[a]);
                hn::Store(hn::IfThenElse(spans, c, hn::Load(d, cc_[a])), d, cc_[a]);
                hn::Store(hn::IfThenElse(spans, t, hn::Load(d, ct_[a])), d, ct_[a]);
            }
            hn::Store(hn::IfThenElse(spans, hn::Mul(mask, hn::Set(d, 4.0 * B)), hn::Load(d, word_)),
                      d, word_);
            hn::Store(hn::IfThenElse(spans, tblk, hn::Load(d, tcell_)), d, tcell_);
            hn::Store(hn::IfThenElse(spans, t_exit, hn::Load(d, tb_)), d, tb_);
            hn::Store(hn::IfThenElse(spans, one, hn::Load(d, in_cell_)), d, in_cell_);
        }
        // An empty one: its side carried across, and on to the next.
        counters_.blocks_skipped += hn::CountTrue(d, empty);
        step.enter = empty;
        step.side = above;
        step.t = tblk;
        step.advance = empty;
    }

    // walk::leap_cube in the lanes of m, each over its cube of radius r: out through the
    // nearest far face, into the cell whose planes bracket that time on the other axes (the
    // estimate from the position corrected by masked steps, as the scalar loops do), or the
    // end of the lane's walk.
    void leap_lanes(M m, V r) {
        const D d;
        const V zero = hn::Zero(d), size = hn::Set(d, double(B));
        const std::size_t n = hn::CountTrue(d, m);
        counters_.leaps += n;
        counters_.blocks += n;
        counters_.blocks_skipped += n;
        V o[3], dir[3], inv[3], step[3], c[3], far[3];
        for (int a = 0; a < 3; ++a) {
            o[a] = hn::Load(d, o_[a]);
            dir[a] = hn::Load(d, d_[a]);
            inv[a] = hn::Load(d, inv_[a]);
            step[a] = hn::Load(d, step_[a]);
            c[a] = hn::Load(d, bc_[a]);
            far[a] = exit_time(hn::Add(c[a], hn::Mul(step[a], r)), o[a], inv[a], step[a], B);
        }
        const Exit e = nearest_exit_of(far);
        const M ended = hn::And(m, hn::Ge(e.t, hn::Load(d, t1_)));
        m = hn::AndNot(ended, m);
        const V t_exit = max_of(hn::Load(d, tblk_), e.t);
        for (int a = 0; a < 3; ++a) {
            const M axis = hn::AndNot(hn::Or(e.axis[a], hn::Eq(step[a], zero)), m);
            if (hn::AllFalse(d, axis)) continue;
            const V first = c[a], last = hn::Add(c[a], hn::Mul(step[a], r));
            const M up = hn::Gt(step[a], zero);
            const V lo = hn::IfThenElse(up, first, last), hi = hn::IfThenElse(up, last, first);
            V k = hn::Floor(hn::Div(hn::Add(o[a], hn::Mul(t_exit, dir[a])), size));
            k = hn::IfThenElse(hn::Lt(k, lo), lo, hn::IfThenElse(hn::Lt(hi, k), hi, k));
            for (M more = axis;;) {
                more =
                    hn::And(more, hn::And(hn::Ne(k, last),
                                          hn::Lt(exit_time(k, o[a], inv[a], step[a], B), t_exit)));
                if (hn::AllFalse(d, more)) break;
                k = hn::IfThenElse(more, hn::Add(k, step[a]), k);
            }
            for (M more = axis;;) {
                const V back = hn::Sub(k, step[a]);
                more = hn::And(more,
                               hn::And(hn::Ne(k, first),
                                       hn::Ge(exit_time(back, o[a], inv[a], step[a], B), t_exit)));
                if (hn::AllFalse(d, more)) break;
                k = hn::IfThenElse(more, back, k);
            }
            c[a] = hn::IfThenElse(axis, k, c[a]);
        }
        M outside = hn::FirstN(d, 0);
        for (int a = 0; a < 3; ++a) {
            const M out = hn::And(m, e.axis[a]);
            c[a] = hn::IfThenElse(out, hn::Add(c[a], hn::Mul(step[a], hn::Add(r, hn::Set(d, 1.0)))),
                                  c[a]);
            outside = hn::Or(outside, hn::Or(hn::Lt(c[a], zero),
                                             hn::Gt(c[a], hn::Set(d, double(blocks_hi_[a])))));
        }
        outside = hn::And(m, outside);
        m = hn::AndNot(outside, m);
        for (int a = 0; a < 3; ++a) {
            hn::Store(hn::IfThenElse(m, c[a], hn::Load(d, bc_[a])), d, bc_[a]);
            hn::Store(
                hn::IfThenElse(m, exit_time(c[a], o[a], inv[a], step[a], B), hn::Load(d, bt_[a])),
                d, bt_[a]);
        }
        hn::Store(hn::IfThenElse(m, t_exit, hn::Load(d, tblk_)), d, tblk_);
        const M done = hn::Or(ended, outside);
        if (!hn::AllFalse(d, done)) each(done, [&](int i) { stop(i); });
    }

    // After a visit, the lanes of m go on to the next macrocell, or end their walk.
    void advance_blocks(M m) {
        const D d;
        if (hn::AllFalse(d, m)) return;
        const Exit e = nearest_exit(bt_);
        const V t1 = hn::Load(d, t1_);
        const M ended = hn::And(m, hn::Ge(e.t, t1));
        const M moving = hn::AndNot(ended, m);
        const V tblk = hn::Load(d, tblk_);
        hn::Store(hn::IfThenElse(moving, max_of(tblk, min_of(e.t, t1)), tblk), d, tblk_);
        M out = hn::FirstN(d, 0);
        V c[3];
        for (int a = 0; a < 3; ++a) {
            const M step = hn::And(moving, e.axis[a]);
            const V now = hn::Load(d, bc_[a]);
            c[a] = hn::IfThenElse(step, hn::Add(now, hn::Load(d, step_[a])), now);
            hn::Store(c[a], d, bc_[a]);
            const M outside =
                hn::Or(hn::Lt(c[a], hn::Zero(d)), hn::Gt(c[a], hn::Set(d, double(blocks_hi_[a]))));
            out = hn::Or(out, hn::And(step, outside));
        }
        for (int a = 0; a < 3; ++a) {
            const M step = hn::AndNot(out, hn::And(moving, e.axis[a]));
            const V t = exit_time(c[a], hn::Load(d, o_[a]), hn::Load(d, inv_[a]),
                                  hn::Load(d, step_[a]), double(B));
            hn::Store(hn::IfThenElse(step, t, hn::Load(d, bt_[a])), d, bt_[a]);
        }
        const M done = hn::Or(ended, out);
        if (!hn::AllFalse(d, done)) each(done, [&](int i) { stop(i); });
    }

    // The permutation that puts the lanes of m first, in order.
    static HWY_INLINE auto compression(M m) {
        const D d;
        std::uint8_t bits[8] = {};
        hn::StoreMaskBits(d, m, bits);
        return hn::SetTableIndices(d, compress_table.lanes[bits[0]]);
    }

    // The lanes of m are in mixed cells c, from tcell to t_exit (te, lane by lane). A lane whose
    // hits might fill in its cell has the cell's roots found now, with the other such lanes'
    // (packed lane by lane). Any other lane takes the side its cell is left by now and puts the
    // cell in waiting_, to have its roots found later with other cells' (each cell's segment
    // made in the lanes: corners less the isovalue, entry, direction, length).
    void mixed_cells(M m, const V* c, V tcell, V t_exit, const double* te) {
        const D d;
        counters_.cells += hn::CountTrue(d, m);
        alignas(64) double corner[8][L], wait[L] = {};
        CellPacket now;
        now.count = 0;
        std::uint8_t side_now[L] = {};
        int lane_now[L] = {};
        bool flush_first = false, any_wait = false;
        each(m, [&](int i) {
            double v[8];
            const ivec3 cell(int(cc_[0][i]), int(cc_[1][i]), int(cc_[2][i]));
            view_.cell(cell, v);
            if (can_defer(i)) {
                for (int n = 0; n < 8; ++n) corner[n][i] = v[n];
                wait[i] = 1.0;
                any_wait = true;
                return;
            }
            flush_first = flush_first || pending_[i] > 0;
            const int k = now.count++;
            lane_now[k] = i;
            for (int n = 0; n < 8; ++n) now.v[n][k] = v[n] - in_.isovalue;
            const walk::IndexRay& r = ray_[i];
            const vec3 entry = r.o + tcell_[i] * r.d - vec3(cell);
            for (int a = 0; a < 3; ++a) {
                now.entry[a][k] = entry[a];
                now.dir[a][k] = r.d[a];
            }
            now.s_max[k] = te[i] - tcell_[i];
            side_now[k] = pos_[i] != 0.0;
        });
        // A lane whose cell cannot wait has its waiting cells' roots found first.
        if (flush_first) flush();
        if (any_wait)
            wait_for_roots(hn::And(m, hn::Gt(hn::Load(d, wait), hn::Zero(d))), corner, c, tcell,
                           t_exit);
        if (now.count == 0) return;
        PacketRoots roots;
        packet_cell_roots(now, side_now, roots);
        for (int k = 0; k < now.count; ++k) {
            const int i = lane_now[k];
            pos_[i] = side_now[k] ? 1.0 : 0.0;
            for (int j = 0; j < roots.count[k]; ++j)
                if (!add_hit(i, tcell_[i] + roots.roots[j][k], roots.rising[j][k])) {
                    stop(i);
                    break;
                }
        }
    }

    // The lanes of m put their mixed cells (corners in `corner`) in waiting_ and go on with the
    // side each cell is left by: the interpolant's at s_max whatever the side carried in
    // (packet_cell_brackets).
    void wait_for_roots(M m, const double (*corner)[L], const V* c, V tcell, V t_exit) {
        const D d;
        V v[8], entry[3], dir[3];
        const V iso = hn::Set(d, in_.isovalue);
        for (int n = 0; n < 8; ++n) v[n] = hn::Sub(hn::Load(d, corner[n]), iso);
        for (int a = 0; a < 3; ++a) {
            dir[a] = hn::Load(d, d_[a]);
            // r.o + tcell r.d − cell, glm's order
            entry[a] = hn::Sub(hn::Add(hn::Load(d, o_[a]), hn::Mul(tcell, dir[a])), c[a]);
        }
        const V s_max = hn::Sub(t_exit, tcell);
        const V side_in = hn::Load(d, pos_);
        const M exit = hn::Ge(lane_cell::value_at(v, entry, dir, s_max), hn::Zero(d));
        hn::Store(hn::IfThenElse(m, hn::IfThenElseZero(exit, hn::Set(d, 1.0)), side_in), d, pos_);
        WaitingCells& w = waiting_;
        const auto order = compression(m);
        auto put = [&](V x, double* col)
                       HWY_ATTR { hn::StoreU(hn::TableLookupLanes(x, order), d, col + w.count); };
        for (int k = 0; k < 8; ++k) put(v[k], w.cells.v[k]);
        for (int a = 0; a < 3; ++a) {
            put(entry[a], w.cells.entry[a]);
            put(dir[a], w.cells.dir[a]);
            put(hn::Load(d, o_[a]), w.o[a]);
        }
        put(s_max, w.cells.s_max);
        put(side_in, w.side);
        put(tcell, w.t);
        alignas(64) double query[L];
        for (int i = 0; i < L; ++i) query[i] = double(query_[i]);
        put(hn::Load(d, query), w.query);
        put(hn::Iota(d, 0.0), w.lane);
        each(m, [&](int i) { ++pending_[i]; });
        w.count += int(hn::CountTrue(d, m));
        w.cells.count = w.count;
        flush(false);
    }

    // One cell step for every lane walking cells (walk_grid's loop body with exact_walk's cell).
    void cell_events(Step& step) {
        const D d;
        const hn::RebindToUnsigned<D> du;
        const hn::RebindToSigned<D> di;
        const V one = hn::Set(d, 1.0);
        const M walking = hn::And(live(), in_cell());
        if (hn::AllFalse(d, walking)) return;
        const Exit e = nearest_exit(ct_);
        const V tcell = hn::Load(d, tcell_), tb = hn::Load(d, tb_);
        const V t_exit = max_of(tcell, min_of(e.t, tb));
        // The cell's two bits, in one gathered word (SkipMap::lane_mask_words).
        V c[3], l[3];
        for (int a = 0; a < 3; ++a) {
            c[a] = hn::Load(d, cc_[a]);
            l[a] = hn::Sub(c[a], hn::Load(d, lo_[a]));
        }
        const V four = hn::Set(d, 4.0);
        const V half = hn::Floor(hn::Mul(l[1], hn::Set(d, 0.5)));  // y / 2: a word holds 2 rows
        const V odd = hn::Sub(l[1], hn::Add(half, half));
        const V word = hn::IfThenElseZero(
            walking, hn::Add(hn::Add(hn::Load(d, word_), hn::Mul(four, l[2])), half));
        const V shift = hn::Mul(four, hn::Add(l[0], hn::Mul(hn::Set(d, 8.0), odd)));
        const auto one_u = hn::Set(du, 1);
        const auto bits = hn::Shr(
            hn::GatherIndex(du, in_.skip->lane_mask_words(), hn::BitCast(di, exact_index(word))),
            exact_index(shift));
        const M mixed = hn::And(walking, hn::RebindMask(d, hn::Eq(hn::And(bits, one_u), one_u)));
        const M side = hn::RebindMask(d, hn::Eq(hn::And(hn::ShiftRight<1>(bits), one_u), one_u));
        const M one_sided = hn::AndNot(mixed, walking);
        counters_.cells_skipped += hn::CountTrue(d, one_sided);
        step.enter = hn::Or(step.enter, one_sided);
        step.side = select(one_sided, side, step.side);
        step.t = hn::IfThenElse(one_sided, tcell, step.t);
        if (!hn::AllFalse(d, mixed)) {
            alignas(64) double te[L];
            hn::Store(t_exit, d, te);
            mixed_cells(mixed, c, tcell, t_exit, te);
        }
        // The step, in the lanes still walking cells: over a cube of one-sided cells where a
        // lane's cell has one around it and the lane does not cross into it (a crossing might
        // fill its hits: the walk would end here). leap_cells with r = 0 is the one-cell step
        // below; that step is kept for the steps where no lane has a cube, as it costs less
        // (taking leap_cells for every step is 7 % slower on the bench still, bench/README).
        const M still = hn::And(walking, live());
        const M carried = hn::Gt(hn::Load(d, pos_), hn::Zero(d));
        const V radius =
            hn::IfThenElseZero(hn::AndNot(hn::Xor(side, carried), hn::And(still, one_sided)),
                               exact_double(hn::And(hn::ShiftRight<2>(bits), hn::Set(du, 3))));
        if (!hn::AllFalse(d, hn::Gt(radius, hn::Zero(d)))) {
            leap_cells(still, c, radius, tcell, tb, step);
            return;
        }
        const M ended = hn::And(still, hn::Ge(e.t, tb));
        const M moving = hn::AndNot(ended, still);
        hn::Store(hn::IfThenElse(moving, t_exit, tcell), d, tcell_);
        M out = hn::FirstN(d, 0);
        V c_new[3];
        for (int a = 0; a < 3; ++a) {
            const M step = hn::And(moving, e.axis[a]);
            c_new[a] = hn::IfThenElse(step, hn::Add(c[a], hn::Load(d, step_[a])), c[a]);
            hn::Store(c_new[a], d, cc_[a]);
            const M outside = hn::Or(hn::Lt(c_new[a], hn::Load(d, lo_[a])),
                                     hn::Gt(c_new[a], hn::Load(d, hi_[a])));
            out = hn::Or(out, hn::And(step, outside));
        }
        for (int a = 0; a < 3; ++a) {
            const M step = hn::AndNot(out, hn::And(moving, e.axis[a]));
            const V t = exit_time(c_new[a], hn::Load(d, o_[a]), hn::Load(d, inv_[a]),
                                  hn::Load(d, step_[a]), 1.0);
            hn::Store(hn::IfThenElse(step, t, hn::Load(d, ct_[a])), d, ct_[a]);
        }
        // Lanes whose walk over this macrocell's cells is over go on to the next macrocell.
        const M leave = hn::Or(ended, out);
        if (!hn::AllFalse(d, leave)) {
            hn::Store(hn::IfThenElseZero(hn::AndNot(leave, in_cell()), one), d, in_cell_);
            step.advance = hn::Or(step.advance, leave);
        }
    }

    // The step of the lanes of m from cell c over the cube of one-sided cells of radius r
    // around it (within the macrocell: [c − r, c + r] ∩ [lo, hi]; r = 0 is the cell alone), to
    // where the one-cell steps would have brought it. Nothing happens in those cells (they lie
    // on the side the lane carries), so only the end counts: the cube is left at the nearest of
    // its far faces' exit times T (ties to x, then y, as the steps break them); the steps before
    // that one are those of each other axis whose time comes first (t < T, or t = T on an axis
    // of lower index), each axis's count from the point at T corrected by masked steps. If the
    // walk ends first (T ≥ tb) it takes the steps before tb and is over; if the cube's face is
    // the macrocell's, the lane leaves it; else it lands in the next cell, entered at T.
    void leap_cells(M m, const V* c, V r, V tcell, V tb, Step& step) {
        const D d;
        const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
        V o[3], dir[3], inv[3], st[3], lo[3], hi[3], far[3], t_far[3];
        for (int a = 0; a < 3; ++a) {
            o[a] = hn::Load(d, o_[a]);
            dir[a] = hn::Load(d, d_[a]);
            inv[a] = hn::Load(d, inv_[a]);
            st[a] = hn::Load(d, step_[a]);
            lo[a] = hn::Load(d, lo_[a]);
            hi[a] = hn::Load(d, hi_[a]);
            const V f = hn::Add(c[a], hn::Mul(st[a], r));
            far[a] =
                hn::IfThenElse(hn::Lt(f, lo[a]), lo[a], hn::IfThenElse(hn::Lt(hi[a], f), hi[a], f));
            t_far[a] = exit_time(far[a], o[a], inv[a], st[a], 1.0);
        }
        const Exit e = nearest_exit_of(t_far);
        const M before = hn::Lt(e.t, tb);  // the cube is left before the walk's end
        const V until = hn::IfThenElse(before, e.t, tb);
        // Whether a plane of axis a crossed at t comes before the leap's end.
        const M none = hn::FirstN(d, 0);
        const M tie[3] = {hn::AndNot(e.axis[0], before), hn::And(before, e.axis[2]), none};
        auto precedes = [&](int a, V k) HWY_ATTR {
            const V t = exit_time(k, o[a], inv[a], st[a], 1.0);
            return hn::Or(hn::Lt(t, until), hn::And(hn::Eq(t, until), tie[a]));
        };
        V k[3], cells = zero;
        for (int a = 0; a < 3; ++a) {
            const M leaves = hn::And(before, e.axis[a]);
            const M count = hn::AndNot(hn::Or(leaves, hn::Eq(st[a], zero)), m);
            k[a] = c[a];
            if (!hn::AllFalse(d, count)) {
                const M up = hn::Gt(st[a], zero);
                const V first = c[a], last = far[a];
                const V low = hn::IfThenElse(up, first, last),
                        high = hn::IfThenElse(up, last, first);
                const V p = hn::Add(o[a], hn::Mul(until, dir[a]));
                V q = hn::Floor(p);
                q = hn::IfThenElse(hn::And(hn::Lt(dir[a], zero), hn::Eq(q, p)), hn::Sub(q, one), q);
                q = hn::IfThenElse(hn::Lt(q, low), low, hn::IfThenElse(hn::Lt(high, q), high, q));
                for (M more = count;;) {
                    more = hn::And(more, hn::And(hn::Ne(q, last), precedes(a, q)));
                    if (hn::AllFalse(d, more)) break;
                    q = hn::IfThenElse(more, hn::Add(q, st[a]), q);
                }
                for (M more = count;;) {
                    const V back = hn::Sub(q, st[a]);
                    more = hn::And(more, hn::AndNot(precedes(a, back), hn::Ne(q, first)));
                    if (hn::AllFalse(d, more)) break;
                    q = hn::IfThenElse(more, back, q);
                }
                k[a] = hn::IfThenElse(count, q, c[a]);
            }
            k[a] = hn::IfThenElse(hn::And(m, leaves), far[a], k[a]);
            cells = hn::Add(cells, hn::Abs(hn::Sub(k[a], c[a])));
        }
        counters_.cells_skipped += std::uint64_t(hn::GetLane(hn::SumOfLanes(d, cells)));
        // Where the cube is left through a face inside the macrocell, the next cell.
        M out = hn::FirstN(d, 0);
        V next[3];
        for (int a = 0; a < 3; ++a) {
            const M leaves = hn::And(hn::And(m, before), e.axis[a]);
            next[a] = hn::IfThenElse(leaves, hn::Add(k[a], st[a]), k[a]);
            out = hn::Or(out,
                         hn::And(leaves, hn::Or(hn::Lt(next[a], lo[a]), hn::Gt(next[a], hi[a]))));
        }
        const M land = hn::AndNot(out, hn::And(m, before));
        for (int a = 0; a < 3; ++a) {
            hn::Store(hn::IfThenElse(land, next[a], c[a]), d, cc_[a]);
            hn::Store(hn::IfThenElse(land, exit_time(next[a], o[a], inv[a], st[a], 1.0),
                                     hn::Load(d, ct_[a])),
                      d, ct_[a]);
        }
        hn::Store(hn::IfThenElse(land, max_of(tcell, e.t), tcell), d, tcell_);
        const M leave = hn::AndNot(land, m);
        if (!hn::AllFalse(d, leave)) {
            hn::Store(hn::IfThenElseZero(hn::AndNot(leave, in_cell()), one), d, in_cell_);
            step.advance = hn::Or(step.advance, leave);
        }
    }

    const PacketWalkInput& in_;
    const VoxelView<T> view_;
    std::span<RayQuery> rays_;
    CrossingCounters& counters_;
    int blocks_hi_[3];
    double cells_[3], blocks_x_ = 0.0, blocks_y_ = 0.0;
    std::size_t next_ = 0;       // the next query to start
    std::size_t query_[L] = {};  // each lane's query
    walk::IndexRay ray_[L];
    int pending_[L] = {};  // cells of the lane's query waiting in waiting_
    // Mixed cells whose roots wait for a full packet: their segments (cells.count is kept equal
    // to count), the side carried into each, and where its roots go (its query and lane, its
    // index-space ray's origin, the time it entered the cell).
    struct WaitingCells {
        CellPacket cells;
        alignas(64) double side[packet_room], query[packet_room], lane[packet_room];
        alignas(64) double o[3][packet_room], t[packet_room];
        int count = 0;
    };
    WaitingCells waiting_;
    // Roots waiting for a full packet of brackets: their brackets, and the hit each goes to,
    // with its ray's origin and the time it entered the cell.
    BracketPacket refining_;
    alignas(64) double refining_o_[3][packet_room], refining_t_[packet_room];
    SurfaceHit* refining_hit_[packet_room] = {};
    // The lanes' state, structure of arrays; integers (cell, macrocell, step) held exactly as
    // doubles. bc, bt, tblk: the macrocell walk (cell, exit times, time); cc, ct, tcell: the walk
    // over a spanning macrocell's cells [lo, hi] until tb; word: where its mask starts.
    alignas(64) double o_[3][L], d_[3][L], inv_[3][L], step_[3][L];
    alignas(64) double bc_[3][L], bt_[3][L], tblk_[L], t1_[L];
    alignas(64) double cc_[3][L], ct_[3][L], lo_[3][L], hi_[3][L];
    alignas(64) double tcell_[L], tb_[L], live_[L], in_cell_[L];
    alignas(64) double pos_[L];   // 1: the field at the lane's point is ≥ the isovalue
    alignas(64) double word_[L];  // where the lane's macrocell's mask starts in lane_mask_words
};

void WalkPacket(const PacketWalkInput& in, std::span<RayQuery> rays, CrossingCounters& counters) {
    dispatch_sample_type(in.volume->type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        LaneWalk<T>(in, rays, counters).run();
    });
}

}  // namespace HWY_NAMESPACE
}  // namespace isoink
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace isoink {

HWY_EXPORT(WalkPacket);

void walk_packet(const PacketWalkInput& in, std::span<RayQuery> rays, CrossingCounters& counters) {
    HWY_DYNAMIC_DISPATCH(WalkPacket)(in, rays, counters);
}

}  // namespace isoink
#endif
