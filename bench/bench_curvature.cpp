// Curvature against closed form on the sphere, torus and ellipsoid phantoms, for each kernel (with
// and without the interpolation prefilter) and two resolutions, and Teem's gage with its own
// kernels on the same volumes and points: mean and max error of k1 and k2 (relative to |k1| at
// the point), and of the angle of e1, with the time per probe (derivatives and curvature; median of
// 7 passes over the points after the one that measured the errors; one thread). Prints Markdown.
#include "surface/analytic_shapes.h"
#include "surface/curvature.h"
#include "volume/kernels.h"
#include "volume/phantoms.h"

#include <teem/gage.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

using namespace isoink;

namespace {

struct Estimate {
    double k1, k2;
    vec3 e1;
};

// Accumulates one row: errors against the truth and the time of the estimates.
void row(const char* shape, int n, const std::string& name, const std::vector<SurfaceTruth>& truth,
         const std::function<Estimate(const SurfaceTruth&)>& estimate) {
    double m1 = 0, x1 = 0, m2 = 0, x2 = 0, ma = 0, xa = 0;
    int na = 0;
    for (const SurfaceTruth& t : truth) {
        const Estimate c = estimate(t);
        const double scale = std::abs(t.k1);
        const double e1 = std::abs(c.k1 - t.k1) / scale, e2 = std::abs(c.k2 - t.k2) / scale;
        m1 += e1;
        x1 = std::max(x1, e1);
        m2 += e2;
        x2 = std::max(x2, e2);
        // Directions only where the truth has a well-separated pair.
        if (glm::length(t.e1) > 0 && std::abs(std::abs(t.k1) - std::abs(t.k2)) > 0.2 * scale) {
            const double ang =
                glm::degrees(std::acos(std::min(1.0, std::abs(glm::dot(c.e1, t.e1)))));
            ma += ang;
            xa = std::max(xa, ang);
            ++na;
        }
    }
    // The time: the median of 7 more passes over the points (the first warmed the caches).
    std::vector<double> passes;
    volatile double sink = 0.0;
    for (int r = 0; r < 7; ++r) {
        const auto t1 = std::chrono::steady_clock::now();
        for (const SurfaceTruth& t : truth) sink = sink + estimate(t).k1;
        passes.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
    }
    std::sort(passes.begin(), passes.end());
    const double ns = 1e9 * passes[3] / truth.size();
    const double N = truth.size();
    std::printf("| %s | %d | %s | %.2e | %.2e | %.2e | %.2e | %s | %s | %.0f |\n", shape, n,
                name.c_str(), m1 / N, x1, m2 / N, x2,
                na ? std::to_string(ma / na).substr(0, 5).c_str() : "—",
                na ? std::to_string(xa).substr(0, 5).c_str() : "—", ns);
}

// Gage on the raw lattice of `v` (float32, isotropic) with one of its kernels and derivatives.
void gage_row(const char* shape, int n, const Volume& v, const std::vector<SurfaceTruth>& truth,
              const char* name, const NrrdKernel* k, const NrrdKernel* d, const NrrdKernel* dd) {
    std::unique_ptr<Nrrd, Nrrd* (*)(Nrrd*)> nrrd(nrrdNew(), nrrdNix);
    size_t sizes[3] = {size_t(v.dims().x), size_t(v.dims().y), size_t(v.dims().z)};
    nrrdWrap_nva(nrrd.get(), const_cast<void*>(v.data()), nrrdTypeFloat, 3, sizes);
    const double unit[3] = {1.0, 1.0, 1.0};
    nrrdAxisInfoSet_nva(nrrd.get(), nrrdAxisInfoSpacing, unit);
    const int centers[3] = {nrrdCenterNode, nrrdCenterNode, nrrdCenterNode};
    nrrdAxisInfoSet_nva(nrrd.get(), nrrdAxisInfoCenter, centers);
    gageContext* ctx = gageContextNew();
    gageParmSet(ctx, gageParmRenormalize, AIR_FALSE);
    gageParmSet(ctx, gageParmCheckIntegrals, AIR_FALSE);
    gageParmSet(ctx, gageParmOrientationFromSpacing, AIR_TRUE);
    gagePerVolume* pvl = gagePerVolumeNew(ctx, nrrd.get(), gageKindScl);
    gagePerVolumeAttach(ctx, pvl);
    const double parm[NRRD_KERNEL_PARMS_NUM] = {1.0, 1.0, 0.0};  // scale; B, C for bccubic
    gageKernelSet(ctx, gageKernel00, k, parm);
    gageKernelSet(ctx, gageKernel11, d, parm);
    gageKernelSet(ctx, gageKernel22, dd, parm);
    for (int item : {gageSclK1, gageSclK2, gageSclCurvDir1}) gageQueryItemOn(ctx, pvl, item);
    if (gageUpdate(ctx)) {
        std::fprintf(stderr, "gage: %s\n", biffGetDone(GAGE));
        std::exit(1);
    }
    const double* k1 = gageAnswerPointer(ctx, pvl, gageSclK1);
    const double* k2 = gageAnswerPointer(ctx, pvl, gageSclK2);
    const double* dir = gageAnswerPointer(ctx, pvl, gageSclCurvDir1);
    const mat3 w2i = glm::inverse(v.grid().index_to_world_linear());
    const double h = v.grid().spacing.x;
    row(shape, n, std::string("gage ") + name, truth, [&](const SurfaceTruth& t) {
        const vec3 p = w2i * (t.p - v.grid().origin);
        gageProbe(ctx, p.x, p.y, p.z);
        // Gage orders k1 ≥ k2 by value; isoink's k1 is the larger in magnitude.
        const bool swap = std::abs(k2[0]) > std::abs(k1[0]);
        Estimate e{(swap ? k2[0] : k1[0]) / h, (swap ? k1[0] : k2[0]) / h,
                   vec3(dir[0], dir[1], dir[2])};
        if (swap) e.e1 = glm::cross(e.e1, glm::normalize(t.normal));
        return e;
    });
    gageContextNix(ctx);
}

}  // namespace

int main() {
    struct Shape {
        const char* name;
        PhantomParams params;
        std::vector<SurfaceTruth> truth;
    };
    std::vector<Shape> shapes = {
        {"sphere", {{"extent_mm", 64}, {"radius_mm", 24}}, sphere_truth(24, 2000)},
        {"torus", {{"extent_mm", 64}, {"major_mm", 18}, {"minor_mm", 7}}, torus_truth(18, 7, 2000)},
        {"ellipsoid",
         {{"extent_mm", 64}, {"a_mm", 26}, {"b_mm", 18}, {"c_mm", 12}},
         ellipsoid_truth(vec3(26, 18, 12), 2000)},
    };
    std::printf(
        "| shape | n | kernel | k1 mean | k1 max | k2 mean | k2 max | e1 mean (°) | e1 max (°) | "
        "ns / probe |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (Shape& s : shapes)
        for (int n : {64, 128}) {
            PhantomParams p = s.params;
            p["size"] = n;
            const Volume v = make_phantom(s.name, p);
            for (Kernel k : all_kernels())
                for (bool pre : {false, true}) {
                    if (pre && prefilter_poles(k).empty()) continue;
                    const FieldProbe probe(v, k, pre);
                    row(s.name, n, std::string(kernel_name(k)) + (pre ? " prefiltered" : ""),
                        s.truth, [&](const SurfaceTruth& t) {
                            const Derivatives d = probe.at_world(t.p);
                            const Curvature c =
                                curvature_from_derivatives(d.gradient, d.hessian, 1e-9);
                            return Estimate{c.k1, c.k2, c.e1};
                        });
                }
            gage_row(s.name, n, v, s.truth, "bspline3", nrrdKernelBCCubic, nrrdKernelBCCubicD,
                     nrrdKernelBCCubicDD);
            gage_row(s.name, n, v, s.truth, "bspline5", nrrdKernelBSpline5, nrrdKernelBSpline5D,
                     nrrdKernelBSpline5DD);
            gage_row(s.name, n, v, s.truth, "c4hexic", nrrdKernelC4Hexic, nrrdKernelC4HexicD,
                     nrrdKernelC4HexicDD);
        }
    return 0;
}
