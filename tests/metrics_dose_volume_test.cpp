// Dose–volume histograms against truth: a spherical target in a radially falling dose, its field
// the sphere's exact signed distance, the dose stored on 1, 2 and 3 mm grids that do not align
// with the field's. Two truths, kept apart: the stored dose's own DVH over the true sphere (its
// trilinear interpolant integrated by brute force on a fine lattice) — what a DVH calculator
// should reproduce — and the analytic DVH of the continuous dose, which the stored one
// approaches as its grid refines.
#include "metrics/dose_volume.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace isoink {
namespace {

const vec3 centre(1.3, -0.7, 2.1);
const double radius = 15.0;

double dose_at(double rho) { return 60.0 * std::exp(-rho * rho / (2.0 * 22.0 * 22.0)); }
// The radius at which the dose falls to `gy`.
double rho_of(double gy) { return 22.0 * std::sqrt(2.0 * std::log(60.0 / gy)); }

Volume grid_volume(double spacing, vec3 origin, int n) {
    Grid g;
    g.dims = ivec3(n);
    g.spacing = vec3(spacing);
    g.origin = origin;
    return Volume(g, SampleType::float32);
}

// The dose stored on a grid of `spacing`, offset from the field's lattice by a fraction.
Volume stored_dose(double spacing) {
    const int n = int(std::ceil(80.0 / spacing)) + 1;
    Volume v = grid_volume(spacing, centre - vec3(40.0) + vec3(0.37, 0.21, 0.53) * spacing, n);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                v.set_value(i, j, k,
                            dose_at(glm::length(v.grid().index_to_world(vec3(i, j, k)) - centre)));
    return v;
}

// The sphere's exact signed distance (positive inside) on a 1 mm lattice.
Volume sphere_field(double spacing = 1.0) {
    const int n = int(std::ceil(40.0 / spacing)) + 1;
    Volume v = grid_volume(spacing, vec3(-20.0), n);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                v.set_value(i, j, k,
                            radius - glm::length(v.grid().index_to_world(vec3(i, j, k)) - centre));
    return v;
}

double trilinear(const Volume& v, const vec3& world) {
    const vec3 p = v.grid().world_to_index(world);
    const ivec3 c = glm::clamp(ivec3(glm::floor(p)), ivec3(0), v.dims() - 2);
    const vec3 u = p - vec3(c);
    double out = 0.0;
    for (int k = 0; k < 8; ++k) {
        const int a = k & 1, b = k >> 1 & 1, e = k >> 2 & 1;
        out += v.value(c.x + a, c.y + b, c.z + e) * (a ? u.x : 1 - u.x) * (b ? u.y : 1 - u.y) *
               (e ? u.z : 1 - u.z);
    }
    return out;
}

// Brute force: the stored dose's interpolant at every point of a 0.2 mm lattice inside the true
// sphere, sorted from the highest.
std::vector<double> true_samples(const Volume& dose) {
    std::vector<double> out;
    const double h = 0.2;
    for (double z = -radius + h / 2; z < radius; z += h)
        for (double y = -radius + h / 2; y < radius; y += h)
            for (double x = -radius + h / 2; x < radius; x += h)
                if (x * x + y * y + z * z < radius * radius)
                    out.push_back(trilinear(dose, centre + vec3(x, y, z)));
    std::sort(out.begin(), out.end(), std::greater<>());
    return out;
}

double d_at(const std::vector<double>& s, double pct) {
    return s[std::min(s.size() - 1, std::size_t(std::ceil(pct / 100.0 * double(s.size()))) - 1)];
}

TEST(DoseVolume, ASphereInARadialDoseMatchesTheStoredDosesExactDvh) {
    const Volume field = sphere_field();
    const double truth_cc = 4.0 / 3.0 * M_PI * radius * radius * radius / 1000.0;
    const double rx = dose_at(12.0);  // the prescription: the dose 12 mm out
    double last_error = 1e9;
    for (double spacing : {3.0, 2.0, 1.0}) {
        SCOPED_TRACE(testing::Message() << spacing << " mm dose grid");
        const Volume dose = stored_dose(spacing);
        const RegionDose r = region_dose(field, dose);
        const DvhStats s = dvh_stats(r, rx);
        EXPECT_NEAR(s.volume_cc, truth_cc, 0.003 * truth_cc);
        EXPECT_NEAR(s.coverage_pct, 100.0, 1e-9);
        const std::vector<double> t = true_samples(dose);
        const double t_mean = std::accumulate(t.begin(), t.end(), 0.0) / double(t.size());
        const auto close = [](double a, double b) { return std::max(0.005 * std::abs(b), 0.02); };
        EXPECT_NEAR(s.d95_gy, d_at(t, 95), close(s.d95_gy, d_at(t, 95)));
        EXPECT_NEAR(s.d50_gy, d_at(t, 50), close(s.d50_gy, d_at(t, 50)));
        EXPECT_NEAR(s.d2_gy, d_at(t, 2), close(s.d2_gy, d_at(t, 2)));
        EXPECT_NEAR(s.mean_gy, t_mean, close(s.mean_gy, t_mean));
        const double t_v95 =
            100.0 *
            double(std::count_if(t.begin(), t.end(), [&](double d) { return d >= 0.95 * rx; })) /
            double(t.size());
        EXPECT_NEAR(*s.v95_pct, t_v95, 0.5);
        // The analytic DVH: the hottest x of the sphere is the sphere of r·x^(1/3) about the
        // dose's centre, so D_x = D(r·x^(1/3)).
        const double a50 = dose_at(radius * std::cbrt(0.5)),
                     a95 = dose_at(radius * std::cbrt(0.95));
        const double error = std::abs(s.d50_gy - a50) + std::abs(s.d95_gy - a95);
        EXPECT_LT(error, last_error) << "the stored dose's DVH approaches the analytic one";
        last_error = error;
        std::printf(
            "%g mm: %.3f cc (truth %.3f); D95 %.3f (stored %.3f, analytic %.3f), D50 %.3f "
            "(%.3f, %.3f), D2 %.3f (%.3f), mean %.3f (%.3f), V95 %.2f %% (%.2f %%)\n",
            spacing, s.volume_cc, truth_cc, s.d95_gy, d_at(t, 95), a95, s.d50_gy, d_at(t, 50), a50,
            s.d2_gy, d_at(t, 2), s.mean_gy, t_mean, *s.v95_pct, t_v95);
    }
}

TEST(DoseVolume, BoundarySupersamplingConvergesOnTheFieldsInside) {
    // On a coarse 2 mm field the region is the trilinear field's inside, 0.9 % smaller than the
    // sphere (the interpolant of a concave distance lies below it); its volume by brute force,
    // 24³ points a boundary cell, is what the supersampling converges to.
    const Volume field = sphere_field(2.0);
    const Volume dose = stored_dose(2.0);
    DvhOptions fine;
    fine.boundary_samples = 24;
    const double truth = region_dose(field, dose, fine).volume_mm3_total;
    const double sphere = 4.0 / 3.0 * M_PI * radius * radius * radius;
    std::printf("2 mm field: its inside %.1f mm³, the sphere %.1f (%.2f %% smaller)\n", truth,
                sphere, 100 * (1 - truth / sphere));
    std::vector<double> errors;
    for (int n : {1, 2, 4, 8}) {
        DvhOptions o;
        o.boundary_samples = n;
        const double v = region_dose(field, dose, o).volume_mm3_total;
        errors.push_back(std::abs(v - truth) / truth);
        std::printf("boundary %d³: volume error %.4f %%\n", n, 100 * errors.back());
    }
    EXPECT_LT(errors[3], errors[0] / 4);
    EXPECT_LT(errors[2], 0.001);  // the default, 4³
    EXPECT_LT(errors[3], 0.0005);
}

TEST(DoseVolume, TheIsodoseVolumeAndThePaddickIndexOfAConcentricSphere) {
    const Volume dose = stored_dose(1.0);
    for (double rho : {8.0, 15.0, 25.0}) {
        const double level = dose_at(rho);
        const double v = isodose_volume_mm3(dose, level);
        // The stored dose's own isodose volume, by brute force on a 0.4 mm lattice, and the
        // analytic sphere, which the interpolant of a concave peak undershoots by about 1 %.
        const double h = 0.4, half = rho + 2.0;
        std::size_t in = 0;
        for (double z = -half + h / 2; z < half; z += h)
            for (double y = -half + h / 2; y < half; y += h)
                for (double x = -half + h / 2; x < half; x += h)
                    in += trilinear(dose, centre + vec3(x, y, z)) >= level;
        const double brute = double(in) * h * h * h;
        const double truth = 4.0 / 3.0 * M_PI * rho * rho * rho;
        std::printf("isodose at %g mm: %.1f mm³ (brute force %.1f, analytic %.1f)\n", rho, v, brute,
                    truth);
        EXPECT_NEAR(v, brute, 0.003 * brute) << rho;
        EXPECT_NEAR(v, truth, 0.02 * truth) << rho;
    }
    // The prescription isodose exactly the target: the index is 1 (to the quadrature).
    const Volume field = sphere_field();
    const RegionDose r = region_dose(field, dose);
    const double rx = dose_at(radius);
    const double ci = paddick_conformity(r, rx, isodose_volume_mm3(dose, rx));
    EXPECT_NEAR(ci, 1.0, 0.01);
    // A prescription isodose of twice the radius: TV_PIV = TV, PIV = 8 TV, CI = 1/8.
    EXPECT_NEAR(
        paddick_conformity(r, dose_at(2 * radius), isodose_volume_mm3(dose, dose_at(2 * radius))),
        0.125, 0.002);
    const DvhStats s = dvh_stats(r, rx);
    EXPECT_NEAR(homogeneity_index(s), (s.d2_gy - s.d98_gy) / s.d50_gy, 1e-12);
    EXPECT_GT(homogeneity_index(s), 0.0);
}

TEST(DoseVolume, ARegionPartlyOutsideTheDoseGridReportsItsCoverage) {
    // The dose grid's +x face cuts the sphere through its centre's plane: half outside.
    Grid g;
    g.spacing = vec3(1.0);
    g.origin = centre - vec3(40.0);
    g.dims = ivec3(41, 81, 81);
    Volume dose(g, SampleType::float32);
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i) dose.set_value(i, j, k, 10.0);
    const DvhStats s = dvh_stats(region_dose(sphere_field(), dose), 10.0);
    // To the quadrature: the cut's place is known to half a boundary sample (1/8 mm) across the
    // sphere's 707 mm² section, of its 14.1 cm³.
    const double bound = 100.0 * (0.5 / 4.0) * M_PI * radius * radius / (s.volume_cc * 1000.0);
    EXPECT_NEAR(s.coverage_pct, 50.0, bound);
    EXPECT_NEAR(s.mean_gy, 10.0, 1e-5);
    EXPECT_NEAR(*s.v100_pct, 100.0, 1e-9);
    // No prescription: no V95 or V100.
    EXPECT_FALSE(dvh_stats(region_dose(sphere_field(), dose), 0.0).v95_pct);
}

TEST(DoseVolume, CumulativeCurveFallsFromAllToNone) {
    const RegionDose r = region_dose(sphere_field(), stored_dose(2.0));
    const std::vector<double> c = cumulative_dvh(r, 70.0, 140);
    EXPECT_NEAR(c.front(), 100.0, 1e-9);
    EXPECT_NEAR(c.back(), 0.0, 1e-9);
    for (std::size_t i = 1; i < c.size(); ++i) EXPECT_LE(c[i], c[i - 1] + 1e-12);
    // The curve at D50 is 50 %.
    const double d50 = dose_at_volume(r, 50.0);
    EXPECT_NEAR(volume_at_dose(r, d50), 50.0, 0.1);
}

}  // namespace
}  // namespace isoink
