// Burns et al.'s Figure 7 on isoink: a real volume made band-limited (resampled to 64³ with the
// approximating cubic B-spline) and upsampled (interpolating cubic B-spline) to 128³, 256³ and
// 512³ over the same 63 mm cube; an animation in which the camera circles twice while the
// isovalue sweeps its range. For each size: cells on the volume, on the isosurface and on
// contours; ms per frame for the seeded search, the seeded search with visibility and brute force
// (both searches on one thread, and brute force on all); recall per frame for previous-frame seeds
// alone and with probes; visibility at stride 4 against stride 1 (time, vertices labelled
// differently). Prints Markdown.
//
// usage: isoink_bench_lines VOLUME.nrrd ISO_FIRST ISO_LAST [FRAMES] [SIZES...]
#include "bench_timing.h"
#include "lines/brute_force.h"
#include "lines/cell_lines.h"
#include "lines/line_field.h"
#include "lines/seeded_search.h"
#include "lines/visibility.h"
#include "metrics/line_agreement.h"
#include "volume/kernels.h"
#include "volume/load_volume.h"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

using namespace isoink;

namespace {

using bench::median;
using bench::seconds;

int probe_factor = 1, descent_stride = 4;
bool smooth_kernel = false;  // LINE_KERNEL=bspline3: n̂ from the B-spline (the scenes' default)

constexpr double extent_mm = 63.0;

Grid cube_grid(int n) {
    Grid g;
    g.dims = ivec3(n);
    g.spacing = vec3(extent_mm / (n - 1));
    return g;
}

// The source sampled with the approximating B-spline (a low-pass) on a 64³ grid over its extent.
Volume band_limited_64(const Volume& source) {
    const FieldProbe probe(source, Kernel::bspline3, false);
    Volume out(cube_grid(64), SampleType::float32);
    float* s = out.samples<float>();
    const vec3 scale = vec3(source.dims() - 1) / 63.0;
    tbb::parallel_for(0, 64, [&](int k) {
        for (int j = 0; j < 64; ++j)
            for (int i = 0; i < 64; ++i)
                s[out.linear_index(i, j, k)] = float(probe.at_index(vec3(i, j, k) * scale).value);
    });
    return out;
}

double bspline3(double t) {
    t = std::abs(t);
    if (t < 1.0) return 2.0 / 3.0 - t * t + 0.5 * t * t * t;
    if (t < 2.0) return (2.0 - t) * (2.0 - t) * (2.0 - t) / 6.0;
    return 0.0;
}

// One axis of the interpolating cubic B-spline: `in` (coefficients) of size n_in along `axis`
// to n_out samples over the same extent; the other two axes keep their sizes.
std::vector<double> upsample_axis(const std::vector<double>& in, ivec3 dims, int axis, int n_out) {
    ivec3 od = dims;
    od[axis] = n_out;
    std::vector<double> out(std::size_t(od.x) * od.y * od.z);
    const int n_in = dims[axis];
    const double scale = double(n_in - 1) / double(n_out - 1);
    tbb::parallel_for(0, od.z, [&](int z) {
        for (int y = 0; y < od.y; ++y)
            for (int x = 0; x < od.x; ++x) {
                ivec3 o(x, y, z);
                const double u = o[axis] * scale;
                const int base = int(std::floor(u));
                double v = 0.0;
                for (int t = base - 1; t <= base + 2; ++t) {
                    int m = t < 0 ? -t : t;  // mirror boundaries, as the prefilter assumes
                    if (m > n_in - 1) m = 2 * (n_in - 1) - m;
                    ivec3 q = o;
                    q[axis] = std::clamp(m, 0, n_in - 1);
                    v += in[std::size_t(q.x) +
                            std::size_t(dims.x) * (q.y + std::size_t(dims.y) * q.z)] *
                         bspline3(u - t);
                }
                out[std::size_t(x) + std::size_t(od.x) * (y + std::size_t(od.y) * z)] = v;
            }
    });
    return out;
}

Volume upsample(const Volume& base, int n) {
    const ivec3 d = base.dims();
    std::vector<double> c(base.grid().voxel_count());
    const float* s = base.samples<float>();
    for (std::size_t i = 0; i < c.size(); ++i) c[i] = s[i];
    bspline_prefilter(c.data(), d);
    ivec3 dims = d;
    for (int axis = 0; axis < 3; ++axis) {
        c = upsample_axis(c, dims, axis, n);
        dims[axis] = n;
    }
    Volume out(cube_grid(n), SampleType::float32);
    float* o = out.samples<float>();
    for (std::size_t i = 0; i < c.size(); ++i) o[i] = float(c[i]);
    return out;
}

Camera frame_camera(int f, int frames) {
    CameraSpec spec;
    const double t = double(f) / frames;
    spec.target = vec3(0.5 * extent_mm);
    spec.eye = orbit_eye(spec.target, 720.0 * t, 25.0 + 10.0 * std::sin(2.0 * std::numbers::pi * t),
                         4.0 * extent_mm);
    spec.fov_deg = 30.0;
    return Camera(spec, 512, 512);
}

double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / double(v.size());
}
double minimum(const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}

struct Row {
    int n;
    double cells, iso_cells, contour_cells;
    double prev_ms, seeded_ms, seeded_vis_ms, brute1_ms, brute_all_ms;
    double recall_prev_mean, recall_prev_min, recall_mean, recall_min, precision_min;
    double vis1_ms, vis4_ms, mislabelled;
    double probes;
};

Row run_size(const Volume& v, double iso0, double iso1, int frames) {
    const Macrocells blocks(v);
    const int n = v.dims().x;
    Row row{};
    row.n = n;
    row.cells = std::pow(double(n - 1), 3.0);
    std::vector<double> iso_cells, contour_cells, seeded_ms, seeded_vis_ms, brute1_ms, brute_all_ms,
        vis1_ms, vis4_ms;
    std::vector<double> prev_ms, recall_prev, recall, precision, mislabelled;
    std::vector<std::uint64_t> cells_with,
        cells_prev;  // seeds carried: with probes, and previous alone
    LineReconstruction smooth;
    smooth.scale_mm = 0.0;  // contours read no second derivatives
    std::unique_ptr<LineField> field;
    if (smooth_kernel) field = std::make_unique<LineField>(v, smooth, ivec3(0), v.dims() - 1);
    for (int f = 0; f < frames; ++f) {
        const double iso = iso0 + (iso1 - iso0) * f / (frames - 1);
        const Camera cam = frame_camera(f, frames);
        LineFunction fn;
        fn.camera = &cam;
        fn.field = field.get();
        // Brute force on one thread (the seeded search's) and on all.
        std::vector<LineSegment> reference;
        LineCounters bc;
        {
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            brute1_ms.push_back(
                1e3 * seconds([&] { reference = find_segments_brute(v, blocks, iso, fn, &bc); }));
        }
        brute_all_ms.push_back(
            1e3 * seconds([&] { reference = find_segments_brute(v, blocks, iso, fn); }));
        contour_cells.push_back(double(segment_cells(reference).size()));
        {
            const CellLines cl(v, iso, fn);
            std::uint64_t crossing = 0;
            const ivec3 nb = blocks.blocks();
            for (int bz = 0; bz < nb.z; ++bz)
                for (int by = 0; by < nb.y; ++by)
                    for (int bx = 0; bx < nb.x; ++bx) {
                        const ivec3 b(bx, by, bz);
                        if (!blocks.spans(b, iso)) continue;
                        const ivec3 lo = b * Macrocells::block_cells,
                                    hi = glm::min(lo + Macrocells::block_cells, v.dims() - 1);
                        for (int z = lo.z; z < hi.z; ++z)
                            for (int y = lo.y; y < hi.y; ++y)
                                for (int x = lo.x; x < hi.x; ++x)
                                    crossing += cl.crosses(ivec3(x, y, z));
                    }
            iso_cells.push_back(double(crossing));
        }
        if (f == 0) {  // the first frame starts from brute force, as in the paper
            cells_with = cells_prev = segment_cells(reference);
            continue;
        }
        // Previous-frame seeds alone (no probes, no descent): the paper's blue curve.
        {
            SeedingOptions o;
            o.previous_cells = &cells_prev;
            o.previous_descent_stride = 0;
            std::vector<LineSegment> found;
            {
                tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
                prev_ms.push_back(
                    1e3 * seconds([&] { found = find_segments_seeded(v, blocks, iso, fn, o); }));
            }
            recall_prev.push_back(compare_lines(found, reference).recall());
            cells_prev = segment_cells(found);
        }
        // Previous-frame seeds, descents from the cells lines left, and n probes: the default.
        std::vector<LineSegment> found;
        SeedingOptions o;
        o.previous_cells = &cells_with;
        o.probes = probe_factor * n;
        o.previous_descent_stride = descent_stride;
        o.seed = std::uint64_t(f);
        LineCounters sc;
        double t_search = 0;
        {
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            t_search =
                1e3 * seconds([&] { found = find_segments_seeded(v, blocks, iso, fn, o, &sc); });
        }
        seeded_ms.push_back(t_search);
        row.probes = double(sc.probes);
        const LineAgreement a = compare_lines(found, reference);
        recall.push_back(a.recall());
        precision.push_back(a.precision());
        cells_with = segment_cells(found);
        // Visibility of the seeded lines against the (opaque) surface itself, strides 1 and 4.
        std::vector<Polyline> lines = make_polylines(found, fn);
        for (Polyline& l : lines) l.surface = 0;
        std::vector<Polyline> lines4 = lines;
        const std::vector<Occluder> occ{Occluder{&v, &blocks, iso, true, 0}};
        const double offset = glm::length(v.grid().spacing);
        double t1 = 0, t4 = 0;
        {
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            t1 = 1e3 * seconds([&] { compute_visibility(lines, occ, cam, 1, offset); });
            t4 = 1e3 * seconds([&] { compute_visibility(lines4, occ, cam, 4, offset); });
        }
        vis1_ms.push_back(t1);
        vis4_ms.push_back(t4);
        seeded_vis_ms.push_back(t_search + t4);
        std::uint64_t total = 0, differ = 0;
        for (std::size_t i = 0; i < lines.size(); ++i)
            for (std::size_t k = 0; k < lines[i].visible.size(); ++k) {
                ++total;
                differ += lines[i].visible[k] != lines4[i].visible[k];
            }
        mislabelled.push_back(total ? double(differ) / double(total) : 0.0);
    }
    row.iso_cells = mean(iso_cells);
    row.contour_cells = mean(contour_cells);
    row.prev_ms = median(prev_ms);
    row.seeded_ms = median(seeded_ms);
    row.seeded_vis_ms = median(seeded_vis_ms);
    row.brute1_ms = median(brute1_ms);
    row.brute_all_ms = median(brute_all_ms);
    row.recall_prev_mean = mean(recall_prev);
    row.recall_prev_min = minimum(recall_prev);
    row.recall_mean = mean(recall);
    row.recall_min = minimum(recall);
    row.precision_min = minimum(precision);
    row.vis1_ms = median(vis1_ms);
    row.vis4_ms = median(vis4_ms);
    row.mislabelled = mean(mislabelled);
    return row;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr,
                     "usage: isoink_bench_lines VOLUME ISO_FIRST ISO_LAST [FRAMES] [SIZES...]\n");
        return 2;
    }
    const Volume source = load_volume(argv[1]);
    const double iso0 = std::atof(argv[2]), iso1 = std::atof(argv[3]);
    const int frames = argc > 4 ? std::atoi(argv[4]) : 48;
    std::vector<int> sizes;
    for (int i = 5; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
    if (sizes.empty()) sizes = {64, 128, 256, 512};
    if (const char* e = std::getenv("PROBES_PER_N")) probe_factor = std::atoi(e);
    if (const char* e = std::getenv("DESCENT_STRIDE")) descent_stride = std::atoi(e);
    if (const char* e = std::getenv("LINE_KERNEL")) smooth_kernel = std::string(e) == "bspline3";
    const Volume base = band_limited_64(source);
    std::printf(
        "## Figure 7: contour search against brute force (%s, band-limited at 64³, %d frames: two "
        "orbits, isovalue %g → %g; n̂ from %s)\n\n",
        argv[1], frames, iso0, iso1,
        smooth_kernel ? "the B-spline (LINE_KERNEL=bspline3)" : "central differences");
    std::printf(
        "Searches and visibility on 1 thread; brute force also on all %d. Times are medians over "
        "the frames; "
        "recall and mislabelled vertices are over frames 1 … %d (frame 0 starts from brute "
        "force).\n\n",
        tbb::info::default_concurrency(), frames - 1);
    std::printf(
        "| n | cells | on isosurface | on contours | previous-only ms | seeded ms | seeded + "
        "visibility ms | brute force ms (1 thr) | brute (all thr) | brute / seeded | recall, "
        "previous only (mean / min) | recall, + descents + n probes (mean / min) | precision min | "
        "visibility ms stride 1 / 4 | stride 4 mislabelled |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int n : sizes) {
        const Volume v = n == 64 ? upsample(base, 64) : upsample(base, n);
        const Row r = run_size(v, iso0, iso1, frames);
        std::printf(
            "| %d³ | %.3g | %.3g | %.3g | %.2f | %.2f | %.2f | %.1f | %.1f | %.0f× | %.3f / %.3f | "
            "%.4f / %.4f | %.3f | %.2f / %.2f | %.3f %% |\n",
            n, r.cells, r.iso_cells, r.contour_cells, r.prev_ms, r.seeded_ms, r.seeded_vis_ms,
            r.brute1_ms, r.brute_all_ms, r.brute1_ms / r.seeded_ms, r.recall_prev_mean,
            r.recall_prev_min, r.recall_mean, r.recall_min, r.precision_min, r.vis1_ms, r.vis4_ms,
            100.0 * r.mislabelled);
        std::fflush(stdout);
    }
    return 0;
}
