// Micro-benchmarks: the exact roots of one cell, and one ray's crossings on the dose phantom by
// the exact walk and by the marcher at two steps.
#include "core/camera.h"
#include "surface/crossings.h"
#include "surface/trilinear_roots.h"
#include "volume/phantoms.h"

#include <benchmark/benchmark.h>

#include <random>

using namespace isoink;

static void BM_CellRoots(benchmark::State& state) {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1, 1), w(0, 1);
    std::vector<CellSegment> segs(1024);
    for (CellSegment& s : segs) {
        for (double& v : s.v) v = u(rng);
        s.entry = vec3(0, w(rng), w(rng));
        s.dir = glm::normalize(vec3(1, 0.3 * u(rng), 0.3 * u(rng)));
        s.s_max = 0.9;
    }
    std::size_t i = 0;
    for (auto _ : state) {
        bool positive = true;
        double roots[3];
        benchmark::DoNotOptimize(cell_roots(segs[i++ & 1023], positive, roots));
    }
}
BENCHMARK(BM_CellRoots);

struct DoseRays {
    Volume dose = make_phantom("dose", {{"size", 128}});
    Macrocells blocks{dose};
    std::vector<Ray> rays;
    DoseRays() {
        std::mt19937_64 rng(2);
        std::uniform_real_distribution<double> u(-40, 40);
        for (int i = 0; i < 4096; ++i) {
            const vec3 eye = orbit_eye(vec3(0), 35, 25, 330);
            rays.push_back(Ray{eye, glm::normalize(vec3(u(rng), u(rng), u(rng)) - eye)});
        }
    }
};

static void BM_RayExact(benchmark::State& state) {
    static DoseRays d;
    const IsoTracer tracer(d.dose, d.blocks, 30.0);
    SurfaceHit hits[64];
    CrossingCounters cc;
    std::size_t i = 0;
    for (auto _ : state)
        benchmark::DoNotOptimize(tracer.find_crossings(d.rays[i++ & 4095], 0, 1e9, hits, cc));
}
BENCHMARK(BM_RayExact);

static void BM_RayMarch(benchmark::State& state) {
    static DoseRays d;
    const IsoTracer tracer(d.dose, d.blocks, 30.0);
    SurfaceHit hits[64];
    CrossingCounters cc;
    const double step = state.range(0) / 100.0;
    std::size_t i = 0;
    for (auto _ : state)
        benchmark::DoNotOptimize(
            tracer.march_crossings(d.rays[i++ & 4095], 0, 1e9, step, hits, cc));
}
BENCHMARK(BM_RayMarch)->Arg(126)->Arg(31);  // one cell and a quarter cell (1.26 mm spacing)

BENCHMARK_MAIN();
