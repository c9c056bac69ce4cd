// The tile loop: supersampled rays through every pixel, crossings of all surfaces merged in ray
// order, shaded and composited front to back with early termination.
#pragma once

#include "core/camera.h"
#include "render/film.h"
#include "render/shading.h"
#include "strokes/texture.h"
#include "surface/crossings.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace isoink {

struct SurfaceLayer {
    const Volume* volume = nullptr;
    const Macrocells* blocks = nullptr;
    double isovalue = 0.0;
    vec3 color{0.8};
    double opacity = 1.0;                     // 1: opaque, ends the ray
    bool first_crossing_only = false;         // count only the first crossing (Interrante §8)
    const SurfaceTexture* texture = nullptr;  // opaque marks on the surface, or none
};

// A slice plane through a volume (a CT), drawn where it lies inside the volume's sample
// lattice as the windowed, trilinearly interpolated value: display grey
// clamp((v − (level − width/2)) / width, 0, 1), unshaded (DESIGN.md "Figures").
struct PlaneLayer {
    const Volume* volume = nullptr;
    vec3 normal{0.0, 0.0, 1.0};  // unit
    double offset = 0.0;         // the plane is x·normal = offset (mm)
    double window_width = 400.0, window_level = 40.0;
    double opacity = 1.0;                 // 1: opaque, ends the ray
    Box clip{vec3(-1e300), vec3(1e300)};  // drawn only inside this box (world mm)
};

// The display grey of a windowed value (0 … 1).
double window_value(double v, double width, double level);

// Where the ray meets the plane inside its volume's lattice, at 0 < t ≤ t_max: t and the
// windowed grey. False for a ray parallel to the plane or a point outside the lattice.
bool plane_hit(const PlaneLayer& p, const Ray& ray, double t_max, double& t, double& grey);

struct RenderSettings {
    int samples = 1;               // per pixel, stratified; 1 = the pixel centre
    std::uint64_t seed = 1;        // jitter seed
    fvec4 background{1, 1, 1, 1};  // straight (not premultiplied) linear RGBA
    IntersectMethod method = IntersectMethod::exact;
    double step_mm = 0.5;  // marcher only
    WalkOptions walk;      // exact method only: how empty space is skipped (same crossings)
    double termination_alpha = 0.995;
    int max_crossings = 64;  // per surface per ray
    bool serial = false;     // one thread, same bits
    // Trace 4 × 2 neighbouring pixels at once — their camera rays, walks and shading in SIMD
    // lanes — or one ray at a time: the same bits either way. Unset: packets where they are
    // faster (uses_packets).
    std::optional<bool> packets;
};

struct RenderCounters {
    std::uint64_t rays = 0;
    std::uint64_t hits = 0;  // crossings composited
    std::uint64_t cells = 0, blocks = 0, blocks_skipped = 0, samples = 0;
    std::uint64_t cells_skipped = 0, leaps = 0;  // exact walk: cells passed by mask, cube leaps
    std::uint64_t zero_gradient_normals = 0;     // fell back to facing the viewer
    std::uint64_t early_terminations = 0;
    std::uint64_t texture_queries = 0, texture_covered = 0;
    std::uint64_t plane_hits = 0;
    void add(const RenderCounters& o);
};

// progress(fraction done) is called after each tile, from worker threads (serialise inside).
// Film ids: surface i is i, plane j is (surfaces) + j.
RenderCounters render(const std::vector<SurfaceLayer>& surfaces,
                      const std::vector<PlaneLayer>& planes, const Camera& camera,
                      const ShadingParams& shading, const RenderSettings& settings, Film& film,
                      const std::function<void(double)>& progress = {});

// Surfaces alone.
inline RenderCounters render(const std::vector<SurfaceLayer>& surfaces, const Camera& camera,
                             const ShadingParams& shading, const RenderSettings& settings,
                             Film& film, const std::function<void(double)>& progress = {}) {
    return render(surfaces, {}, camera, shading, settings, film, progress);
}

// Whether a render with these settings traces packets: as set, else when the instruction set
// in use is AVX-512 or AVX2 (measured faster there; on SSE4 slower: bench/README.md).
bool uses_packets(const RenderSettings& settings);

// The jitter of sample `index` of pixel (x, y): a hash, so every thread count gives the same bits.
vec2 sample_offset(int x, int y, int index, int samples, std::uint64_t seed);

}  // namespace isoink
