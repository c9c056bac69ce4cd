// One cancellation token reaches every long loop: a cancelled token stops marching cubes, the
// centres' greedy pass, the line searches and the whole pipeline with Cancelled (and the same
// work without a token, or with one never cancelled, gives the same result as before). The
// Python module's Ctrl-C (tests/python) and a batch's --job-time-limit (app_batch_test) cancel
// tokens from outside while the work runs.
#include "core/cancel.h"

#include "lines/brute_force.h"
#include "lines/seeded_search.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene.h"
#include "strokes/centres.h"
#include "surface/marching_cubes.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace isoink {
namespace {

TEST(Cancel, EveryLongLoopStopsOnACancelledToken) {
    const Volume v = make_phantom("torus", {{"size", 48}});
    const Macrocells b(v);
    CancelToken live, cancelled;
    cancelled.cancel("test");
    const TriangleMesh mesh = marching_cubes(v, b, 0.0, nullptr, false, &live);
    EXPECT_EQ(mesh.vertices, marching_cubes(v, b, 0.0).vertices);
    EXPECT_THROW(marching_cubes(v, b, 0.0, nullptr, false, &cancelled), Cancelled);

    const std::vector<vec3> candidates = triangle_centres(mesh);
    EXPECT_EQ(select_centres(candidates, 2.0, 7, {}, nullptr, &live),
              select_centres(candidates, 2.0, 7));
    EXPECT_THROW(select_centres(candidates, 2.0, 7, {}, nullptr, &cancelled), Cancelled);

    CameraSpec spec;
    spec.eye = vec3(0, -200, 40);
    const Camera camera(spec, 64, 64);
    LineFunction fn;
    fn.kind = LineType::contour;
    fn.camera = &camera;
    EXPECT_EQ(find_segments_brute(v, b, 0.0, fn, nullptr, &live).size(),
              find_segments_brute(v, b, 0.0, fn).size());
    EXPECT_THROW(find_segments_brute(v, b, 0.0, fn, nullptr, &cancelled), Cancelled);
    SeedingOptions o;
    o.probes = 64;
    o.cancel = &cancelled;
    EXPECT_THROW(find_segments_seeded(v, b, 0.0, fn, o), Cancelled);
}

TEST(Cancel, APipelineCancelledWhileItRunsStopsWithTheTokensReason) {
    // Strokes and lines on a 1200² image: about a second of work at 2 cores.
    const Scene scene =
        parse_scene(parse_scene_text(R"({"volumes": {"t": {"phantom": "torus", "size": 96}},
            "surfaces": [{"volume": "t", "isovalue": 0, "opacity": 0.5,
                          "texture": {"type": "strokes"}}],
            "lines": {"surfaces": [0], "suggestive": true},
            "image": {"width": 1200, "height": 1200, "samples": 4}})",
                                     "test"),
                    "test", ".");
    CancelToken token;
    PipelineOptions options;
    options.cancel = &token;
    std::thread canceller([&token] {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        token.cancel("stale view");
    });
    const auto start = std::chrono::steady_clock::now();
    Report report;
    try {
        render_products(scene, report, options);
        ADD_FAILURE() << "the render finished before it was cancelled";
    } catch (const Cancelled& e) {
        EXPECT_STREQ(e.what(), "stale view");
    }
    canceller.join();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Uncancelled, the same render takes several times as long (measured below).
    const auto full_start = std::chrono::steady_clock::now();
    Report full_report;
    render_products(scene, full_report);
    const double full =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - full_start).count();
    EXPECT_LT(seconds, 0.1 + 0.5 * (full - 0.1)) << "stopped after " << seconds << " s of " << full;
}

}  // namespace
}  // namespace isoink
