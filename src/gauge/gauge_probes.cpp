#include "gauge/gauge_probes.h"

#include "core/error.h"
#include "core/random.h"
#include "surface/crossings.h"
#include "surface/curvature.h"
#include "volume/kernels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>

namespace isoink {

vec3 to_view(const Camera& camera, const vec3& d) {
    const vec3 up = glm::cross(camera.right(), camera.forward());
    return vec3(glm::dot(d, camera.right()), glm::dot(d, up), -glm::dot(d, camera.forward()));
}

namespace {

// One surface of the plan, traced and probed.
struct Traced {
    const Volume* volume;
    std::unique_ptr<IsoTracer> tracer;
    std::unique_ptr<FieldProbe> probe;
    double floor;  // gradients shorter count as zero (a millionth of the range per voxel)
};

// `measured`: with the probe for normals and curvatures (an opaque surface that only occludes
// needs none, nor a prefiltered copy of its volume).
Traced traced(const LoadedVolumes& loaded, const PlannedSurface& s, bool measured = true) {
    Traced t;
    t.volume = &loaded.volumes.at(s.volume);
    t.tracer = std::make_unique<IsoTracer>(*t.volume, loaded.blocks.at(s.volume), s.isovalue);
    // The normal and the curvatures by the kernel the surface's strokes measure with.
    const Kernel kernel = s.params ? s.params->kernel : Kernel::bspline3;
    if (measured)
        t.probe = std::make_unique<FieldProbe>(*t.volume, kernel, s.params && s.params->prefilter);
    const vec3 h = t.volume->grid().spacing;
    t.floor = 1e-9 / std::max({h.x, h.y, h.z}) + 1e-300;
    return t;
}

// The first crossing of `t` along the ray beyond t_min, or a negative t.
double first_crossing(const Traced& t, const Ray& ray, double t_min = 0.0) {
    std::array<SurfaceHit, 1> hit;
    CrossingCounters c;
    return t.tracer->find_crossings(ray, t_min, 1e30, hit, c) > 0 ? hit[0].t_world : -1.0;
}

struct Candidate {
    GaugeProbe probe;
    double t = 0.0;           // the crossing's ray parameter
    double curvedness = 0.0;  // √((k1² + k2²) / 2)
};

}  // namespace

std::vector<GaugeProbe> choose_probes(const LoadedVolumes& loaded, const FramePlan& plan,
                                      const Camera& camera, const Film& film,
                                      const ProbeOptions& o) {
    const int n = int(plan.surfaces.size());
    if (o.surface < 0 || o.surface >= n || o.target >= n)
        throw InputError("gauge: the surface to probe is not among the scene's " +
                         std::to_string(n) + " surfaces");
    const int W = film.width(), H = film.height(), side = std::min(W, H);
    const double edge = o.edge_px > 0.0 ? o.edge_px : 0.06 * side;
    const double ring = o.ring_px > 0.0 ? o.ring_px : std::max(12.0, 0.03 * side);
    const double max_slant = glm::radians(o.max_slant_deg);
    const Traced front = traced(loaded, plan.surfaces[std::size_t(o.surface)]);
    std::unique_ptr<Traced> behind;
    if (o.target >= 0)
        behind = std::make_unique<Traced>(traced(loaded, plan.surfaces[std::size_t(o.target)]));
    const double mm_per_px = 1.0 / camera.pixels_per_mm();

    // A probe of `t` at pixel (x, y), its crossing beyond t_min; false where it is unusable.
    const auto measure = [&](const Traced& t, int x, int y, double t_min, Candidate& c) {
        const Ray ray = camera.ray(x + 0.5, y + 0.5);
        c.t = first_crossing(t, ray, t_min);
        if (c.t < 0.0) return false;
        const vec3 p = ray.at(c.t);
        const Derivatives d = t.probe->at_world(p);
        const Curvature k = curvature_from_derivatives(d.gradient, d.hessian, t.floor);
        if (!k.valid) return false;
        // Toward the eye (a transparent surface's far side faces away: never its first
        // crossing), with the curvatures' signs following the normal.
        const double facing = glm::dot(k.normal, -ray.dir);
        const double sign = facing >= 0.0 ? 1.0 : -1.0;
        const vec3 nv = glm::normalize(to_view(camera, sign * k.normal));
        if (!(std::acos(std::clamp(nv.z, -1.0, 1.0)) <= max_slant)) return false;
        c.probe.pixel_x = x;
        c.probe.pixel_y = y;
        c.probe.world = p;
        c.probe.normal_view = nv;
        c.probe.k1 = sign * k.k1;
        c.probe.k2 = sign * k.k2;
        c.curvedness = std::sqrt(0.5 * (k.k1 * k.k1 + k.k2 * k.k2));
        return true;
    };
    // Opaque surfaces end a ray: a crossing behind one is not seen.
    std::vector<Traced> opaque;
    std::vector<int> opaque_index;
    for (int i = 0; i < n; ++i)
        if (plan.surfaces[std::size_t(i)].opacity >= 1.0) {
            opaque.push_back(traced(loaded, plan.surfaces[std::size_t(i)], false));
            opaque_index.push_back(i);
        }
    // Whether a crossing at t along the pixel's ray is seen: the film's first layer there is the
    // probed surface or a transparent one (not a CT plane or an opaque surface in front), and no
    // opaque surface but `self` crosses nearer.
    const auto seen = [&](int x, int y, const Ray& ray, double t, int self) {
        if (x < 0 || y < 0 || x >= W || y >= H) return false;
        const int id = int(film.surface_id(x, y));
        if (id < 0) return false;
        const bool transparent_layer = id < n && plan.surfaces[std::size_t(id)].opacity < 1.0;
        if (id != o.surface && !transparent_layer && film.depth(x, y) < t) return false;
        for (std::size_t q = 0; q < opaque.size(); ++q) {
            if (opaque_index[q] == self) continue;
            const double tq = first_crossing(opaque[q], ray);
            if (tq >= 0.0 && tq < t) return false;
        }
        return true;
    };
    // The ring around a probe sees its surface, at depths the surface's slant allows.
    const auto clear_ring = [&](const Traced& t, const Candidate& c, double t_min_ahead) {
        const double slope = std::tan(std::acos(std::clamp(c.probe.normal_view.z, 0.0, 1.0)));
        const double allowed = 2.0 * ring * mm_per_px * (slope + 0.5);
        for (int k = 0; k < 16; ++k) {
            const double a = 2.0 * M_PI * k / 16.0;
            const int x = int(std::lround(c.probe.pixel_x + ring * std::cos(a)));
            const int y = int(std::lround(c.probe.pixel_y + ring * std::sin(a)));
            const Ray ray = camera.ray(x + 0.5, y + 0.5);
            const double tf = first_crossing(front, ray);
            if (tf < 0.0 || !seen(x, y, ray, tf, -1)) return false;
            const double tq = &t == &front ? tf : first_crossing(t, ray, tf + t_min_ahead);
            if (tq < 0.0 || std::abs(tq - c.t) > allowed) return false;
            if (&t != &front && !seen(x, y, ray, tq, o.target)) return false;
        }
        return true;
    };

    const auto clear_of_annotations = [&](int x, int y) {
        const double px = x + 0.5, py = y + 0.5;
        const auto inside = [&](const AnnotationLayout::Rect& r, double grow) {
            return px >= r.x - grow && px <= r.x + r.w + grow && py >= r.y - grow &&
                   py <= r.y + r.h + grow;
        };
        if (o.free && !inside(*o.free, -ring)) return false;
        return std::none_of(o.keep_out.begin(), o.keep_out.end(),
                            [&](const AnnotationLayout::Rect& r) { return inside(r, ring); });
    };
    // Candidates on a jittered grid of 2 % of the side, inside the margins.
    std::vector<Candidate> on_front, on_target;
    std::uint64_t state = o.seed * 0x9E3779B97F4A7C15ull + 17;
    const double cell =
        o.spacing_px > 0.0 ? std::max(2.0, 0.5 * o.spacing_px) : std::max(4.0, 0.02 * side);
    int seen_cells = 0;  // candidates where the surface is seen: its visible area
    for (double gy = edge; gy < H - edge; gy += cell)
        for (double gx = edge; gx < W - edge; gx += cell) {
            const int x = int(gx + unit_double(splitmix64(state)) * cell);
            const int y = int(gy + unit_double(splitmix64(state)) * cell);
            if (x >= W - edge || y >= H - edge || !clear_of_annotations(x, y)) continue;
            Candidate c;
            if (!measure(front, x, y, 0.0, c)) continue;
            const Ray ray = camera.ray(x + 0.5, y + 0.5);
            if (!seen(x, y, ray, c.t, -1)) continue;
            ++seen_cells;
            // The film's depth is the nearest of its samples: a pixel it calls the probed
            // surface's but whose centre crosses far behind lies on an edge.
            if (int(film.surface_id(x, y)) == o.surface &&
                std::abs(film.depth(x, y) - c.t) > 2.0 * mm_per_px + 1e-3 * c.t)
                continue;
            if (clear_ring(front, c, 0.0)) on_front.push_back(c);
            if (behind) {
                Candidate b;
                b.probe.on_target = true;
                if (measure(*behind, x, y, c.t + 1e-6, b) && seen(x, y, ray, b.t, o.target) &&
                    clear_ring(*behind, b, 1e-6)) {
                    b.probe.on_target = true;
                    on_target.push_back(b);
                }
            }
        }

    // Apart by 9 % of the side, or closer on a surface that shows too little for the probes
    // asked for (0.8 √(visible area / count)), never closer than the ring's diameter.
    const double spacing =
        o.spacing_px > 0.0
            ? o.spacing_px
            : std::clamp(0.8 * std::sqrt(seen_cells * cell * cell / std::max(1, o.count)),
                         2.0 * ring, std::max(2.0 * ring, 0.09 * side));
    // Spread over the curvature: quantile bins of the curvedness, visited in turn, each bin's
    // candidates in a seeded order; a candidate too near a chosen probe (or one to avoid) is
    // passed over.
    std::vector<GaugeProbe> chosen;
    std::vector<GaugeProbe> taken = o.avoid;
    const auto pick = [&](std::vector<Candidate> all, int want) {
        if (want <= 0 || all.empty()) return;
        std::sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) {
            return a.curvedness < b.curvedness;
        });
        const int bins = std::clamp(want, 1, 4);
        std::vector<std::vector<Candidate>> bin{std::size_t(bins)};
        for (std::size_t i = 0; i < all.size(); ++i)
            bin[i * std::size_t(bins) / all.size()].push_back(all[i]);
        for (auto& b : bin)
            for (std::size_t i = b.size(); i > 1; --i)
                std::swap(b[i - 1], b[std::size_t(unit_double(splitmix64(state)) * double(i))]);
        std::vector<std::size_t> next(std::size_t(bins), 0);
        int got = 0;
        for (bool any = true; got < want && any;) {
            any = false;
            for (int k = 0; k < bins && got < want; ++k) {
                std::vector<Candidate>& b = bin[std::size_t(k)];
                while (next[std::size_t(k)] < b.size()) {
                    const Candidate& c = b[next[std::size_t(k)]++];
                    const bool near =
                        std::any_of(taken.begin(), taken.end(), [&](const GaugeProbe& q) {
                            return std::hypot(q.pixel_x - c.probe.pixel_x,
                                              q.pixel_y - c.probe.pixel_y) < spacing;
                        });
                    if (near) continue;
                    chosen.push_back(c.probe);
                    taken.push_back(c.probe);
                    ++got;
                    any = true;
                    break;
                }
            }
        }
    };
    const int on_t = behind ? std::clamp(o.target_count, 0, o.count) : 0;
    pick(on_front, o.count - on_t);
    pick(on_target, on_t);
    return chosen;
}

}  // namespace isoink
