#include "render/render.h"

#include "core/color.h"
#include "core/random.h"
#include "core/simd.h"
#include "volume/voxel_view.h"

#include <tbb/blocked_range2d.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace isoink {
namespace {

// Per-tile scratch: crossings of every surface for one ray, then merged.
struct Scratch {
    std::vector<SurfaceHit> hits, merged, order;
};

struct SampleResult {
    vec4 rgba{0.0};  // premultiplied
    double depth = -1.0;
    int id = -1;
};

vec3 surface_normal(const SurfaceLayer& s, const SurfaceHit& h, const Ray& ray, RenderCounters& c) {
    const vec3 g_index = dispatch_sample_type(s.volume->type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        return VoxelView<T>(*s.volume).gradient(h.p_index);
    });
    const vec3 g = s.volume->grid().gradient_to_world(g_index);
    const double len = glm::length(g);
    if (!(len > 0.0) ||
        !std::isfinite(len)) {  // relative to nothing: a field scaled by 1e-30 is still a field
        ++c.zero_gradient_normals;
        return -ray.dir;
    }
    return -g / len;
}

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

// Crossings of different surfaces closer than this along a ray (mm) are one place: two
// structures that share a face (the shared water phantom's cubes share their caps) cross it at
// depths that differ only by rounding in their own grids (roots are refined to 1e-6 of a cell),
// and which is nearer must not be decided by that rounding, pixel by pixel — a speckle. Within
// it the lower surface index is in front, as for equal depths.
constexpr double coincident_mm = 1e-5;

// Where an opaque surface ends a ray, what lies within the two surfaces' resolution of it is
// in the same place: a quarter of the coarser grid's largest spacing. A dose level along a
// target's face (the shared water phantom's) crosses the ray a little before or after the face
// as the dose's noise and the two grids' reconstructions decide, pixel by pixel; so a
// transparent crossing that close behind the face is drawn in front of it (the level shows
// on the whole face, evenly), and of opaque crossings that close the lower surface index is
// in front (two targets sharing a face).
constexpr double resolution_fraction = 0.25;

double resolution_mm(const Volume& v) {
    const vec3 s = v.grid().spacing;
    return resolution_fraction * std::max({s.x, s.y, s.z});
}

// What each surface needs per ray, built once per render.
struct PreparedSurface {
    IsoTracer tracer;
    Box bounds;
    double resolution_mm;  // resolution_mm(volume)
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

SampleResult composite(const std::vector<SurfaceLayer>& surfaces,
                       const std::vector<PreparedSurface>& prepared, double reach,
                       const std::vector<PlaneLayer>& planes, const ShadingParams& shading,
                       const RenderSettings& settings, const Ray& ray, Scratch& scratch,
                       RenderCounters& counters);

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

// `reach`: how far past the nearest opaque crossing the searches look for what is in its place
// (the largest resolution_mm).
SampleResult trace(const std::vector<SurfaceLayer>& surfaces,
                   const std::vector<PreparedSurface>& prepared, double reach,
                   const std::vector<PlaneLayer>& planes, const ShadingParams& shading,
                   const RenderSettings& settings, const Ray& ray, Scratch& scratch,
                   RenderCounters& counters) {
    ++counters.rays;
    scratch.merged.clear();
    double t_limit = 1e300;
    add_planes(planes, int(surfaces.size()), ray, scratch, t_limit);
    CrossingCounters cc;
    in_search_order(surfaces, settings, [&](int i, bool opaque, int want) {
        double t0 = 0.0, t1 = 0.0;
        if (!search_span(prepared[i], ray, t_limit, reach, t0, t1)) return;
        const IsoTracer& tracer = prepared[i].tracer;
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
    return composite(surfaces, prepared, reach, planes, shading, settings, ray, scratch, counters);
}

// trace() for many rays at once: each surface's search runs for all of them together
// (IsoTracer::find_crossings_packet, SIMD lanes), in the same order and over the same spans as
// one ray's, so every result is trace()'s to the bit. scratch[k] and results[k] are ray k's.
void trace_packet(const std::vector<SurfaceLayer>& surfaces,
                  const std::vector<PreparedSurface>& prepared, double reach,
                  const std::vector<PlaneLayer>& planes, const ShadingParams& shading,
                  const RenderSettings& settings, std::span<const Ray> rays, Scratch* scratch,
                  std::vector<RayQuery>& query, std::vector<double>& t_limit,
                  std::vector<int>& lane, SampleResult* results, RenderCounters& counters) {
    const int n_surf = int(surfaces.size());
    const int n = int(rays.size());
    query.resize(rays.size());
    t_limit.resize(rays.size());
    lane.resize(rays.size());
    for (int k = 0; k < n; ++k) {
        ++counters.rays;
        scratch[k].merged.clear();
        t_limit[std::size_t(k)] = 1e300;
        add_planes(planes, n_surf, rays[std::size_t(k)], scratch[k], t_limit[std::size_t(k)]);
    }
    CrossingCounters cc;
    in_search_order(surfaces, settings, [&](int i, bool opaque, int want) {
        std::size_t m = 0;
        for (int k = 0; k < n; ++k) {
            RayQuery& q = query[m];
            q.ray = rays[std::size_t(k)];
            if (!search_span(prepared[i], q.ray, t_limit[std::size_t(k)], reach, q.t_min, q.t_max))
                continue;
            q.hits = std::span<SurfaceHit>(scratch[k].hits.data(), std::size_t(want));
            lane[m++] = k;
        }
        if (m == 0) return;
        const IsoTracer& tracer = prepared[i].tracer;
        if (settings.method == IntersectMethod::exact)
            tracer.find_crossings_packet(std::span<RayQuery>(query.data(), m), cc);
        else
            for (std::size_t j = 0; j < m; ++j)
                query[j].found =
                    tracer.march_crossings(query[j].ray, query[j].t_min, query[j].t_max,
                                           settings.step_mm, query[j].hits, cc);
        for (std::size_t j = 0; j < m; ++j) {
            const int k = lane[j];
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
    for (int k = 0; k < n; ++k)
        results[k] = composite(surfaces, prepared, reach, planes, shading, settings,
                               rays[std::size_t(k)], scratch[k], counters);
}

// What a ray's crossings (scratch.merged) make: in ray order, coincident ones in surface order,
// up to the opaque one that ends the ray, shaded and composited front to back.
SampleResult composite(const std::vector<SurfaceLayer>& surfaces,
                       const std::vector<PreparedSurface>& prepared, double reach,
                       const std::vector<PlaneLayer>& planes, const ShadingParams& shading,
                       const RenderSettings& settings, const Ray& ray, Scratch& scratch,
                       RenderCounters& counters) {
    const int n_surf = int(surfaces.size());
    auto& m = scratch.merged;
    std::sort(m.begin(), m.end(), [](const SurfaceHit& a, const SurfaceHit& b) {
        return a.t_world != b.t_world ? a.t_world < b.t_world : a.surface < b.surface;
    });
    // Coincident crossings (each run within coincident_mm of its first) in surface order.
    for (std::size_t a = 0; a < m.size();) {
        std::size_t b = a + 1;
        while (b < m.size() && m[b].t_world - m[a].t_world <= coincident_mm) ++b;
        if (b - a > 1)
            std::sort(m.begin() + std::ptrdiff_t(a), m.begin() + std::ptrdiff_t(b),
                      [](const SurfaceHit& x, const SurfaceHit& y) {
                          return x.surface != y.surface ? x.surface < y.surface
                                                        : x.t_world < y.t_world;
                      });
        a = b;
    }
    // The opaque crossing that ends the ray: the nearest, or one within the pair's resolution
    // of it with a lower index; and what is composited before it.
    const auto opaque = [&](const SurfaceHit& h) {
        return h.surface < n_surf ? surfaces[std::size_t(h.surface)].opacity >= 1.0
                                  : planes[std::size_t(h.surface - n_surf)].opacity >= 1.0;
    };
    const auto resolution = [&](const SurfaceHit& h) {
        return h.surface < n_surf ? prepared[std::size_t(h.surface)].resolution_mm : 0.0;
    };
    const auto close = [&](const SurfaceHit& a, const SurfaceHit& b) {
        return std::abs(a.t_world - b.t_world) <=
               std::max({coincident_mm, resolution(a), resolution(b)});
    };
    std::size_t end = m.size(), first = m.size();
    for (std::size_t j = 0; j < m.size(); ++j) {
        if (!opaque(m[j])) continue;
        if (first == m.size()) {
            end = first = j;
            continue;
        }
        if (m[j].t_world - m[first].t_world > reach) break;
        if (m[j].surface < m[end].surface && close(m[j], m[first])) end = j;
    }
    std::vector<SurfaceHit>& order = scratch.order;
    order.clear();
    for (std::size_t j = 0; j < m.size(); ++j)
        if (end == m.size() ||
            (j != end && !opaque(m[j]) && (m[j].t_world <= m[end].t_world || close(m[j], m[end]))))
            order.push_back(m[j]);
    if (end < m.size()) order.push_back(m[end]);
    SampleResult r;
    double alpha = 0.0;
    vec3 color(0.0);
    for (const SurfaceHit& h : order) {
        if (r.id < 0) {
            r.id = h.surface;
            r.depth = h.t_world;
        }
        ++counters.hits;
        if (h.surface >= n_surf) {
            // A slice plane: the window's grey is a display value, unshaded.
            ++counters.plane_hits;
            const double a = std::clamp(planes[std::size_t(h.surface - n_surf)].opacity, 0.0, 1.0);
            color += (1.0 - alpha) * a * vec3(srgb_to_linear(h.p_index.x));
            alpha += (1.0 - alpha) * a;
            if (alpha >= settings.termination_alpha) {
                ++counters.early_terminations;
                break;
            }
            continue;
        }
        const SurfaceLayer& s = surfaces[h.surface];
        const vec3 n = surface_normal(s, h, ray, counters);
        vec3 c = shade(shading, s.color, n, -ray.dir);
        double a = std::clamp(s.opacity, 0.0, 1.0);
        if (s.texture && s.texture->marks()) {
            // A covered point takes the mark's colour and becomes opaque in proportion.
            ++counters.texture_queries;
            const double cover = s.texture->coverage(ray.at(h.t_world));
            if (cover > 0.0) {
                ++counters.texture_covered;
                c = glm::mix(c, shade(shading, s.texture->color, n, -ray.dir), cover);
                a = a + (1.0 - a) * cover;
            }
        }
        color += (1.0 - alpha) * a * c;
        alpha += (1.0 - alpha) * a;
        if (alpha >= settings.termination_alpha) {
            ++counters.early_terminations;
            break;
        }
    }
    // The background shows through what the surfaces leave.
    const vec4 bg(settings.background);
    const double bg_a = std::clamp(bg.a, 0.0, 1.0);
    color += (1.0 - alpha) * bg_a * vec3(bg);
    const double total_alpha = alpha + (1.0 - alpha) * bg_a;
    r.rgba = vec4(color, total_alpha);
    return r;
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

vec2 sample_offset(int x, int y, int index, int samples, std::uint64_t seed) {
    if (samples <= 1) return vec2(0.5);
    const int cols = int(std::ceil(std::sqrt(double(samples))));
    const int rows = (samples + cols - 1) / cols;
    const std::uint64_t h =
        hash64(hash64(hash64(seed) ^ std::uint64_t(std::uint32_t(x))) ^
               (std::uint64_t(std::uint32_t(y)) << 20) ^ std::uint64_t(index) << 42);
    const double jx = unit_double(h), jy = unit_double(hash64(h));
    return vec2((index % cols + jx) / cols, (index / cols + jy) / rows);
}

RenderCounters render(const std::vector<SurfaceLayer>& surfaces,
                      const std::vector<PlaneLayer>& planes, const Camera& camera,
                      const ShadingParams& shading, const RenderSettings& settings, Film& film,
                      const std::function<void(double)>& progress) {
    // Each surface's rays are clipped to the box of the cells its isovalue crosses (a crossing
    // needs corners on both sides, so no crossing lies outside it); a surface that crosses no
    // cell gets an empty box.
    std::vector<PreparedSurface> prepared;
    for (const SurfaceLayer& s : surfaces) {
        Box active;
        if (!s.blocks->surface_bounds(*s.volume, s.isovalue, active))
            active = Box{vec3(1e300), vec3(-1e300)};
        prepared.push_back(
            PreparedSurface{IsoTracer(*s.volume, *s.blocks, s.isovalue, settings.walk), active,
                            resolution_mm(*s.volume)});
    }
    double reach = coincident_mm;
    for (const PreparedSurface& p : prepared) reach = std::max(reach, p.resolution_mm);
    tbb::enumerable_thread_specific<RenderCounters> counters;
    const int tile = 16;
    const int tiles_total =
        ((film.width() + tile - 1) / tile) * ((film.height() + tile - 1) / tile);
    std::atomic<int> tiles_done{0};
    const int samples = std::max(1, settings.samples);
    const bool packets = uses_packets(settings);
    // Per thread: each ray's scratch for a batch of a tile's rays traced together.
    constexpr int batch_w = 4, batch_h = 2, batch = batch_w * batch_h;
    struct Batch {
        std::vector<Scratch> scratch;
        std::vector<RayQuery> query;
        std::vector<double> t_limit;
        std::vector<int> lane;
    };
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
        Scratch* scratch = b.scratch.data();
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
                        for (int y = by; y < std::min(by + batch_h, y1); ++y)
                            for (int x = bx; x < std::min(bx + batch_w, x1); ++x) {
                                const vec2 o = sample_offset(x, y, s, samples, settings.seed);
                                rays[n] = camera.ray(x + o.x, y + o.y);
                                px[n] = x;
                                py[n++] = y;
                            }
                        trace_packet(surfaces, prepared, reach, planes, shading, settings,
                                     std::span<const Ray>(rays, std::size_t(n)), scratch, b.query,
                                     b.t_limit, b.lane, r, c);
                        for (int k = 0; k < n; ++k) take(px[k], py[k], r[k]);
                    }
        } else {
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x)
                    for (int s = 0; s < samples; ++s) {
                        const vec2 o = sample_offset(x, y, s, samples, settings.seed);
                        take(x, y,
                             trace(surfaces, prepared, reach, planes, shading, settings,
                                   camera.ray(x + o.x, y + o.y), scratch[0], c));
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
