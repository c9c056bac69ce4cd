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
V min_of(V a, V b) { return hn::IfThenElse(hn::Lt(b, a), b, a); }
V max_of(V a, V b) { return hn::IfThenElse(hn::Lt(a, b), b, a); }

// The walk of a list of queries through the lanes. The macrocell level runs lane by lane with the
// one-ray walk's own DDA (walk::Dda, walk::leap_cube); the cell level — most of the steps — runs in
// the lanes: the nearest exit, the step, the next exit time, then each lane's mask bit, and the
// roots of every lane in a mixed cell at once.
template <class T>
class LaneWalk {
public:
    LaneWalk(const PacketWalkInput& in, std::span<RayQuery> rays, CrossingCounters& counters)
        : in_(in), view_(*in.volume), rays_(rays), counters_(counters) {
        for (int a = 0; a < 3; ++a) blocks_hi_[a] = in.blocks->blocks()[a] - 1;
    }

    // Every query through the lanes: a lane whose walk is over takes the next query at the top
    // of the next step, so the lanes stay full while queries remain.
    void run() {
        const D d;
        const int lanes = int(hn::Lanes(d));
        for (int i = 0; i < L; ++i) {
            live_[i] = 0.0;
            in_cell_[i] = 0.0;
            for (int a = 0; a < 3; ++a) o_[a][i] = d_[a][i] = inv_[a][i] = step_[a][i] = 0.0;
            for (int a = 0; a < 3; ++a) cc_[a][i] = ct_[a][i] = lo_[a][i] = hi_[a][i] = 0.0;
            tcell_[i] = tb_[i] = word_[i] = pos_[i] = 0.0;
        }
        for (;;) {
            bool any = false;
            for (int i = 0; i < lanes; ++i) {
                while (live_[i] == 0.0 && next_ < rays_.size()) start_lane(i, next_++);
                if (live_[i] == 0.0) continue;
                any = true;
                if (in_cell_[i] == 0.0) block_event(i);
            }
            if (!any) break;
            cell_events(d, lanes);
        }
    }

private:
    void start_lane(int i, std::size_t query) {
        RayQuery& q = rays_[query];
        q.found = 0;
        if (q.hits.empty() ||
            !walk::to_index_ray(*in_.volume, in_.world_to_index, q.ray, q.t_min, q.t_max, ray_[i]))
            return;
        query_[i] = query;
        count_[i] = 0;
        in_cell_[i] = 0.0;
        const walk::IndexRay& r = ray_[i];
        pos_[i] = view_.value(r.o + r.t0 * r.d) - in_.isovalue >= 0.0 ? 1.0 : 0.0;
        const walk::Dda unit(r.o, r.d, 1);
        block_[i] = unit;  // the same reciprocals, for cells of B
        block_[i].size = B;
        block_[i].start(r.t0, ivec3(0), in_.blocks->blocks() - 1);
        tblk_[i] = r.t0;
        for (int a = 0; a < 3; ++a) {
            o_[a][i] = unit.o[a];
            d_[a][i] = unit.d[a];
            inv_[a][i] = unit.inv[a];
            step_[a][i] = double(unit.step[a]);
        }
        live_[i] = 1.0;
    }

    // A crossing at t on lane i; false when its hits are full (the walk of that lane is over).
    bool add_hit(int i, double t, bool rising) {
        RayQuery& q = rays_[query_[i]];
        const walk::IndexRay& r = ray_[i];
        SurfaceHit& h = q.hits[std::size_t(count_[i]++)];
        h.t_world = t;
        h.p_index = r.o + t * r.d;
        h.rising = rising;
        return count_[i] < int(q.hits.size());
    }
    // A region all on one side: the crossing at its entry when the carried side is the other.
    bool enter_one_sided(int i, bool side, double t_entry) {
        if (side == (pos_[i] != 0.0)) return true;
        pos_[i] = side ? 1.0 : 0.0;
        return add_hit(i, t_entry, side);
    }
    void stop(int i) {
        rays_[query_[i]].found = count_[i];
        live_[i] = in_cell_[i] = 0.0;
    }

    // Lane i at the macrocell level: a leap, or a visit (one-sided, or into its cells).
    void block_event(int i) {
        walk::Dda& g = block_[i];
        const double t1 = ray_[i].t1;
        const int r = in_.skip->distance(g.cell()) - 1;
        if (r > 0) {
            ++counters_.leaps;
            ++counters_.blocks;
            ++counters_.blocks_skipped;
            if (!walk::leap_cube(g, r, tblk_[i], t1, zero3_, blocks_hi_)) stop(i);
            return;
        }
        const int axis = g.axis();
        const double t_exit = std::max(tblk_[i], std::min(g.t_next[axis], t1));
        ++counters_.blocks;
        const ivec3 b = g.cell();
        if (r < 0) {
            // Spanning: walk its cells from tblk to t_exit.
            const ivec3 lo = b * B, hi = glm::min(lo + B, in_.volume->dims() - 1) - 1;
            walk::Dda cells = g;  // the ray's reciprocals, not divided again
            cells.size = 1;
            cells.start(tblk_[i], lo, hi);
            for (int a = 0; a < 3; ++a) {
                cc_[a][i] = cells.c[a];
                ct_[a][i] = cells.t_next[a];
                lo_[a][i] = lo[a];
                hi_[a][i] = hi[a];
            }
            word_[i] = double(2 * B) * in_.skip->mask_index(b);
            tcell_[i] = tblk_[i];
            tb_[i] = t_exit;
            in_cell_[i] = 1.0;
            return;
        }
        ++counters_.blocks_skipped;
        if (!enter_one_sided(i, in_.blocks->lo(b) > in_.isovalue, tblk_[i])) return stop(i);
        block_advance(i);
    }

    // After a visit: on to the next macrocell, or the end of the lane's walk.
    void block_advance(int i) {
        walk::Dda& g = block_[i];
        const double t1 = ray_[i].t1;
        const int axis = g.axis();
        if (g.t_next[axis] >= t1) return stop(i);
        tblk_[i] = std::max(tblk_[i], std::min(g.t_next[axis], t1));
        g.c[axis] += g.step[axis];
        if (g.c[axis] < 0 || g.c[axis] > blocks_hi_[axis]) return stop(i);
        g.t_next[axis] = g.exit_time(axis, g.c[axis]);
    }

    // One cell step for every lane walking cells, in the lanes: the nearest exit, the cell's two
    // mask bits (gathered), the one-sided test and its side; then, lane by lane, only what is
    // rare — a crossing at a one-sided cell's entry, and the corners of a mixed cell, whose
    // roots are found with the other lanes' together (packed into the first slots of a packet).
    void cell_events(D d, int lanes) {
        const hn::RebindToUnsigned<D> du;
        const hn::RebindToSigned<D> di;
        const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
        const M walking =
            hn::And(hn::Gt(hn::Load(d, live_), zero), hn::Gt(hn::Load(d, in_cell_), zero));
        if (hn::AllFalse(d, walking)) return;
        const V t0 = hn::Load(d, ct_[0]), t1 = hn::Load(d, ct_[1]), t2 = hn::Load(d, ct_[2]);
        const M le01 = hn::Le(t0, t1), le02 = hn::Le(t0, t2), le12 = hn::Le(t1, t2);
        const M is_x = hn::And(le01, le02);
        const M is_y = hn::AndNot(le01, le12);
        const M is_z = hn::Not(hn::Or(is_x, is_y));
        const V t_axis = hn::IfThenElse(is_x, t0, hn::IfThenElse(is_y, t1, t2));
        const V tcell = hn::Load(d, tcell_), tb = hn::Load(d, tb_);
        const V t_exit = max_of(tcell, min_of(t_axis, tb));
        // The cell's bits: word z of its macrocell's mask, bit x + 8 y.
        V c[3], l[3];
        for (int a = 0; a < 3; ++a) {
            c[a] = hn::Load(d, cc_[a]);
            l[a] = hn::Sub(c[a], hn::Load(d, lo_[a]));
        }
        const V word = hn::IfThenElseZero(walking, hn::Add(hn::Load(d, word_), l[2]));
        const auto index = hn::ConvertTo(di, word);
        const auto bit =
            hn::BitCast(du, hn::ConvertTo(di, hn::Add(l[0], hn::Mul(hn::Set(d, double(B)), l[1]))));
        const std::uint64_t* words = in_.skip->mask_words();
        const auto one_u = hn::Set(du, 1);
        const auto mixed_bit = hn::And(hn::Shr(hn::GatherIndex(du, words, index), bit), one_u);
        const auto side_bit = hn::And(hn::Shr(hn::GatherIndex(du, words + B, index), bit), one_u);
        const M mixed = hn::And(walking, hn::RebindMask(d, hn::Eq(mixed_bit, one_u)));
        const M side = hn::RebindMask(d, hn::Eq(side_bit, one_u));
        const M one_sided = hn::AndNot(mixed, walking);
        const M positive = hn::Gt(hn::Load(d, pos_), zero);
        const M flip = hn::And(one_sided, hn::Xor(side, positive));
        const M now_positive = hn::Or(hn::And(one_sided, side), hn::AndNot(one_sided, positive));
        hn::Store(hn::IfThenElseZero(now_positive, one), d, pos_);
        counters_.cells_skipped += hn::CountTrue(d, one_sided);
        if (!hn::AllFalse(d, flip)) {
            alignas(64) double flips[L];
            hn::Store(hn::IfThenElseZero(flip, one), d, flips);
            for (int i = 0; i < lanes; ++i)
                if (flips[i] != 0.0 && !add_hit(i, tcell_[i], pos_[i] != 0.0)) stop(i);
        }
        if (!hn::AllFalse(d, mixed)) {
            alignas(64) double te[L], is_mixed[L];
            hn::Store(t_exit, d, te);
            hn::Store(hn::IfThenElseZero(mixed, one), d, is_mixed);
            CellPacket packet;
            packet.count = 0;
            std::uint8_t side_in[L] = {};
            int lane_of[L] = {};
            for (int i = 0; i < lanes; ++i) {
                if (is_mixed[i] == 0.0) continue;
                ++counters_.cells;
                const int k = packet.count++;
                lane_of[k] = i;
                const ivec3 cell(int(cc_[0][i]), int(cc_[1][i]), int(cc_[2][i]));
                double v[8];
                view_.cell(cell, v);
                for (int n = 0; n < 8; ++n) packet.v[n][k] = v[n] - in_.isovalue;
                const walk::IndexRay& r = ray_[i];
                const vec3 entry = r.o + tcell_[i] * r.d - vec3(cell);
                for (int a = 0; a < 3; ++a) {
                    packet.entry[a][k] = entry[a];
                    packet.dir[a][k] = r.d[a];
                }
                packet.s_max[k] = te[i] - tcell_[i];
                side_in[k] = pos_[i] != 0.0;
            }
            PacketRoots roots;
            packet_cell_roots(packet, side_in, roots);
            for (int k = 0; k < packet.count; ++k) {
                const int i = lane_of[k];
                pos_[i] = side_in[k] ? 1.0 : 0.0;
                for (int j = 0; j < roots.count[k]; ++j)
                    if (!add_hit(i, tcell_[i] + roots.roots[j][k], roots.rising[j][k])) {
                        stop(i);
                        break;
                    }
            }
        }
        // The step, in the lanes still walking cells.
        const M still = hn::And(walking, hn::Gt(hn::Load(d, live_), zero));
        const M ended = hn::And(still, hn::Ge(t_axis, tb));
        const M moving = hn::AndNot(ended, still);
        hn::Store(hn::IfThenElse(moving, t_exit, tcell), d, tcell_);
        const M is[3] = {is_x, is_y, is_z};
        M out = hn::FirstN(d, 0);  // none yet
        V c_new[3];
        for (int a = 0; a < 3; ++a) {
            const M here = hn::And(moving, is[a]);
            c_new[a] = hn::IfThenElse(here, hn::Add(c[a], hn::Load(d, step_[a])), c[a]);
            hn::Store(c_new[a], d, cc_[a]);
            const M outside = hn::Or(hn::Lt(c_new[a], hn::Load(d, lo_[a])),
                                     hn::Gt(c_new[a], hn::Load(d, hi_[a])));
            out = hn::Or(out, hn::And(here, outside));
        }
        for (int a = 0; a < 3; ++a) {
            const M here = hn::AndNot(out, hn::And(moving, is[a]));
            const V next = exit_time(d, c_new[a], hn::Load(d, o_[a]), hn::Load(d, inv_[a]),
                                     hn::Load(d, step_[a]));
            hn::Store(hn::IfThenElse(here, next, hn::Load(d, ct_[a])), d, ct_[a]);
        }
        // Lanes whose walk over this macrocell's cells is over go on to the next macrocell.
        const M leave = hn::Or(ended, out);
        if (!hn::AllFalse(d, leave)) {
            alignas(64) double leaving[L];
            hn::Store(hn::IfThenElseZero(leave, one), d, leaving);
            for (int i = 0; i < lanes; ++i)
                if (leaving[i] != 0.0) {
                    in_cell_[i] = 0.0;
                    block_advance(i);
                }
        }
    }

    // Dda::exit_time for cells of edge 1.
    static V exit_time(D d, V k, V o, V inv, V step) {
        const V zero = hn::Zero(d);
        const V plane = hn::IfThenElse(hn::Gt(step, zero), hn::Add(k, hn::Set(d, 1.0)), k);
        const V t = hn::Mul(hn::Sub(plane, o), inv);
        return hn::IfThenElse(hn::Eq(step, zero), hn::Set(d, walk::inf), t);
    }

    const PacketWalkInput& in_;
    const VoxelView<T> view_;
    std::span<RayQuery> rays_;
    CrossingCounters& counters_;
    int blocks_hi_[3];
    const int zero3_[3] = {0, 0, 0};
    std::size_t next_ = 0;       // the next query to start
    std::size_t query_[L] = {};  // each lane's query
    walk::IndexRay ray_[L];
    walk::Dda block_[L];
    double tblk_[L];
    int count_[L];
    alignas(64) double o_[3][L], d_[3][L], inv_[3][L], step_[3][L];
    alignas(64) double cc_[3][L], ct_[3][L], lo_[3][L], hi_[3][L];
    alignas(64) double tcell_[L], tb_[L], live_[L], in_cell_[L];
    alignas(64) double pos_[L];   // 1: the field at the lane's point is ≥ the isovalue
    alignas(64) double word_[L];  // where the lane's macrocell's mask starts in mask_words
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
