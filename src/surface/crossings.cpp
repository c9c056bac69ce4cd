#include "surface/crossings.h"

#include "surface/skip_map.h"
#include "surface/trilinear_roots.h"
#include "volume/voxel_view.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace isoink {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// A 3D DDA over cells of edge `size` (index units) along o + t d. The time of every boundary
// plane is computed from the plane itself, (k·size − o)·(1/d), never accumulated, so a walk over
// macrocells and a walk over cells agree on every shared plane to the bit, and a walk that leaps
// over many cells at once meets the same times as one that steps through them.
struct Dda {
    // Plain arrays: glm's operator[] is a switch, and the axis changes at every step.
    double o[3], d[3], inv[3];
    int size = 1;
    int c[3], step[3];
    double t_next[3];

    Dda(const vec3& origin, const vec3& dir, int cell_size) : size(cell_size) {
        for (int a = 0; a < 3; ++a) {
            o[a] = origin[a];
            d[a] = dir[a];
            inv[a] = 1.0 / dir[a];
            step[a] = d[a] > 0.0 ? 1 : d[a] < 0.0 ? -1 : 0;
        }
    }
    ivec3 cell() const { return ivec3(c[0], c[1], c[2]); }
    double plane_time(int a, int k) const { return (double(k) * size - o[a]) * inv[a]; }
    // The time the ray leaves cell index k along axis a.
    double exit_time(int a, int k) const {
        return step[a] == 0 ? inf : plane_time(a, step[a] > 0 ? k + 1 : k);
    }
    // Starts in the cell holding o + t0 d, clamped to [lo, hi], so a segment that begins exactly
    // on a shared face starts in the cell it runs into.
    void start(double t0, const ivec3& lo, const ivec3& hi) {
        const int l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
        for (int a = 0; a < 3; ++a) {
            const double p = o[a] + t0 * d[a];
            c[a] = int(std::floor(p / size));
            if (d[a] < 0.0 && c[a] * size == p) --c[a];  // on a face, moving toward lower cells
            c[a] = std::clamp(c[a], l[a], h[a]);
            t_next[a] = exit_time(a, c[a]);
        }
    }
    int axis() const {
        return t_next[0] <= t_next[1] ? (t_next[0] <= t_next[2] ? 0 : 2)
                                      : (t_next[1] <= t_next[2] ? 1 : 2);
    }
};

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
            // The cube's far faces; the ray leaves through the nearest.
            double far[3];
            for (int a = 0; a < 3; ++a) far[a] = g.exit_time(a, g.c[a] + g.step[a] * r);
            const int out =
                far[0] <= far[1] ? (far[0] <= far[2] ? 0 : 2) : (far[1] <= far[2] ? 1 : 2);
            ++leaps;
            if (far[out] >= t1) return;
            const double t_exit = std::max(t, far[out]);
            // On the other axes: the cell whose planes bracket t_exit, between here and the
            // cube's face (an estimate from the position, corrected by the planes' times).
            for (int a = 0; a < 3; ++a) {
                if (a == out || g.step[a] == 0) continue;
                const int first = g.c[a], last = g.c[a] + g.step[a] * r;
                int k = int(std::floor((o[a] + t_exit * d[a]) / size));
                k = g.step[a] > 0 ? std::clamp(k, first, last) : std::clamp(k, last, first);
                while (k != last && g.exit_time(a, k) < t_exit) k += g.step[a];
                while (k != first && g.exit_time(a, k - g.step[a]) >= t_exit) k -= g.step[a];
                g.c[a] = k;
            }
            g.c[out] += g.step[out] * (r + 1);
            // Past the grid on any axis (within rounding of where the ray was clipped): done.
            for (int a = 0; a < 3; ++a)
                if (g.c[a] < l[a] || g.c[a] > h[a]) return;
            for (int a = 0; a < 3; ++a) g.t_next[a] = g.exit_time(a, g.c[a]);
            t = t_exit;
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

struct IndexRay {
    vec3 o, d;
    double t0, t1;
};

// The ray in index space (same parameter t), clipped to the sample lattice and [t_min, t_max].
bool to_index_ray(const Volume& volume, const mat3& w2i, const Ray& ray, double t_min, double t_max,
                  IndexRay& out) {
    const ivec3 dims = volume.dims();
    if (dims.x < 2 || dims.y < 2 || dims.z < 2) return false;
    out.o = w2i * (ray.origin - volume.grid().origin);
    out.d = w2i * ray.dir;
    out.t0 = t_min;
    out.t1 = t_max;
    const Box box{vec3(0.0), vec3(dims - 1)};
    return clip_ray_to_box(Ray{out.o, out.d}, box, out.t0, out.t1);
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
