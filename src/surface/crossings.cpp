#include "surface/crossings.h"

#include "surface/dda.h"
#include "surface/packet_walk.h"
#include "surface/skip_map.h"
#include "surface/trilinear_roots.h"
#include "volume/voxel_view.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace isoink {
namespace {

using namespace walk;

// Visits the cells of edge `size` met by o + t d for t in [t0, t1], in ray order: visit(cell,
// t_enter, t_exit) returns false to stop. Before each cell leap(cell) may return a radius R ≥ 1:
// the cube of cells within chessboard distance R holds nothing to visit, and the walk leaves it
// in one step (counted in leaps).
template <class Leap, class Visit>
void walk_leaping(const vec3& o, const vec3& d, double t0, double t1, int size, const ivec3& lo,
                  const ivec3& hi, Leap&& leap, Visit&& visit, std::uint64_t& leaps) {
    Dda g(o, d, size);
    g.start(t0, lo, hi);
    const int l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
    double t = t0;
    for (;;) {
        const int r = leap(g.cell());
        if (r > 0) {
            ++leaps;
            if (!leap_cube(g, r, t, t1, l, h)) return;
            continue;
        }
        const int axis = g.axis();
        const double t_exit = std::max(t, std::min(g.t_next[axis], t1));
        if (!visit(g.cell(), t, t_exit)) return;
        if (g.t_next[axis] >= t1) return;
        t = t_exit;
        g.c[axis] += g.step[axis];
        if (g.c[axis] < l[axis] || g.c[axis] > h[axis]) return;
        g.t_next[axis] = g.exit_time(axis, g.c[axis]);
    }
}

template <class Visit>
void walk_grid(const vec3& o, const vec3& d, double t0, double t1, int size, const ivec3& lo,
               const ivec3& hi, Visit&& visit) {
    std::uint64_t leaps = 0;
    walk_leaping(
        o, d, t0, t1, size, lo, hi, [](const ivec3&) { return 0; }, visit, leaps);
}

template <class T>
int exact_walk(const Volume& volume, const Macrocells& blocks, const SkipMap* skip,
               const WalkOptions& options, double iso, const IndexRay& r,
               std::span<SurfaceHit> hits, CrossingCounters& counters) {
    const VoxelView<T> view(volume);
    const ivec3 cells = volume.dims() - 1;
    const int B = Macrocells::block_cells;
    bool positive = view.value(r.o + r.t0 * r.d) - iso >= 0.0;
    int count = 0;
    const int capacity = int(hits.size());
    // A region whose samples all lie on one side (a masked cell, a skipped macrocell) holds no
    // crossing, but the side carried into it may be the other one: the rule of cell_roots for a
    // one-signed cell (a crossing at the entry face, never lost), applied to the region.
    auto enter_one_sided = [&](bool side, double t_entry) {
        if (side == positive) return;
        positive = side;
        if (count < capacity) {
            SurfaceHit& h = hits[count++];
            h.t_world = t_entry;
            h.p_index = r.o + t_entry * r.d;
            h.rising = side;
        }
    };
    // One cell: its mask first (when it has one), then the roots of its corners.
    const SkipMap::CellMask* mask = nullptr;
    ivec3 mask_origin(0);
    auto cell = [&](const ivec3& c, double ca, double cb) {
        if (mask && !mask->mixed(c - mask_origin)) {
            ++counters.cells_skipped;
            enter_one_sided(mask->positive(c - mask_origin), ca);
            return count < capacity;
        }
        ++counters.cells;
        CellSegment seg;
        view.cell(c, seg.v);
        for (double& v : seg.v) v -= iso;
        seg.entry = r.o + ca * r.d - vec3(c);
        seg.dir = r.d;
        seg.s_max = cb - ca;
        double roots[3];
        bool rising[3];
        const int n = cell_roots(seg, positive, roots, rising);
        for (int i = 0; i < n && count < capacity; ++i) {
            SurfaceHit& h = hits[count++];
            h.t_world = ca + roots[i];
            h.p_index = r.o + h.t_world * r.d;
            h.rising = rising[i];
        }
        return count < capacity;
    };
    if (!options.macrocells) {
        walk_grid(r.o, r.d, r.t0, r.t1, 1, ivec3(0), cells - 1, cell);
        return count;
    }
    auto block = [&](const ivec3& b, double ta, double tb) {
        ++counters.blocks;
        if (!blocks.spans(b, iso)) {
            ++counters.blocks_skipped;
            enter_one_sided(blocks.lo(b) > iso, ta);
            return count < capacity;
        }
        const ivec3 lo = b * B, hi = glm::min(lo + B, cells) - 1;
        mask = skip && options.cell_masks ? skip->cell_mask(b) : nullptr;
        mask_origin = lo;
        walk_grid(r.o, r.d, ta, tb, 1, lo, hi, cell);
        return count < capacity;
    };
    if (skip && options.leaps) {
        // Every macrocell of a leapt cube lies on the side of the one the ray is in (empty
        // neighbours share samples), so the carried sign is already right.
        auto leap = [&](const ivec3& b) { return skip->distance(b) - 1; };
        std::uint64_t leaps = 0;
        walk_leaping(r.o, r.d, r.t0, r.t1, B, ivec3(0), blocks.blocks() - 1, leap, block, leaps);
        counters.blocks += leaps;
        counters.blocks_skipped += leaps;
        counters.leaps += leaps;
    } else {
        walk_grid(r.o, r.d, r.t0, r.t1, B, ivec3(0), blocks.blocks() - 1, block);
    }
    return count;
}

template <class T>
int march_walk(const Volume& volume, const Macrocells& blocks, double iso, const IndexRay& r,
               double step, std::span<SurfaceHit> hits, CrossingCounters& counters) {
    const VoxelView<T> view(volume);
    auto f = [&](double t) { return view.value(r.o + t * r.d) - iso; };
    double prev_t = r.t0;
    bool prev_pos = f(r.t0) >= 0.0;
    int count = 0;
    const int capacity = int(hits.size());
    auto sample = [&](double t) {
        ++counters.samples;
        const bool pos = f(t) >= 0.0;
        if (pos != prev_pos && count < capacity) {
            double lo = prev_t, hi = t;
            for (int it = 0; it < 30; ++it) {
                const double mid = 0.5 * (lo + hi);
                if ((f(mid) >= 0.0) == prev_pos)
                    lo = mid;
                else
                    hi = mid;
            }
            SurfaceHit& h = hits[count++];
            h.t_world = 0.5 * (lo + hi);
            h.p_index = r.o + h.t_world * r.d;
            h.rising = pos;
        }
        prev_t = t;
        prev_pos = pos;
    };
    walk_grid(r.o, r.d, r.t0, r.t1, Macrocells::block_cells, ivec3(0), blocks.blocks() - 1,
              [&](const ivec3& b, double ta, double tb) {
                  ++counters.blocks;
                  if (!blocks.spans(b, iso)) {
                      ++counters.blocks_skipped;
                      prev_t = tb;
                      prev_pos = blocks.lo(b) > iso;
                      return true;
                  }
                  for (double k = std::ceil(ta / step); k * step <= tb && count < capacity;
                       k += 1.0)
                      if (k * step > prev_t) sample(k * step);
                  return count < capacity;
              });
    if (count < capacity && r.t1 > prev_t) sample(r.t1);
    return count;
}

}  // namespace

IsoTracer::IsoTracer(const Volume& volume, const Macrocells& blocks, double isovalue,
                     const WalkOptions& options)
    : volume_(volume),
      blocks_(blocks),
      iso_(isovalue),
      options_(options),
      world_to_index_(glm::inverse(volume.grid().index_to_world_linear())) {
    if (options.macrocells && (options.leaps || options.cell_masks))
        skip_ = std::make_shared<const SkipMap>(volume, blocks, isovalue);
}

int IsoTracer::find_crossings(const Ray& ray, double t_min, double t_max,
                              std::span<SurfaceHit> hits, CrossingCounters& counters) const {
    IndexRay r;
    if (hits.empty() || !to_index_ray(volume_, world_to_index_, ray, t_min, t_max, r)) return 0;
    return dispatch_sample_type(volume_.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        return exact_walk<T>(volume_, blocks_, skip_.get(), options_, iso_, r, hits, counters);
    });
}

void IsoTracer::find_crossings_packet(std::span<RayQuery> rays, CrossingCounters& counters) const {
    const bool packets = skip_ && options_.macrocells && options_.leaps && options_.cell_masks;
    if (!packets) {
        for (RayQuery& q : rays)
            q.found = find_crossings(q.ray, q.t_min, q.t_max, q.hits, counters);
        return;
    }
    PacketWalkInput in;
    in.volume = &volume_;
    in.blocks = &blocks_;
    in.skip = skip_.get();
    in.isovalue = iso_;
    in.world_to_index = world_to_index_;
    walk_packet(in, rays, counters);
}

int IsoTracer::march_crossings(const Ray& ray, double t_min, double t_max, double step_mm,
                               std::span<SurfaceHit> hits, CrossingCounters& counters) const {
    IndexRay r;
    if (hits.empty() || !(step_mm > 0.0) ||
        !to_index_ray(volume_, world_to_index_, ray, t_min, t_max, r))
        return 0;
    return dispatch_sample_type(volume_.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        return march_walk<T>(volume_, blocks_, iso_, r, step_mm, hits, counters);
    });
}

}  // namespace isoink
