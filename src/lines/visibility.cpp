#include "lines/visibility.h"

#include "surface/crossings.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <limits>

namespace isoink {
namespace {

bool visible_from_eye(const vec3& p, int surface, const std::vector<Occluder>& occluders,
                      const std::vector<IsoTracer>& tracers, const std::vector<Box>& bounds,
                      const Camera& camera, double offset) {
    const vec3 to_eye = camera.view_vector(p);
    const double t_max = camera.spec().projection == Projection::perspective
                             ? glm::length(camera.spec().eye - p)
                             : std::numeric_limits<double>::infinity();
    const Ray ray{p, to_eye};
    SurfaceHit hit[1];
    CrossingCounters cc;
    for (std::size_t i = 0; i < tracers.size(); ++i) {
        if (!occluders[i].opaque && occluders[i].surface != surface) continue;
        double t0 = offset, t1 = t_max;
        if (!clip_ray_to_box(ray, bounds[i], t0, t1)) continue;
        if (tracers[i].find_crossings(ray, t0, t1, hit, cc) > 0) return false;
    }
    return true;
}

}  // namespace

void compute_visibility(std::vector<Polyline>& lines, const std::vector<Occluder>& occluders,
                        const Camera& camera, int stride, double offset_mm,
                        VisibilityCounters* counters, const CancelToken* cancel) {
    std::vector<IsoTracer> tracers;
    std::vector<Box> bounds;
    for (const Occluder& o : occluders) {
        tracers.emplace_back(*o.volume, *o.blocks, o.isovalue);
        bounds.push_back(o.volume->grid().world_bounds());
    }
    stride = std::max(1, stride);
    std::atomic<std::uint64_t> tested{0}, hidden{0}, total{0};
    tbb::parallel_for(std::size_t(0), lines.size(), [&](std::size_t li) {
        check_cancel(cancel);
        Polyline& l = lines[li];
        const std::size_t n = l.points.size();
        l.visible.assign(n, true);
        std::vector<signed char> known(n, -1);
        auto test = [&](std::size_t i) {
            if (known[i] < 0) {
                known[i] = visible_from_eye(l.points[i], l.surface, occluders, tracers, bounds,
                                            camera, offset_mm)
                               ? 1
                               : 0;
                ++tested;
            }
            return known[i] == 1;
        };
        for (std::size_t i = 0; i < n; i += std::size_t(stride)) {
            const std::size_t j = std::min(i + std::size_t(stride), n - 1);
            const bool a = test(i), b = test(j);
            for (std::size_t k = i + 1; k < j; ++k) {
                if (a == b)
                    l.visible[k] = a;
                else
                    l.visible[k] = test(k);  // the answer changes in this stretch: test each
            }
            l.visible[i] = a;
            l.visible[j] = b;
        }
        std::uint64_t h = 0;
        for (bool v : l.visible) h += !v;
        hidden += h;
        total += n;
    });
    if (counters) *counters = VisibilityCounters{total.load(), tested.load(), hidden.load()};
}

}  // namespace isoink
