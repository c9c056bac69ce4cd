// Rasterising a pelvis's structure set into signed-distance fields on a 1 mm grid: 20 ROIs (the
// ROIs with contours of the two shared prostate sets, repeated to 20), one thread against all,
// the cubic reconstruction against the linear one side by side (contours/contour_field.h), and
// each ROI's field against the brute-force distance to every edge of its contour planes (the
// exact answer within the band, where the isosurface and its derivatives live; contours traced
// on pixels smoothed first, as the field reads them). Prints
// Markdown tables of medians.
//
// usage: isoink_bench_structures DATA_DIR [REPS] [SPACING_MM]
#include "bench_timing.h"
#include "contours/pixel_staircase.h"
#include "dicom/dicom_rt.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

using namespace isoink;

namespace {

using bench::median;
using bench::seconds;

// The exact in-plane signed distance (even–odd) of every voxel of the field's grid on a contour
// plane, by brute force over all of that plane's edges (capped as the linear field is near the
// end planes); the largest difference to the field where either is inside the band.
double worst_in_band(const Roi& roi, const Volume& f, double band, ContourInterpolation method) {
    const Grid& g = f.grid();
    // Contours traced on pixels as the field reads them: smoothed (contours/pixel_staircase.h).
    std::map<long long, std::vector<std::vector<vec2>>> planes;
    for (const Contour& c : roi.contours)
        if (c.type == "CLOSED_PLANAR" && c.points.size() >= 3) {
            std::vector<vec2> poly;
            for (const vec3& p : c.points) poly.emplace_back(p.x, p.y);
            if (is_pixel_staircase(poly)) poly = smoothed_staircase(poly);
            planes[std::llround(1000.0 * c.points[0].z)].push_back(poly);
        }
    // Half a plane spacing beyond the first and last planes the surface closes (the field's cap).
    const double first = planes.begin()->first / 1000.0, last = planes.rbegin()->first / 1000.0;
    const double half_gap =
        planes.size() > 1 ? 0.5 * (last - first) / double(planes.size() - 1) : 0.5 * g.spacing.z;
    std::vector<double> worst(std::size_t(g.dims.z), 0.0);
    tbb::parallel_for(0, g.dims.z, [&](int k) {
        const double z = g.index_to_world(vec3(0, 0, k)).z;
        // The linear reconstruction's lid reaches the end planes; the cubic keeps their distances.
        const double cap = method == ContourInterpolation::linear
                               ? std::min(z - (first - half_gap), (last + half_gap) - z)
                               : 1e300;
        const auto it = planes.find(std::llround(1000.0 * z));
        if (it == planes.end()) return;
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i) {
                const vec3 p = g.index_to_world(vec3(i, j, k));
                double best = 1e300;
                bool inside = false;
                for (const std::vector<vec2>& q : it->second) {
                    for (std::size_t a = 0, b = q.size() - 1; a < q.size(); b = a++) {
                        const vec2 u = q[b], v = q[a], x(p);
                        if ((v.y > x.y) != (u.y > x.y) &&
                            x.x < (u.x - v.x) * (x.y - v.y) / (u.y - v.y) + v.x)
                            inside = !inside;
                        const vec2 e = v - u;
                        const double t = std::clamp(glm::dot(x - u, e) / glm::dot(e, e), 0.0, 1.0);
                        best = std::min(best, glm::length(x - (u + t * e)));
                    }
                }
                const double exact = std::min(inside ? best : -best, cap);
                const double got = f.value(i, j, k);
                if (std::abs(exact) < band || std::abs(got) < band)
                    worst[std::size_t(k)] = std::max(
                        worst[std::size_t(k)], std::abs(std::clamp(exact, -band, band) - got));
            }
    });
    return *std::max_element(worst.begin(), worst.end());
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s DATA_DIR [REPS] [SPACING_MM]\n", argv[0]);
        return 2;
    }
    const std::string data = argv[1];
    const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
    const double spacing = argc > 3 ? std::atof(argv[3]) : 1.0;
    const StructureSet a = read_structure_set(data + "/rt_mcsquare_prostate/RTstructs.dcm");
    const StructureSet b = read_structure_set(
        data +
        "/rt_slicerrt_eclipse_prostate/RS.1.2.246.352.71.4.2088656855.2404649.20110920153449.dcm");
    std::vector<const Roi*> rois;
    for (const StructureSet* s : {&a, &b})
        for (const Roi& r : s->rois)
            if (r.closed_planar_count() > 0) rois.push_back(&r);
    const std::size_t distinct = rois.size();
    for (std::size_t i = 0; rois.size() < 20; ++i) rois.push_back(rois[i % distinct]);
    Grid base;
    base.spacing = vec3(spacing);
    base.dims = ivec3(1);

    std::uint64_t voxels = 0;
    for (const Roi* r : rois) voxels += roi_grid(*r, base, 1).voxel_count();
    std::map<ContourInterpolation, std::pair<double, double>> times;  // one thread, all
    for (ContourInterpolation m : {ContourInterpolation::linear, ContourInterpolation::cubic}) {
        std::vector<double> one, all;
        for (int rep = 0; rep < reps; ++rep) {
            {
                tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
                one.push_back(seconds([&] { structure_fields(rois, base, 1, "bench", m); }));
            }
            all.push_back(seconds([&] { structure_fields(rois, base, 1, "bench", m); }));
        }
        times[m] = {median(one), median(all)};
    }
    std::printf("## Structure fields: %zu ROIs of two pelvis structure sets on a %g mm grid\n\n",
                rois.size(), spacing);
    std::printf(
        "%zu distinct ROIs with contours, repeated to %zu; %.1f M voxels in all (each "
        "ROI on its own grid, cropped to its contours plus the band). Median of %d, the two "
        "reconstructions run alternately.\n\n",
        distinct, rois.size(), voxels / 1e6, reps);
    const int threads =
        int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    std::printf(
        "| reconstruction | threads | seconds | M voxels / s | speed-up | vs linear |\n"
        "|---|---|---|---|---|---|\n");
    const double base_all = times[ContourInterpolation::linear].second;
    for (const auto& [m, t] : times) {
        std::printf("| %s | 1 | %.2f | %.1f | 1.00× | |\n", contour_interpolation_name(m), t.first,
                    voxels / 1e6 / t.first);
        std::printf("| %s | all (%d) | %.2f | %.1f | %.2f× | %.2f× |\n",
                    contour_interpolation_name(m), threads, t.second, voxels / 1e6 / t.second,
                    t.first / t.second, t.second / base_all);
    }
    std::printf("\n");

    // Exactness within the band, against brute force over every edge, ROI by ROI.
    const double band = 4.0 * spacing;
    std::printf(
        "| ROI | voxels | field s | brute force s | brute / field | worst \\|error\\| in "
        "the band (mm) |\n|---|---|---|---|---|---|\n");
    for (std::size_t i = 0; i < distinct; ++i) {
        const Roi& r = *rois[i];
        Volume f;
        const double tf = seconds([&] { f = structure_field(r, base, 1, "bench"); });
        double worst = 0.0;
        const double tb =
            seconds([&] { worst = worst_in_band(r, f, band, ContourInterpolation::cubic); });
        std::printf("| %s | %.1f M | %.3f | %.2f | %.0f× | %.2g |\n", r.name.c_str(),
                    f.grid().voxel_count() / 1e6, tf, tb, tb / tf, worst);
    }
    std::printf(
        "\nBrute force evaluates only the voxels on contour planes; the field also fills "
        "the slices between them.\n");
    return 0;
}
