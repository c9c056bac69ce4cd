// The stroke pipeline on the dose phantom: marching cubes, centres, curvature, slabs + BVH, each
// timed (median of REPS), the stroke count, and the render cost of strokes over the plain
// transparent surface. Then marching cubes alone on a NRRD file (for the side-by-side run with
// VTK's flying edges in bench/run.sh). Prints Markdown.
//
// usage: isoink_bench_strokes [N] [REPS]            the pipeline at N³ (default 256)
//        isoink_bench_strokes --mc FILE ISO [REPS]  marching cubes on FILE, JSON timings
#include "bench_timing.h"
#include "render/render.h"
#include "strokes/centres.h"
#include "strokes/slab_bvh.h"
#include "strokes/slabs.h"
#include "strokes/texture.h"
#include "surface/curvature.h"
#include "surface/marching_cubes.h"
#include "volume/kernels.h"
#include "volume/load_volume.h"
#include "volume/phantoms.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>

using namespace isoink;

namespace {

using bench::median;
using bench::seconds;

int marching_cubes_only(const char* file, double iso, int reps) {
    const Volume v = load_volume(file);
    const Macrocells blocks(v);
    std::vector<double> t;
    std::size_t triangles = 0;
    for (int r = 0; r < reps; ++r) {
        TriangleMesh mesh;
        t.push_back(seconds([&] { mesh = marching_cubes(v, blocks, iso); }));
        triangles = mesh.triangle_count();
    }
    const ivec3 d = v.dims();
    std::printf("{\"seconds\": %.6f, \"triangles\": %zu, \"cells\": %llu}\n", median(t), triangles,
                static_cast<unsigned long long>(std::uint64_t(d.x - 1) * (d.y - 1) * (d.z - 1)));
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc >= 4 && std::strcmp(argv[1], "--mc") == 0)
        return marching_cubes_only(argv[2], std::atof(argv[3]), argc > 4 ? std::atoi(argv[4]) : 3);
    const int n = argc > 1 ? std::atoi(argv[1]) : 256;
    const int reps = argc > 2 ? std::atoi(argv[2]) : 3;
    const Volume dose = make_phantom("dose", {{"size", double(n)}});
    const Volume target = make_phantom("dose_target", {{"size", double(n)}});
    const Macrocells bd(dose), bt(target);
    const StrokeStyle style{9.0, 0.8, 0.5, 95.0};
    std::vector<double> t_mc, t_centres, t_curv, t_bvh;
    std::size_t triangles = 0, strokes = 0;
    std::unique_ptr<Slabs> slabs;
    std::unique_ptr<SlabBvh> bvh;
    for (int r = 0; r < reps; ++r) {
        TriangleMesh mesh;
        std::vector<vec3> centres;
        std::vector<Curvature> curv;
        t_mc.push_back(seconds([&] { mesh = marching_cubes(dose, bd, 30.0); }));
        t_centres.push_back(
            seconds([&] { centres = select_centres(triangle_centres(mesh), 3.5, 1); }));
        t_curv.push_back(seconds([&] {
            const FieldProbe probe(dose, Kernel::bspline3);
            curv.resize(centres.size());
            tbb::parallel_for(std::size_t(0), centres.size(), [&](std::size_t k) {
                const Derivatives d = probe.at_world(centres[k]);
                curv[k] = curvature_from_derivatives(d.gradient, d.hessian, 1e-9);
            });
        }));
        bvh.reset();
        t_bvh.push_back(seconds([&] {
            slabs = std::make_unique<Slabs>(curvature_slabs(centres, curv, style));
            bvh = std::make_unique<SlabBvh>(*slabs);
        }));
        triangles = mesh.triangle_count();
        strokes = slabs->size();
    }
    const double total = median(t_mc) + median(t_centres) + median(t_curv) + median(t_bvh);
    std::printf(
        "## Stroke pipeline: dose phantom %d³, 30 Gy isodose, spacing 3.5 mm (2 threads, median of "
        "%d)\n\n",
        n, reps);
    std::printf("| stage | ms |\n|---|---|\n");
    std::printf("| marching_cubes (%zu triangles) | %.1f |\n", triangles, 1e3 * median(t_mc));
    std::printf("| centres (%zu strokes) | %.1f |\n", strokes, 1e3 * median(t_centres));
    std::printf("| curvature (B-spline, at the centres) | %.1f |\n", 1e3 * median(t_curv));
    std::printf("| bvh (slabs + Embree build) | %.1f |\n", 1e3 * median(t_bvh));
    std::printf("| **total** | **%.1f** |\n\n", 1e3 * total);

    SurfaceTexture texture;
    texture.kind = &texture_kind(TextureType::strokes);
    texture.color = vec3(0.05, 0.12, 0.35);
    texture.bvh = std::move(bvh);
    std::vector<SurfaceLayer> layers(2);
    layers[0] = SurfaceLayer{&dose, &bd, 30.0, vec3(0.25, 0.45, 0.95), 0.3, true, nullptr};
    layers[1] = SurfaceLayer{&target, &bt, 0.0, vec3(0.85, 0.12, 0.15), 1.0, false, nullptr};
    CameraSpec spec;
    spec.eye = orbit_eye(vec3(0), 35, 25, 330);
    spec.target = vec3(0);
    const Camera cam(spec, 1024, 1024);
    RenderSettings settings;
    std::vector<double> plain, stroked;
    for (int r = 0; r < reps; ++r) {
        Film f(1024, 1024);
        layers[0].texture = nullptr;
        plain.push_back(seconds([&] { render(layers, cam, ShadingParams{}, settings, f); }));
        layers[0].texture = &texture;
        stroked.push_back(seconds([&] { render(layers, cam, ShadingParams{}, settings, f); }));
    }
    std::printf(
        "Render at 1024², 1 sample: plain transparent %.1f ms, with strokes %.1f ms (%.2f×).\n",
        1e3 * median(plain), 1e3 * median(stroked), median(stroked) / median(plain));
    return 0;
}
