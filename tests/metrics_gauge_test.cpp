// The gauge study's measures against their closed forms: angles, slant and tilt, the chance error
// of uniform hemisphere normals (1 rad facing the eye, 90° at the horizon), the bootstrap interval
// against the normal theory's, and a bas-relief correction recovered exactly from settings made
// by a known one.
#include "core/random.h"
#include "metrics/gauge_stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace isoink {
namespace {

TEST(GaugeStats, AnglesSlantAndTilt) {
    EXPECT_NEAR(angle_deg(vec3(1, 0, 0), vec3(0, 1, 0)), 90.0, 1e-12);
    EXPECT_NEAR(angle_deg(vec3(0, 0, 1), vec3(0, 0, -1)), 180.0, 1e-12);
    // Exact for tiny angles, where acos of the dot product loses them.
    const double e = 1e-7;
    EXPECT_NEAR(angle_deg(vec3(0, 0, 1), vec3(std::sin(e), 0, std::cos(e))), glm::degrees(e),
                1e-15);
    EXPECT_NEAR(slant_deg(vec3(0, 0, 1)), 0.0, 1e-12);
    EXPECT_NEAR(slant_deg(glm::normalize(vec3(1, 1, 0))), 90.0, 1e-12);
    EXPECT_NEAR(slant_deg(glm::normalize(vec3(0, 1, 1))), 45.0, 1e-12);
    EXPECT_NEAR(tilt_deg(vec3(0, 1, 1)), 90.0, 1e-12);
    EXPECT_NEAR(tilt_deg(vec3(-1, 0, 1)), 180.0, 1e-12);
    EXPECT_NEAR(tilt_difference_deg(170.0, -170.0), 20.0, 1e-12);
    EXPECT_NEAR(tilt_difference_deg(-90.0, 90.0), 180.0, 1e-12);
}

TEST(GaugeStats, ChanceErrorOfUniformHemisphereNormals) {
    // Facing the eye: E[θ] = ∫ θ sin θ dθ over [0, π/2] = 1 rad.
    EXPECT_NEAR(chance_error_deg(vec3(0, 0, 1)), glm::degrees(1.0), 0.01);
    // On the horizon the hemisphere's angles are the whole sphere's: π/2.
    EXPECT_NEAR(chance_error_deg(vec3(1, 0, 0)), 90.0, 0.01);
    // In between, against a seeded Monte Carlo of 10⁶ draws.
    const vec3 t = glm::normalize(vec3(0.3, -0.5, 0.7));
    std::uint64_t state = 7;
    double sum = 0.0;
    const int n = 1000000;
    for (int i = 0; i < n; ++i) {
        const double u = unit_double(splitmix64(state)), v = unit_double(splitmix64(state));
        sum += angle_deg(t, hemisphere_normal(u, v));
    }
    EXPECT_NEAR(chance_error_deg(t), sum / n, 0.1);
}

TEST(GaugeStats, BootstrapIntervalMatchesTheNormalTheorysForManyValues) {
    std::uint64_t state = 3;
    std::vector<double> x;
    for (int i = 0; i < 400; ++i) x.push_back(10.0 * unit_double(splitmix64(state)));  // sd 2.887
    const Interval ci = bootstrap_mean_ci(x, 4000, 11);
    const double m = mean(x), half = 1.96 * 10.0 / std::sqrt(12.0) / std::sqrt(400.0);
    EXPECT_LT(ci.lo, m);
    EXPECT_GT(ci.hi, m);
    EXPECT_NEAR(ci.hi - ci.lo, 2.0 * half, 0.15 * 2.0 * half);
    EXPECT_NEAR(0.5 * (ci.lo + ci.hi), m, 0.1 * half);
    // The same seed, the same interval.
    const Interval again = bootstrap_mean_ci(x, 4000, 11);
    EXPECT_EQ(ci.lo, again.lo);
    EXPECT_EQ(ci.hi, again.hi);
    EXPECT_DOUBLE_EQ(median({3.0, 1.0, 2.0, 10.0}), 2.5);
}

TEST(GaugeStats, BasReliefCorrectionIsRecoveredFromSettingsMadeByOne) {
    // Truth: normals of a bumpy height field; settings: the same surface seen through
    // z' = λ z + μ x + ν y inverted (g_s = (g_t − (μ, ν)) / λ).
    const double lambda = 0.6, mu = 0.2, nu = -0.1;
    std::vector<vec3> truth, set;
    for (int i = 0; i < 50; ++i) {
        const double x = 0.1 * i, y = 0.07 * i * i - 1.0;
        const vec2 gt(0.8 * std::cos(x + y), 0.5 * std::sin(2.0 * y));
        const vec2 gs = (gt - vec2(mu, nu)) / lambda;
        truth.push_back(glm::normalize(vec3(-gt.x, -gt.y, 1.0)));
        set.push_back(glm::normalize(vec3(-gs.x, -gs.y, 1.0)));
    }
    const BasRelief b = fit_bas_relief(truth, set);
    EXPECT_EQ(b.pairs, 50);
    EXPECT_NEAR(b.lambda, lambda, 1e-9);
    EXPECT_NEAR(b.mu, mu, 1e-9);
    EXPECT_NEAR(b.nu, nu, 1e-9);
    double before = 0.0, after = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        before += angle_deg(truth[i], set[i]);
        after += angle_deg(truth[i], apply_bas_relief(b, set[i]));
    }
    EXPECT_GT(before / 50, 5.0);
    EXPECT_LT(after / 50, 1e-6);
    // Too few pairs: the identity.
    const BasRelief none = fit_bas_relief({vec3(0, 0, 1)}, {vec3(0, 0, 1)});
    EXPECT_EQ(none.pairs, 0);
    EXPECT_EQ(apply_bas_relief(none, set[3]), set[3]);
}

}  // namespace
}  // namespace isoink
