#include "metrics/gauge_stats.h"

#include "core/random.h"

#include <algorithm>
#include <cmath>

namespace isoink {

double angle_deg(const vec3& a, const vec3& b) {
    return glm::degrees(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
}

double slant_deg(const vec3& n) { return glm::degrees(std::atan2(std::hypot(n.x, n.y), n.z)); }

double tilt_deg(const vec3& n) { return glm::degrees(std::atan2(n.y, n.x)); }

double tilt_difference_deg(double a, double b) {
    const double d = std::fmod(std::abs(a - b), 360.0);
    return d > 180.0 ? 360.0 - d : d;
}

double mean(const std::vector<double>& values) {
    if (values.empty()) return 0.0;
    double s = 0.0;
    for (double v : values) s += v;
    return s / double(values.size());
}

double median(std::vector<double> values) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

Interval bootstrap_mean_ci(const std::vector<double>& values, int resamples, std::uint64_t seed) {
    if (values.empty()) return {};
    std::vector<double> means(std::size_t(std::max(1, resamples)));
    std::uint64_t state = seed;
    const std::size_t n = values.size();
    for (double& m : means) {
        double s = 0.0;
        for (std::size_t i = 0; i < n; ++i)
            s += values[std::min(n - 1, std::size_t(unit_double(splitmix64(state)) * double(n)))];
        m = s / double(n);
    }
    std::sort(means.begin(), means.end());
    // Percentiles by linear interpolation between order statistics.
    const auto percentile = [&](double p) {
        const double x = p * double(means.size() - 1);
        const std::size_t i = std::size_t(x);
        const double f = x - double(i);
        return i + 1 < means.size() ? means[i] + f * (means[i + 1] - means[i]) : means[i];
    };
    return {percentile(0.025), percentile(0.975)};
}

namespace {

vec2 depth_gradient(const vec3& n) { return vec2(-n.x / n.z, -n.y / n.z); }

}  // namespace

BasRelief fit_bas_relief(const std::vector<vec3>& truth, const std::vector<vec3>& set,
                         double min_nz) {
    std::vector<vec2> gs, gt;
    for (std::size_t i = 0; i < std::min(truth.size(), set.size()); ++i)
        if (truth[i].z >= min_nz && set[i].z >= min_nz) {
            gs.push_back(depth_gradient(set[i]));
            gt.push_back(depth_gradient(truth[i]));
        }
    BasRelief b;
    b.pairs = int(gs.size());
    if (gs.size() < 2) {
        b.pairs = 0;
        return b;
    }
    // Minimise Σ |λ g_s + (μ, ν) − g_t|²: (μ, ν) = mean(g_t) − λ mean(g_s), λ the ratio of the
    // centred cross and auto sums.
    vec2 ms(0.0), mt(0.0);
    for (std::size_t i = 0; i < gs.size(); ++i) {
        ms += gs[i];
        mt += gt[i];
    }
    ms /= double(gs.size());
    mt /= double(gs.size());
    double cross = 0.0, auto_sum = 0.0;
    for (std::size_t i = 0; i < gs.size(); ++i) {
        cross += glm::dot(gs[i] - ms, gt[i] - mt);
        auto_sum += glm::dot(gs[i] - ms, gs[i] - ms);
    }
    if (!(auto_sum > 0.0)) {  // every setting the same: only a shift
        b.lambda = 1.0;
    } else {
        b.lambda = cross / auto_sum;
    }
    const vec2 shift = mt - b.lambda * ms;
    b.mu = shift.x;
    b.nu = shift.y;
    return b;
}

vec3 apply_bas_relief(const BasRelief& b, const vec3& set) {
    if (b.pairs < 2) return set;
    // A grazing setting (n_z → 0) has an unbounded gradient: take it just above the horizon.
    const vec3 n = set.z > 1e-6 ? set : glm::normalize(vec3(set.x, set.y, 1e-6));
    const vec2 g = b.lambda * depth_gradient(n) + vec2(b.mu, b.nu);
    return glm::normalize(vec3(-g.x, -g.y, 1.0));
}

vec3 hemisphere_normal(double u, double v) {
    // z uniform in [0, 1] gives equal areas (Archimedes); the azimuth uniform.
    const double z = u, r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * M_PI * v;
    return vec3(r * std::cos(phi), r * std::sin(phi), z);
}

double chance_error_deg(const vec3& truth) {
    // A midpoint rule in z (equal areas) and azimuth: 128 × 256 points.
    const int nz = 128, nphi = 256;
    double sum = 0.0;
    for (int a = 0; a < nz; ++a)
        for (int b = 0; b < nphi; ++b)
            sum += angle_deg(truth, hemisphere_normal((a + 0.5) / nz, (b + 0.5) / nphi));
    return sum / double(nz * nphi);
}

}  // namespace isoink
