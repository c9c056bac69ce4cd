#include "surface/crossings.h"

#include "surface/trilinear_roots.h"
#include "volume/voxel_view.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace isoink {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// Visits the cells of edge `size` (index units) met by o + t d for t in [t0, t1], in ray order:
// visit(cell, t_enter, t_exit) returns false to stop. The start cell is clamped to [lo, hi] so
// a segment that begins exactly on a shared face starts in the cell it runs into.
template <class Visit>
void walk_grid(const vec3& o, const vec3& d, double t0, double t1, int size, const ivec3& lo,
               const ivec3& hi, Visit&& visit) {
    const vec3 p = o + t0 * d;
    ivec3 c, step;
    vec3 t_next, t_delta;
    for (int a = 0; a < 3; ++a) {
        c[a] = int(std::floor(p[a] / size));
        if (d[a] < 0.0 && c[a] * size == p[a]) --c[a];  // on a face, moving toward lower cells
        c[a] = std::clamp(c[a], lo[a], hi[a]);
        if (d[a] > 0.0) {
            step[a] = 1;
            t_next[a] = t0 + ((c[a] + 1) * double(size) - p[a]) / d[a];
            t_delta[a] = size / d[a];
        } else if (d[a] < 0.0) {
            step[a] = -1;
            t_next[a] = t0 + (c[a] * double(size) - p[a]) / d[a];
            t_delta[a] = -size / d[a];
        } else {
            step[a] = 0;
            t_next[a] = inf;
            t_delta[a] = inf;
        }
    }
    double t = t0;
    for (;;) {
        const int axis =
            t_next.x <= t_next.y ? (t_next.x <= t_next.z ? 0 : 2) : (t_next.y <= t_next.z ? 1 : 2);
        const double t_exit = std::max(t, std::min(t_next[axis], t1));
        if (!visit(c, t, t_exit)) return;
        if (t_next[axis] >= t1) return;
        t = t_exit;
        c[axis] += step[axis];
        if (c[axis] < lo[axis] || c[axis] > hi[axis]) return;
        t_next[axis] += t_delta[axis];
    }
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
int exact_walk(const Volume& volume, const Macrocells& blocks, double iso, const IndexRay& r,
               std::span<SurfaceHit> hits, CrossingCounters& counters) {
    const VoxelView<T> view(volume);
    const ivec3 cells = volume.dims() - 1;
    const int B = Macrocells::block_cells;
    bool positive = view.value(r.o + r.t0 * r.d) - iso >= 0.0;
    int count = 0;
    const int capacity = int(hits.size());
    walk_grid(r.o, r.d, r.t0, r.t1, B, ivec3(0), blocks.blocks() - 1,
              [&](const ivec3& b, double ta, double tb) {
                  ++counters.blocks;
                  if (!blocks.spans(b, iso)) {
                      ++counters.blocks_skipped;
                      positive = blocks.lo(b) > iso;
                      return true;
                  }
                  const ivec3 lo = b * B, hi = glm::min(lo + B, cells) - 1;
                  walk_grid(r.o, r.d, ta, tb, 1, lo, hi, [&](const ivec3& c, double ca, double cb) {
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
                  });
                  return count < capacity;
              });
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

IsoTracer::IsoTracer(const Volume& volume, const Macrocells& blocks, double isovalue)
    : volume_(volume),
      blocks_(blocks),
      iso_(isovalue),
      world_to_index_(glm::inverse(volume.grid().index_to_world_linear())) {}

int IsoTracer::find_crossings(const Ray& ray, double t_min, double t_max,
                              std::span<SurfaceHit> hits, CrossingCounters& counters) const {
    IndexRay r;
    if (hits.empty() || !to_index_ray(volume_, world_to_index_, ray, t_min, t_max, r)) return 0;
    return dispatch_sample_type(volume_.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        return exact_walk<T>(volume_, blocks_, iso_, r, hits, counters);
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
