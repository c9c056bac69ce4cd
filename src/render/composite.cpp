#include "render/composite.h"

#include "core/color.h"
#include "volume/voxel_view.h"

#include <algorithm>
#include <cmath>

namespace isoink {

SurfaceGrid surface_grid(const Volume& volume) {
    const Grid& g = volume.grid();
    const vec3 s = g.spacing;
    SurfaceGrid out;
    out.resolution_mm = resolution_fraction * std::max({s.x, s.y, s.z});
    out.gradient_to_world = glm::transpose(glm::inverse(g.index_to_world_linear()));
    return out;
}

// The unit normal at a crossing, pointing toward lower values; facing the viewer where the
// gradient vanishes or overflows (counted).
vec3 Compositor::normal(const SurfaceHit& h, const Ray& ray, RenderCounters& counters) const {
    const SurfaceLayer& s = surfaces_[std::size_t(h.surface)];
    const vec3 g_index = dispatch_sample_type(s.volume->type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        return VoxelView<T>(*s.volume).gradient(h.p_index);
    });
    const vec3 g = grids_[std::size_t(h.surface)].gradient_to_world * g_index;
    const double len = glm::length(g);
    if (!(len > 0.0) ||
        !std::isfinite(len)) {  // relative to nothing: a field scaled by 1e-30 is still a field
        ++counters.zero_gradient_normals;
        return -ray.dir;
    }
    return -g / len;
}

void Compositor::plan(const Ray& ray, std::vector<SurfaceHit>& m, std::vector<SurfaceHit>& order,
                      std::vector<Layer>& layers, ShadeQueue& queue, SampleResult& r,
                      RenderCounters& counters) const {
    const int n_surf = int(surfaces_.size());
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
        return h.surface < n_surf ? surfaces_[std::size_t(h.surface)].opacity >= 1.0
                                  : planes_[std::size_t(h.surface - n_surf)].opacity >= 1.0;
    };
    const auto resolution = [&](const SurfaceHit& h) {
        return h.surface < n_surf ? grids_[std::size_t(h.surface)].resolution_mm : 0.0;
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
        if (m[j].t_world - m[first].t_world > reach_) break;
        if (m[j].surface < m[end].surface && close(m[j], m[first])) end = j;
    }
    order.clear();
    for (std::size_t j = 0; j < m.size(); ++j)
        if (end == m.size() ||
            (j != end && !opaque(m[j]) && (m[j].t_world <= m[end].t_world || close(m[j], m[end]))))
            order.push_back(m[j]);
    if (end < m.size()) order.push_back(m[end]);
    // The layers, until their opacity reaches the termination threshold.
    layers.clear();
    double alpha = 0.0;
    for (const SurfaceHit& h : order) {
        if (r.id < 0) {
            r.id = h.surface;
            r.depth = h.t_world;
        }
        ++counters.hits;
        Layer layer;
        if (h.surface >= n_surf) {
            // A slice plane: the window's grey is a display value, unshaded.
            ++counters.plane_hits;
            layer.opacity = std::clamp(planes_[std::size_t(h.surface - n_surf)].opacity, 0.0, 1.0);
            layer.color = vec3(srgb_to_linear(h.p_index.x));
        } else {
            const SurfaceLayer& s = surfaces_[std::size_t(h.surface)];
            double a = std::clamp(s.opacity, 0.0, 1.0), cover = 0.0;
            if (s.texture && s.texture->marks()) {
                // A covered point takes the mark's colour and becomes opaque in proportion.
                ++counters.texture_queries;
                const double c = s.texture->coverage(ray.at(h.t_world));
                if (c > 0.0) {
                    ++counters.texture_covered;
                    cover = c;
                    a = a + (1.0 - a) * cover;
                }
            }
            layer.opacity = a;
            layer.slot = long(queue.push(normal(h, ray, counters), -ray.dir, s.color,
                                         cover > 0.0 ? s.texture->color : vec3(0.0), cover));
        }
        layers.push_back(layer);
        alpha += (1.0 - alpha) * layer.opacity;
        if (alpha >= settings_.termination_alpha) {
            ++counters.early_terminations;
            break;
        }
    }
}

void Compositor::finish(const std::vector<Layer>& layers, const ShadeQueue& queue,
                        SampleResult& r) const {
    double alpha = 0.0;
    vec3 color(0.0);
    for (const Layer& layer : layers) {
        const vec3 c = layer.slot < 0 ? layer.color : queue.color(std::size_t(layer.slot));
        color += (1.0 - alpha) * layer.opacity * c;
        alpha += (1.0 - alpha) * layer.opacity;
    }
    // The background shows through what the surfaces leave.
    const vec4 bg(settings_.background);
    const double bg_a = std::clamp(bg.a, 0.0, 1.0);
    color += (1.0 - alpha) * bg_a * vec3(bg);
    const double total_alpha = alpha + (1.0 - alpha) * bg_a;
    r.rgba = vec4(color, total_alpha);
}

}  // namespace isoink
