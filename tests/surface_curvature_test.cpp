// Curvature against closed form on the phantoms (bounds are the measured values of
// bench/bench_curvature rounded up by at most 1.5×), second-order convergence with resolution,
// the stiff cases, and agreement with Teem's gage on the same volume and kernel.
#include "surface/analytic_shapes.h"
#include "surface/curvature.h"
#include "volume/kernels.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>
#include <teem/gage.h>

#include <cmath>
#include <memory>

namespace isoink {
namespace {

struct Stats {
    double k1_max = 0, k2_max = 0, k1_mean = 0, angle_max = 0;
};

Stats measure(const Volume& v, Kernel k, bool prefilter, const std::vector<SurfaceTruth>& truth) {
    const FieldProbe probe(v, k, prefilter);
    Stats s;
    for (const SurfaceTruth& t : truth) {
        const Derivatives d = probe.at_world(t.p);
        const Curvature c = curvature_from_derivatives(d.gradient, d.hessian, 1e-9);
        EXPECT_TRUE(c.valid);
        EXPECT_GT(glm::dot(c.normal, t.normal), 0.999);  // outward, as the truth's
        const double scale = std::abs(t.k1);
        s.k1_max = std::max(s.k1_max, std::abs(c.k1 - t.k1) / scale);
        s.k2_max = std::max(s.k2_max, std::abs(c.k2 - t.k2) / scale);
        s.k1_mean += std::abs(c.k1 - t.k1) / scale / truth.size();
        if (glm::length(t.e1) > 0 && std::abs(std::abs(t.k1) - std::abs(t.k2)) > 0.2 * scale)
            s.angle_max =
                std::max(s.angle_max,
                         glm::degrees(std::acos(std::min(1.0, std::abs(glm::dot(c.e1, t.e1))))));
    }
    return s;
}

Volume sphere(int n) {
    return make_phantom("sphere", {{"size", double(n)}, {"extent_mm", 64}, {"radius_mm", 24}});
}
Volume torus(int n) {
    return make_phantom(
        "torus", {{"size", double(n)}, {"extent_mm", 64}, {"major_mm", 18}, {"minor_mm", 7}});
}
Volume ellipsoid(int n) {
    return make_phantom(
        "ellipsoid",
        {{"size", double(n)}, {"extent_mm", 64}, {"a_mm", 26}, {"b_mm", 18}, {"c_mm", 12}});
}

TEST(Curvature, SignsAndDirectionsOnAnalyticDerivatives) {
    // φ = R − |p| at p = (R, 0, 0): g = (−1, 0, 0), H = −(I − x xᵀ)/R. Both curvatures +1/R.
    const double R = 5.0;
    const Curvature s = curvature_from_derivatives(
        vec3(-1, 0, 0), mat3(0, 0, 0, 0, -1 / R, 0, 0, 0, -1 / R), 1e-12);
    EXPECT_NEAR(s.k1, 1 / R, 1e-15);
    EXPECT_NEAR(s.k2, 1 / R, 1e-15);
    EXPECT_TRUE(s.umbilic);
    EXPECT_NEAR(glm::dot(s.normal, vec3(1, 0, 0)), 1.0, 1e-15);
    EXPECT_NEAR(glm::dot(glm::cross(s.e1, s.e2), s.normal), 1.0, 1e-12);
    // A cylinder of radius R along z: curvatures 1/R and 0, with the zero direction along the axis.
    const Curvature c =
        curvature_from_derivatives(vec3(-1, 0, 0), mat3(0, 0, 0, 0, -1 / R, 0, 0, 0, 0), 1e-12);
    EXPECT_NEAR(c.k1, 1 / R, 1e-15);
    EXPECT_NEAR(c.k2, 0.0, 1e-15);
    EXPECT_NEAR(std::abs(c.e1.y), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(c.e2.z), 1.0, 1e-12);
    // A plateau: no gradient, flagged, all zero — never NaN.
    const Curvature p = curvature_from_derivatives(vec3(0), mat3(1.0), 1e-12);
    EXPECT_FALSE(p.valid);
    EXPECT_EQ(p.k1, 0.0);
    EXPECT_EQ(glm::length(p.e1), 0.0);
}

TEST(Curvature, EllipsoidTruthMatchesClosedFormGaussianAndMeanCurvature) {
    const vec3 ax(26, 18, 12);
    for (const SurfaceTruth& t : ellipsoid_truth(ax, 400)) {
        const vec3 q = t.p / (ax * ax);
        const double s = glm::dot(q, q), abc = ax.x * ax.y * ax.z;
        const double K = 1.0 / (abc * abc * s * s);
        const double H =
            (glm::dot(t.p, t.p) - glm::dot(ax, ax)) / (2.0 * abc * abc * std::pow(s, 1.5));
        EXPECT_NEAR(t.k1 * t.k2, K, 1e-12 * std::abs(K) + 1e-15);
        EXPECT_NEAR(0.5 * (t.k1 + t.k2), std::abs(H), 1e-10);
    }
}

TEST(Curvature, SphereTorusEllipsoidWithinMeasuredBounds) {
    struct Variant {
        Kernel kernel;
        bool prefilter;
    };
    const Variant variants[] = {{Kernel::trilinear, false}, {Kernel::catmull_rom, false},
                                {Kernel::bspline3, false},  {Kernel::bspline3, true},
                                {Kernel::bspline5, false},  {Kernel::bspline5, true},
                                {Kernel::c4hexic, false},   {Kernel::c4hexic, true}};
    struct Case {
        const char* name;
        Volume (*make)(int);
        std::vector<SurfaceTruth> truth;
        // Max relative error of k1 and max e1 angle (degrees) at 64³, per variant.
        double k1[8], angle[8];
    };
    const Case cases[] = {
        {"sphere",
         sphere,
         sphere_truth(24, 900),
         {0.045, 0.06, 6.5e-4, 6.5e-4, 1e-6, 3.8e-3, 5e-4, 5e-4},
         {0, 0, 0, 0, 0, 0, 0, 0}},
        {"torus",
         torus,
         torus_truth(18, 7, 900),
         {0.09, 0.16, 0.013, 0.0075, 8e-3, 7.2e-3, 5e-3, 5.7e-3},
         {3.0, 3.6, 0.17, 0.1, 0.24, 0.17, 0.11, 0.11}},
        {"ellipsoid",
         ellipsoid,
         ellipsoid_truth(vec3(26, 18, 12), 900),
         {0.07, 0.11, 0.0032, 0.002, 4e-3, 0.018, 1.6e-3, 1.8e-3},
         {6.5, 9.7, 0.16, 0.05, 0.17, 0.85, 0.06, 0.057}},
    };
    for (const Case& c : cases) {
        const Volume v64 = c.make(64), v128 = c.make(128);
        double hexic128 = 0.0, quintic128 = 0.0;
        for (int kk = 0; kk < 8; ++kk) {
            const Variant& vr = variants[kk];
            SCOPED_TRACE(std::string(c.name) + " " + kernel_name(vr.kernel) +
                         (vr.prefilter ? " prefiltered" : ""));
            const Stats a = measure(v64, vr.kernel, vr.prefilter, c.truth),
                        b = measure(v128, vr.kernel, vr.prefilter, c.truth);
            EXPECT_LT(a.k1_max, c.k1[kk]);
            if (c.angle[kk] > 0) EXPECT_LT(a.angle_max, c.angle[kk]);
            // Halving the spacing at least halves the mean error (second order or better), until
            // the error reaches the float32 samples' precision (the quintic on the sphere).
            if (a.k1_mean > 1e-5) EXPECT_LT(b.k1_mean, 0.6 * a.k1_mean);
            if (vr.kernel == Kernel::c4hexic && !vr.prefilter) hexic128 = b.k1_mean;
            if (vr.kernel == Kernel::bspline5 && vr.prefilter) quintic128 = b.k1_mean;
        }
        // Where curvature varies, the prefiltered quintic beats Teem's best kernel (the C4
        // hexic, equal to gage's per probe below) by more than ten times at 128³.
        if (std::string(c.name) != "sphere") EXPECT_LT(quintic128, 0.1 * hexic128) << c.name;
    }
}

TEST(Kernels, HexicPiecesEqualTeemsKernelsAndTheirDerivatives) {
    // A line of 13 samples with a single 1 in the middle: along it the probe reads k(x − 6),
    // k′ and k″ (the other two axes have one sample, whose weights sum to 1).
    Grid g;
    g.dims = ivec3(13, 1, 1);
    Volume delta(g, SampleType::float32);
    delta.set_value(6, 0, 0, 1.0);
    struct Pair {
        Kernel kernel;
        const NrrdKernel *k, *d, *dd;
    };
    const double parm[NRRD_KERNEL_PARMS_NUM] = {1.0};
    for (const Pair& kp :
         {Pair{Kernel::c4hexic, nrrdKernelC4Hexic, nrrdKernelC4HexicD, nrrdKernelC4HexicDD},
          Pair{Kernel::bspline5, nrrdKernelBSpline5, nrrdKernelBSpline5D, nrrdKernelBSpline5DD},
          Pair{Kernel::bspline3, nrrdKernelBSpline3, nrrdKernelBSpline3D, nrrdKernelBSpline3DD}}) {
        SCOPED_TRACE(kernel_name(kp.kernel));
        const FieldProbe probe(delta, kp.kernel);
        double worst = 0.0;
        for (int n = 0; n <= 800; ++n) {
            const double x = -4.0 + 8.0 * n / 800;  // beyond the support on both sides
            const Derivatives d = probe.at_index(vec3(6.0 + x, 0, 0));
            worst = std::max({worst, std::abs(d.value - kp.k->eval1_d(x, parm)),
                              std::abs(d.gradient.x - kp.d->eval1_d(x, parm)),
                              std::abs(d.hessian[0][0] - kp.dd->eval1_d(x, parm))});
        }
        EXPECT_LT(worst, 1e-12);
        EXPECT_EQ(kernel_radius(kp.kernel), int(kp.k->support(parm)));
    }
}

TEST(Kernels, C4HexicReproducesCubicsAndThePrefilteredKernelsInterpolate) {
    Grid g;
    g.dims = ivec3(24, 20, 18);
    g.spacing = vec3(1.0, 1.3, 0.8);
    Volume cubic(g, SampleType::float64), noise(g, SampleType::float32);
    auto poly = [](const vec3& p) {
        return 0.02 * p.x * p.x * p.x - 0.01 * p.x * p.y * p.z + 0.3 * p.y * p.y - p.z + 2.0;
    };
    std::uint64_t state = 12345;
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i) {
                cubic.set_value(i, j, k, poly(vec3(i, j, k)));
                state = state * 6364136223846793005ULL + 1442695040888963407ULL;
                noise.set_value(i, j, k, double(state >> 40) / double(1 << 24));
            }
    // Away from the clamped edges the C4 hexic reproduces a cubic with its derivatives.
    const FieldProbe hexic(cubic, Kernel::c4hexic);
    double worst = 0.0;
    for (int n = 0; n < 200; ++n) {
        const vec3 p(4 + 15.0 * ((n * 37) % 200) / 200, 4 + 11.0 * ((n * 91) % 200) / 200,
                     4 + 9.0 * n / 200);
        const Derivatives d = hexic.at_index(p);
        const double gx = 0.06 * p.x * p.x - 0.01 * p.y * p.z;
        worst = std::max({worst, std::abs(d.value - poly(p)), std::abs(d.gradient.x - gx),
                          std::abs(d.hessian[0][0] - 0.12 * p.x),
                          std::abs(d.hessian[1][2] + 0.01 * p.x)});
    }
    EXPECT_LT(worst, 1e-9);
    // Prefiltered, each approximating kernel returns every sample at its voxel, edges included.
    for (Kernel k : {Kernel::bspline3, Kernel::bspline5, Kernel::c4hexic}) {
        SCOPED_TRACE(kernel_name(k));
        const FieldProbe probe(noise, k, true), raw(noise, k, false);
        double err = 0.0, raw_err = 0.0;
        for (int kz = 0; kz < g.dims.z; ++kz)
            for (int j = 0; j < g.dims.y; ++j)
                for (int i = 0; i < g.dims.x; ++i) {
                    const double s = noise.value(i, j, kz);
                    err = std::max(err, std::abs(probe.at_index(vec3(i, j, kz), false).value - s));
                    raw_err =
                        std::max(raw_err, std::abs(raw.at_index(vec3(i, j, kz), false).value - s));
                }
        EXPECT_LT(err, 1e-9);
        EXPECT_GT(raw_err, 0.1) << "unfiltered, the kernel does not interpolate noise";
    }
    EXPECT_TRUE(prefilter_poles(Kernel::catmull_rom).empty());
    EXPECT_TRUE(prefilter_poles(Kernel::trilinear).empty());
}

TEST(Curvature, AgreesWithTeemGageOnTheSameKernel) {
    const Volume v = torus(64);
    // Gage probes the raw lattice (spacing 1), so compare in index units.
    std::unique_ptr<Nrrd, Nrrd* (*)(Nrrd*)> nrrd(nrrdNew(), nrrdNix);
    size_t sizes[3] = {64, 64, 64};
    ASSERT_EQ(nrrdWrap_nva(nrrd.get(), const_cast<void*>(v.data()), nrrdTypeFloat, 3, sizes), 0);
    const double unit[3] = {1.0, 1.0, 1.0};
    nrrdAxisInfoSet_nva(nrrd.get(), nrrdAxisInfoSpacing, unit);
    const int centers[3] = {nrrdCenterNode, nrrdCenterNode, nrrdCenterNode};
    nrrdAxisInfoSet_nva(nrrd.get(), nrrdAxisInfoCenter, centers);
    struct Pair {
        Kernel kernel;
        const NrrdKernel *k, *d, *dd;
        double B, C;
    };
    for (const Pair& kp : {Pair{Kernel::catmull_rom, nrrdKernelBCCubic, nrrdKernelBCCubicD,
                                nrrdKernelBCCubicDD, 0.0, 0.5},
                           Pair{Kernel::bspline3, nrrdKernelBCCubic, nrrdKernelBCCubicD,
                                nrrdKernelBCCubicDD, 1.0, 0.0},
                           Pair{Kernel::bspline5, nrrdKernelBSpline5, nrrdKernelBSpline5D,
                                nrrdKernelBSpline5DD, 0, 0},
                           Pair{Kernel::c4hexic, nrrdKernelC4Hexic, nrrdKernelC4HexicD,
                                nrrdKernelC4HexicDD, 0, 0}}) {
        SCOPED_TRACE(kernel_name(kp.kernel));
        gageContext* ctx = gageContextNew();
        gageParmSet(ctx, gageParmRenormalize, AIR_FALSE);
        gageParmSet(ctx, gageParmCheckIntegrals, AIR_FALSE);
        gageParmSet(ctx, gageParmOrientationFromSpacing,
                    AIR_TRUE);  // else gage maps the lattice to [−1, 1]
        gagePerVolume* pvl = gagePerVolumeNew(ctx, nrrd.get(), gageKindScl);
        ASSERT_TRUE(pvl) << biffGetDone(GAGE);
        ASSERT_EQ(gagePerVolumeAttach(ctx, pvl), 0) << biffGetDone(GAGE);
        const double parm[NRRD_KERNEL_PARMS_NUM] = {1.0, kp.B, kp.C};
        ASSERT_EQ(gageKernelSet(ctx, gageKernel00, kp.k, parm), 0);
        ASSERT_EQ(gageKernelSet(ctx, gageKernel11, kp.d, parm), 0);
        ASSERT_EQ(gageKernelSet(ctx, gageKernel22, kp.dd, parm), 0);
        for (int item : {gageSclValue, gageSclGradVec, gageSclK1, gageSclK2})
            gageQueryItemOn(ctx, pvl, item);
        ASSERT_EQ(gageUpdate(ctx), 0);
        const double* val = gageAnswerPointer(ctx, pvl, gageSclValue);
        const double* grad = gageAnswerPointer(ctx, pvl, gageSclGradVec);
        const double* k1 = gageAnswerPointer(ctx, pvl, gageSclK1);
        const double* k2 = gageAnswerPointer(ctx, pvl, gageSclK2);
        const FieldProbe probe(v, kp.kernel);
        const mat3 w2i = glm::inverse(v.grid().index_to_world_linear());
        double worst = 0.0;
        int n = 0;
        for (const SurfaceTruth& t : torus_truth(18, 7, 400)) {
            const vec3 pi = w2i * (t.p - v.grid().origin);
            ASSERT_EQ(gageProbe(ctx, pi.x, pi.y, pi.z), 0);
            const Derivatives d = probe.at_index(pi);
            const Curvature c = curvature_from_derivatives(d.gradient, d.hessian, 1e-12);
            EXPECT_NEAR(d.value, *val, 1e-5);
            EXPECT_NEAR(glm::length(d.gradient - vec3(grad[0], grad[1], grad[2])), 0.0, 1e-5)
                << d.gradient.x << " " << d.gradient.y << " " << d.gradient.z << " vs " << grad[0]
                << " " << grad[1] << " " << grad[2];
            // Gage orders k1 ≥ k2 by value, with the same sign convention here (convex +).
            const double hi = std::max(c.k1, c.k2), lo = std::min(c.k1, c.k2);
            worst = std::max({worst, std::abs(hi - k1[0]), std::abs(lo - k2[0])});
            ++n;
        }
        EXPECT_GT(n, 300);
        EXPECT_LT(worst, 1e-6);  // index units: 1/voxel
        gageContextNix(ctx);
    }
}

TEST(Curvature, StiffFieldsGiveFlagsNotNaN) {
    // A uint8 terrace volume: flat steps with sharp risers.
    Grid g;
    g.dims = ivec3(20);
    Volume v(g, SampleType::uint8);
    for (int k = 0; k < 20; ++k)
        for (int j = 0; j < 20; ++j)
            for (int i = 0; i < 20; ++i) v.set_value(i, j, k, 40 * ((i + j / 3) / 5));
    for (Kernel k : all_kernels()) {
        const FieldProbe probe(v, k, !prefilter_poles(k).empty());
        int invalid = 0;
        for (int n = 0; n < 500; ++n) {
            const vec3 p(1 + 17.0 * n / 500, 9.3 + 0.01 * n, 10.1);
            const Derivatives d = probe.at_world(p);
            const Curvature c = curvature_from_derivatives(d.gradient, d.hessian, 1e-6);
            EXPECT_TRUE(std::isfinite(c.k1) && std::isfinite(c.k2) && std::isfinite(c.e1.x));
            invalid += !c.valid;
        }
        if (k == Kernel::trilinear) EXPECT_GT(invalid, 0) << "the flat steps are flagged";
    }
}

}  // namespace
}  // namespace isoink
