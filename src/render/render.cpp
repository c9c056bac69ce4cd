#include "render/render.h"

#include "core/random.h"
#include "core/simd.h"
#include "render/composite.h"
#include "volume/voxel_view.h"

#include <tbb/blocked_range2d.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace isoink {
namespace {

// Per-thread scratch for one ray: crossings of every surface, then merged, ordered, layered.
struct Scratch {
    std::vector<SurfaceHit> hits, merged, order;
    std::vector<Layer> layers;
};

}  // namespace

bool plane_hit(const PlaneLayer& p, const Ray& ray, double t_max, double& t, double& grey) {
    const double dn = glm::dot(ray.dir, p.normal);
    if (dn == 0.0) return false;  // parallel: a grazing ray sees no area of the plane
    t = (p.offset - glm::dot(ray.origin, p.normal)) / dn;
    if (!(t > 0.0) || t > t_max) return false;
    const vec3 at = ray.at(t);
    for (int a = 0; a < 3; ++a)
        if (!(at[a] >= p.clip.lo[a] && at[a] <= p.clip.hi[a])) return false;
    const Grid& g = p.volume->grid();
    const vec3 q = g.world_to_index(at);
    const vec3 last = vec3(g.dims - 1);
    const double eps = 1e-9;
    for (int a = 0; a < 3; ++a)
        if (!(q[a] >= -eps && q[a] <= last[a] + eps)) return false;
    const vec3 clamped = glm::clamp(q, vec3(0.0), last);
    const double v = dispatch_sample_type(p.volume->type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        return VoxelView<T>(*p.volume).value(clamped);
    });
    grey = window_value(v, p.window_width, p.window_level);
    return true;
}

namespace {

// What each surface needs per ray, built once per render.
struct PreparedSurface {
    IsoTracer tracer;
    Box bounds;
};

// A ray's crossings of the slice planes, into scratch.merged (a plane's hit carries its grey in
// p_index.x); opaque planes bound every later search (t_limit).
void add_planes(const std::vector<PlaneLayer>& planes, int n_surf, const Ray& ray, Scratch& scratch,
                double& t_limit) {
    for (std::size_t j = 0; j < planes.size(); ++j) {
        double t = 0.0, grey = 0.0;
        if (!plane_hit(planes[j], ray, t_limit, t, grey)) continue;
        SurfaceHit h;
        h.t_world = t;
        h.p_index = vec3(grey, 0.0, 0.0);
        h.surface = n_surf + int(j);
        scratch.merged.push_back(h);
        if (planes[j].opacity >= 1.0) t_limit = std::min(t_limit, t);
    }
}

// Where the search of surface i along a ray runs: [t0, t1] inside its active box and before the
// nearest opaque crossing found so far (t_limit) plus `reach`; false when the ray misses the box.
bool search_span(const PreparedSurface& p, const Ray& ray, double t_limit, double reach, double& t0,
                 double& t1) {
    t0 = 0.0;
    t1 = t_limit < 1e300 ? t_limit + reach : t_limit;
    return clip_ray_to_box(ray, p.bounds, t0, t1);
}

void add_counters(const CrossingCounters& cc, RenderCounters& counters) {
    counters.cells += cc.cells;
    counters.blocks += cc.blocks;
    counters.blocks_skipped += cc.blocks_skipped;
    counters.cells_skipped += cc.cells_skipped;
    counters.leaps += cc.leaps;
    counters.samples += cc.samples;
}

// The order of the surfaces' searches along a ray: opaque surfaces first, as their nearest
// crossing bounds every other search. search(i, opaque, how many crossings to keep).
template <class Search>
void in_search_order(const std::vector<SurfaceLayer>& surfaces, const RenderSettings& settings,
                     Search&& search) {
    for (int pass = 0; pass < 2; ++pass)
        for (int i = 0; i < int(surfaces.size()); ++i) {
            const SurfaceLayer& s = surfaces[std::size_t(i)];
            const bool opaque = s.opacity >= 1.0;
            if (opaque != (pass == 0)) continue;
            search(i, opaque, (opaque || s.first_crossing_only) ? 1 : settings.max_crossings);
        }
}

// What every ray of a render shares. `reach`: how far past the nearest opaque crossing the
// searches look for what is in its place (the largest resolution_mm).
struct Tracing {
    const std::vector<SurfaceLayer>& surfaces;
    const std::vector<PreparedSurface>& prepared;
    double reach;
    const std::vector<PlaneLayer>& planes;
    const ShadingParams& shading;
    const RenderSettings& settings;
    const Compositor& compositor;
};

// Per thread: each ray's scratch for a batch of a tile's rays traced together.
struct Batch {
    std::vector<Scratch> scratch;
    std::vector<RayQuery> query;
    std::vector<double> t_limit;
    std::vector<int> lane;
    ShadeQueue queue;
};

SampleResult trace(const Tracing& tr, const Ray& ray, Scratch& scratch, ShadeQueue& queue,
                   RenderCounters& counters) {
    const RenderSettings& settings = tr.settings;
    ++counters.rays;
    scratch.merged.clear();
    double t_limit = 1e300;
    add_planes(tr.planes, int(tr.surfaces.size()), ray, scratch, t_limit);
    CrossingCounters cc;
    in_search_order(tr.surfaces, settings, [&](int i, bool opaque, int want) {
        double t0 = 0.0, t1 = 0.0;
        if (!search_span(tr.prepared[i], ray, t_limit, tr.reach, t0, t1)) return;
        const IsoTracer& tracer = tr.prepared[i].tracer;
        std::span<SurfaceHit> out(scratch.hits.data(), std::size_t(want));
        const int n = settings.method == IntersectMethod::exact
                          ? tracer.find_crossings(ray, t0, t1, out, cc)
                          : tracer.march_crossings(ray, t0, t1, settings.step_mm, out, cc);
        for (int k = 0; k < n; ++k) {
            out[k].surface = i;
            scratch.merged.push_back(out[k]);
        }
        if (opaque && n > 0) t_limit = std::min(t_limit, out[0].t_world);
    });
    add_counters(cc, counters);
    SampleResult r;
    queue.clear();
    tr.compositor.plan(ray, scratch.merged, scratch.order, scratch.layers, queue, r, counters);
    queue.shade_each(tr.shading);
    tr.compositor.finish(scratch.layers, queue, r);
    return r;
}

// trace() for many rays at once: each surface's search runs for all of them together
// (IsoTracer::find_crossings_packet, SIMD lanes), in the same order and over the same spans as
// one ray's, and their points are shaded together in lanes (ShadeQueue::shade_lanes), so every
// result is trace()'s to the bit. b.scratch[k] and results[k] are ray k's.
void trace_packet(const Tracing& tr, std::span<const Ray> rays, Batch& b, SampleResult* results,
                  RenderCounters& counters) {
    const RenderSettings& settings = tr.settings;
    const int n_surf = int(tr.surfaces.size());
    const int n = int(rays.size());
    Scratch* scratch = b.scratch.data();
    std::vector<RayQuery>& query = b.query;
    std::vector<double>& t_limit = b.t_limit;
    query.resize(rays.size());
    t_limit.resize(rays.size());
    b.lane.resize(rays.size());
    for (int k = 0; k < n; ++k) {
        ++counters.rays;
        scratch[k].merged.clear();
        t_limit[std::size_t(k)] = 1e300;
        add_planes(tr.planes, n_surf, rays[std::size_t(k)], scratch[k], t_limit[std::size_t(k)]);
    }
    CrossingCounters cc;
    in_search_order(tr.surfaces, settings, [&](int i, bool opaque, int want) {
        std::size_t m = 0;
        for (int k = 0; k < n; ++k) {
            RayQuery& q = query[m];
            q.ray = rays[std::size_t(k)];
            if (!search_span(tr.prepared[i], q.ray, t_limit[std::size_t(k)], tr.reach, q.t_min,
                             q.t_max))
                continue;
            q.hits = std::span<SurfaceHit>(scratch[k].hits.data(), std::size_t(want));
            b.lane[m++] = k;
        }
        if (m == 0) return;
        const IsoTracer& tracer = tr.prepared[i].tracer;
        if (settings.method == IntersectMethod::exact)
            tracer.find_crossings_packet(std::span<RayQuery>(query.data(), m), cc);
        else
            for (std::size_t j = 0; j < m; ++j)
                query[j].found =
                    tracer.march_crossings(query[j].ray, query[j].t_min, query[j].t_max,
                                           settings.step_mm, query[j].hits, cc);
        for (std::size_t j = 0; j < m; ++j) {
            const int k = b.lane[j];
            for (int h = 0; h < query[j].found; ++h) {
                query[j].hits[std::size_t(h)].surface = i;
                scratch[k].merged.push_back(query[j].hits[std::size_t(h)]);
            }
            if (opaque && query[j].found > 0)
                t_limit[std::size_t(k)] =
                    std::min(t_limit[std::size_t(k)], query[j].hits[0].t_world);
        }
    });
    add_counters(cc, counters);
    b.queue.clear();
    for (int k = 0; k < n; ++k) {
        results[k] = SampleResult{};
        tr.compositor.plan(rays[std::size_t(k)], scratch[k].merged, scratch[k].order,
                           scratch[k].layers, b.queue, results[k], counters);
    }
    b.queue.shade_lanes(tr.shading);
    for (int k = 0; k < n; ++k) tr.compositor.finish(scratch[k].layers, b.queue, results[k]);
}

}  // namespace

void RenderCounters::add(const RenderCounters& o) {
    rays += o.rays;
    hits += o.hits;
    cells += o.cells;
    blocks += o.blocks;
    blocks_skipped += o.blocks_skipped;
    cells_skipped += o.cells_skipped;
    leaps += o.leaps;
    samples += o.samples;
    zero_gradient_normals += o.zero_gradient_normals;
    early_terminations += o.early_terminations;
    texture_queries += o.texture_queries;
    texture_covered += o.texture_covered;
    plane_hits += o.plane_hits;
}

double window_value(double v, double width, double level) {
    return std::clamp((v - (level - 0.5 * width)) / width, 0.0, 1.0);
}

bool uses_packets(const RenderSettings& settings) {
    if (settings.packets) return *settings.packets;
    const std::string isa = simd_target();
    return isa == "avx512" || isa == "avx2";
}

namespace {

// The strata of `samples` per pixel: cols × rows cells, one sample jittered in each.
struct Strata {
    int samples, cols, rows;
    explicit Strata(int n)
        : samples(n), cols(int(std::ceil(std::sqrt(double(n))))), rows((n + cols - 1) / cols) {}

    vec2 offset(int x, int y, int index, std::uint64_t seed) const {
        if (samples <= 1) return vec2(0.5);
        const std::uint64_t h =
            hash64(hash64(hash64(seed) ^ std::uint64_t(std::uint32_t(x))) ^
                   (std::uint64_t(std::uint32_t(y)) << 20) ^ std::uint64_t(index) << 42);
        const double jx = unit_double(h), jy = unit_double(hash64(h));
        return vec2((index % cols + jx) / cols, (index / cols + jy) / rows);
    }
};

}  // namespace

vec2 sample_offset(int x, int y, int index, int samples, std::uint64_t seed) {
    return Strata(samples).offset(x, y, index, seed);
}

RenderCounters render(const std::vector<SurfaceLayer>& surfaces,
                      const std::vector<PlaneLayer>& planes, const Camera& camera,
                      const ShadingParams& shading, const RenderSettings& settings, Film& film,
                      const std::function<void(double)>& progress) {
    // Each surface's rays are clipped to the box of the cells its isovalue crosses (a crossing
    // needs corners on both sides, so no crossing lies outside it); a surface that crosses no
    // cell gets an empty box.
    std::vector<PreparedSurface> prepared;
    std::vector<SurfaceGrid> grids;
    double reach = coincident_mm;
    for (const SurfaceLayer& s : surfaces) {
        Box active;
        if (!s.blocks->surface_bounds(*s.volume, s.isovalue, active))
            active = Box{vec3(1e300), vec3(-1e300)};
        prepared.push_back(
            PreparedSurface{IsoTracer(*s.volume, *s.blocks, s.isovalue, settings.walk), active});
        grids.push_back(surface_grid(*s.volume));
        reach = std::max(reach, grids.back().resolution_mm);
    }
    const Compositor compositor(surfaces, grids, planes, reach, settings);
    const Tracing tr{surfaces, prepared, reach, planes, shading, settings, compositor};
    tbb::enumerable_thread_specific<RenderCounters> counters;
    const int tile = 16;
    const int tiles_total =
        ((film.width() + tile - 1) / tile) * ((film.height() + tile - 1) / tile);
    std::atomic<int> tiles_done{0};
    const int samples = std::max(1, settings.samples);
    const Strata strata(samples);
    const bool packets = uses_packets(settings);
    constexpr int batch_w = 4, batch_h = 2, batch = batch_w * batch_h;
    tbb::enumerable_thread_specific<Batch> batches([&] {
        Batch b;
        b.scratch.resize(batch);
        for (Scratch& sc : b.scratch) {
            sc.hits.resize(std::size_t(std::max(1, settings.max_crossings)));
            sc.merged.reserve(surfaces.size() * 8);
        }
        return b;
    });
    auto render_tile = [&](const tbb::blocked_range2d<int>& range) {
        RenderCounters& c = counters.local();
        Batch& b = batches.local();
        Scratch* scratch = b.scratch.data();  // one ray at a time: the first
        const int x0 = range.cols().begin(), x1 = range.cols().end();
        const int y0 = range.rows().begin(), y1 = range.rows().end();
        // Each pixel's samples are summed in their order, whether traced one by one or in
        // batches (one sample index at a time), so the bits agree.
        const int w = x1 - x0;
        std::vector<vec4> sum(std::size_t(w * (y1 - y0)), vec4(0.0));
        std::vector<double> depth(sum.size(), -1.0);
        std::vector<int> id(sum.size(), -1);
        auto take = [&](int x, int y, const SampleResult& r) {
            const std::size_t p = std::size_t((y - y0) * w + (x - x0));
            sum[p] += r.rgba;
            if (r.id >= 0 && (depth[p] < 0.0 || r.depth < depth[p])) {
                depth[p] = r.depth;
                id[p] = r.id;
            }
        };
        if (packets) {
            // Blocks of batch_w × batch_h neighbouring pixels, one sample index at a time.
            Ray rays[batch];
            SampleResult r[batch];
            int px[batch], py[batch];
            for (int s = 0; s < samples; ++s)
                for (int by = y0; by < y1; by += batch_h)
                    for (int bx = x0; bx < x1; bx += batch_w) {
                        int n = 0;
                        double sx[batch], sy[batch];
                        for (int y = by; y < std::min(by + batch_h, y1); ++y)
                            for (int x = bx; x < std::min(bx + batch_w, x1); ++x) {
                                const vec2 o = strata.offset(x, y, s, settings.seed);
                                sx[n] = x + o.x;
                                sy[n] = y + o.y;
                                px[n] = x;
                                py[n++] = y;
                            }
                        camera.rays(sx, sy, n, rays);
                        trace_packet(tr, std::span<const Ray>(rays, std::size_t(n)), b, r, c);
                        for (int k = 0; k < n; ++k) take(px[k], py[k], r[k]);
                    }
        } else {
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x)
                    for (int s = 0; s < samples; ++s) {
                        const vec2 o = strata.offset(x, y, s, settings.seed);
                        take(x, y, trace(tr, camera.ray(x + o.x, y + o.y), scratch[0], b.queue, c));
                    }
        }
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                const std::size_t p = std::size_t((y - y0) * w + (x - x0));
                film.rgba(x, y) = fvec4(sum[p] / double(samples));
                film.depth(x, y) = depth[p] < 0.0 ? 0.0f : float(depth[p]);
                film.surface_id(x, y) = float(id[p]);
            }
        const int done = ++tiles_done;
        if (progress) progress(double(done) / tiles_total);
    };
    const tbb::blocked_range2d<int> all(0, film.height(), tile, 0, film.width(), tile);
    if (settings.serial) {
        // The same tiles in order: each pixel's value depends only on its own samples anyway.
        for (int y0 = 0; y0 < film.height(); y0 += tile)
            for (int x0 = 0; x0 < film.width(); x0 += tile)
                render_tile(tbb::blocked_range2d<int>(y0, std::min(y0 + tile, film.height()), tile,
                                                      x0, std::min(x0 + tile, film.width()), tile));
    } else {
        tbb::parallel_for(all, render_tile, tbb::simple_partitioner());
    }
    RenderCounters total;
    counters.combine_each([&](const RenderCounters& c) { total.add(c); });
    return total;
}

}  // namespace isoink
