// Whole-render benchmarks, run side by side in one process: the dose phantom at 256³ into
// 1024² with two surfaces at 1 and 2 threads (alternating, medians), and the fixed-step marcher
// against the exact intersection — time and image error at each step. Prints a Markdown table.
#include "bench_timing.h"
#include "core/simd.h"
#include "render/render.h"
#include "volume/phantoms.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace isoink;

namespace {

using bench::median;
using bench::seconds;

struct Errors {
    double rmse = 0, max = 0;
};

Errors image_error(const Film& ref, const Film& f) {
    Errors e;
    double se = 0;
    for (std::size_t i = 0; i < ref.rgba_data().size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double d = std::abs(double(ref.rgba_data()[i][c]) - f.rgba_data()[i][c]);
            se += d * d;
            e.max = std::max(e.max, d);
        }
    e.rmse = std::sqrt(se / (3.0 * ref.rgba_data().size()));
    return e;
}

}  // namespace

int main(int argc, char** argv) {
    const int n = argc > 1 ? std::atoi(argv[1]) : 256;
    const int size = argc > 2 ? std::atoi(argv[2]) : 1024;
    const int reps = argc > 3 ? std::atoi(argv[3]) : 3;
    const std::string mode = argc > 4 ? argv[4] : "";
    const bool exact_only = mode == "exact" || mode == "packets";  // skip the marcher
    const Volume dose = make_phantom("dose", {{"size", double(n)}});
    const Volume target = make_phantom("dose_target", {{"size", double(n)}});
    const Macrocells bd(dose), bt(target);
    std::vector<SurfaceLayer> layers(2);
    layers[0] = SurfaceLayer{&dose, &bd, 30.0, vec3(0.25, 0.45, 0.95), 0.3, false};
    layers[1] = SurfaceLayer{&target, &bt, 0.0, vec3(0.85, 0.12, 0.15), 1.0, false};
    CameraSpec spec;
    spec.eye = orbit_eye(vec3(0), 35, 25, 330);
    spec.target = vec3(0);
    const Camera cam(spec, size, size);
    const ShadingParams shading;

    auto timed = [&](const RenderSettings& s, int threads, Film& film,
                     RenderCounters* c = nullptr) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        const auto t0 = std::chrono::steady_clock::now();
        RenderCounters rc = render(layers, cam, shading, s, film);
        const double sec =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (c) *c = rc;
        return sec;
    };

    std::printf("## Raycast: dose phantom %d³ (float32), %d² pixels, 1 sample, 2 surfaces\n\n", n,
                size);
    RenderSettings exact;
    if (mode == "one" || mode == "lanes") {
        // One path alone, REPS frames on one thread: what to run under perf.
        RenderSettings s;
        s.packets = mode == "lanes";
        std::vector<double> t;
        for (int r = 0; r < reps; ++r) {
            Film f(size, size);
            t.push_back(timed(s, 1, f));
        }
        std::printf("%s: %.1f ms per frame (median of %d)\n", mode.c_str(), 1e3 * median(t), reps);
        return 0;
    }
    if (mode == "packets") {
        // Rays one at a time against packets of 4 × 2 on each instruction set, one thread,
        // alternating in this process: the rays per second per core, and whether the bits agree.
        RenderSettings one, lanes;
        one.packets = false;
        lanes.packets = true;
        Film ref_one(size, size);
        timed(one, 1, ref_one);
        const std::vector<std::string> isas = simd_targets_available();
        std::vector<double> t_one;
        std::vector<std::vector<double>> t_isa(isas.size());
        std::vector<bool> same(isas.size(), true);
        for (int r = 0; r < reps; ++r) {
            Film f(size, size);
            t_one.push_back(timed(one, 1, f));
            for (std::size_t k = 0; k < isas.size(); ++k) {
                limit_simd(isas[k]);
                Film g(size, size);
                t_isa[k].push_back(timed(lanes, 1, g));
                same[k] = same[k] && g.rgba_data() == ref_one.rgba_data() &&
                          g.depth_data() == ref_one.depth_data();
            }
            limit_simd("best");
        }
        const double rays = double(size) * size;
        std::printf(
            "| path | ms per frame, 1 thread (median of %d) | rays per second per core | "
            "speed-up | same bits |\n|---|---|---|---|---|\n",
            reps);
        std::printf("| one ray at a time | %.1f | %.3g | 1.00 | — |\n", 1e3 * median(t_one),
                    rays / median(t_one));
        for (std::size_t k = 0; k < isas.size(); ++k)
            std::printf("| packets, %s | %.1f | %.3g | %.2f | %s |\n", isas[k].c_str(),
                        1e3 * median(t_isa[k]), rays / median(t_isa[k]),
                        median(t_one) / median(t_isa[k]), same[k] ? "yes" : "NO");
        return 0;
    }
    Film ref(size, size);
    RenderCounters counters;
    timed(exact, 2, ref, &counters);  // warm-up, and the reference image
    std::vector<double> t1, t2;
    for (int r = 0; r < reps; ++r) {
        Film f(size, size);
        t1.push_back(timed(exact, 1, f));
        t2.push_back(timed(exact, 2, f));
    }
    const double rays = double(size) * size;
    std::printf("| threads | ms per frame (median of %d) | rays per second |\n|---|---|---|\n",
                reps);
    std::printf("| 1 | %.1f | %.3g |\n", 1e3 * median(t1), rays / median(t1));
    std::printf("| 2 | %.1f | %.3g |\n", 1e3 * median(t2), rays / median(t2));
    std::printf(
        "\n2 threads / 1 thread speed-up: %.2f×. Crossings per ray %.2f, cells per ray %.1f, "
        "cells passed by their mask per ray %.1f, macrocell steps per ray %.1f (leaps %.1f), of "
        "them skipped %.0f%%.\n\n",
        median(t1) / median(t2), double(counters.hits) / rays, double(counters.cells) / rays,
        double(counters.cells_skipped) / rays, double(counters.blocks) / rays,
        double(counters.leaps) / rays,
        100.0 * counters.blocks_skipped / std::max<double>(1, counters.blocks));

    // Each way of skipping empty space alone and together, alternating in this process, at 2
    // threads: the same image every time (the walk's answers do not change), other times.
    std::printf("## Empty-space skipping, step by step (2 threads, exact, 1 sample)\n\n");
    std::printf(
        "| walk | ms per frame (median of %d) | cells read per ray | cells passed by mask per "
        "ray | macrocell steps per ray | same image |\n|---|---|---|---|---|---|\n",
        reps);
    const struct {
        const char* name;
        WalkOptions walk;
    } walks[] = {{"macrocells, flat", {true, false, false}},
                 {"+ leaps", {true, true, false}},
                 {"+ cell masks", {true, false, true}},
                 {"+ leaps + cell masks (default)", {true, true, true}}};
    std::vector<std::vector<double>> wt(std::size(walks));
    std::vector<RenderCounters> wc(std::size(walks));
    std::vector<bool> same(std::size(walks), true);
    for (int r = 0; r < reps; ++r)
        for (std::size_t w = 0; w < std::size(walks); ++w) {
            RenderSettings s;
            s.walk = walks[w].walk;
            Film f(size, size);
            wt[w].push_back(timed(s, 2, f, &wc[w]));
            same[w] = same[w] && f.rgba_data() == ref.rgba_data();
        }
    for (std::size_t w = 0; w < std::size(walks); ++w)
        std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %s |\n", walks[w].name, 1e3 * median(wt[w]),
                    double(wc[w].cells) / rays, double(wc[w].cells_skipped) / rays,
                    double(wc[w].blocks) / rays, same[w] ? "yes" : "NO");
    std::printf("\n");
    if (exact_only) return 0;

    // Equal error: both methods at 1 sample against a 16-sample exact reference, so the exact
    // method's own error (pixel aliasing) is the bar the marcher must reach.
    std::printf("## Exact intersection against the fixed-step marcher (2 threads, 1 sample)\n\n");
    std::printf(
        "Linear RGB error against the exact image at the same sampling (the intersection error\n"
        "alone) and against a 16-sample exact reference (what a viewer sees, pixel aliasing "
        "included).\n"
        "0.5/255 ≈ 0.00196 is half an 8-bit step.\n\n");
    RenderSettings reference_settings;
    reference_settings.samples = 16;
    Film reference(size, size);
    timed(reference_settings, 2, reference);
    const Errors exact_err = image_error(reference, ref);
    std::printf(
        "| method | step (mm) | ms per frame | RMSE vs exact | max vs exact | RMSE vs reference | "
        "max vs reference | time / exact |\n|---|---|---|---|---|---|---|---|\n");
    std::printf("| exact | — | %.1f | 0 | 0 | %.2e | %.2e | 1.00 |\n", 1e3 * median(t2),
                exact_err.rmse, exact_err.max);
    RenderSettings march;
    march.method = IntersectMethod::march;
    const double spacing = dose.grid().spacing.x;
    double equal_error_step = 0, equal_error_time = 0;
    for (double cells : {4.0, 2.0, 1.0, 0.5, 0.25, 0.125, 0.0625}) {
        march.step_mm = cells * spacing;
        std::vector<double> t;
        Film f(size, size);
        for (int r = 0; r < reps; ++r) t.push_back(timed(march, 2, f));
        const Errors e = image_error(reference, f), own = image_error(ref, f);
        std::printf("| march | %.4f (%.4g cell) | %.1f | %.2e | %.2e | %.2e | %.2e | %.2f |\n",
                    march.step_mm, cells, 1e3 * median(t), own.rmse, own.max, e.rmse, e.max,
                    median(t) / median(t2));
        if (equal_error_step == 0 && e.rmse <= 1.05 * exact_err.rmse) {
            equal_error_step = march.step_mm;
            equal_error_time = median(t);
        }
    }
    if (equal_error_step > 0)
        std::printf(
            "\nAt equal error (RMSE against the reference within 5%% of exact's) the marcher needs "
            "a %.4f mm step and %.2f× "
            "the exact method's time.\n",
            equal_error_step, equal_error_time / median(t2));
    else
        std::printf("\nNo step tried brings the marcher within 5%% of the exact method's RMSE.\n");
    return 0;
}
