#include "volume/phantoms.h"

#include "core/error.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <numbers>

namespace isoink {
namespace {

constexpr double pi = std::numbers::pi;

// The synthetic plan: a five-field non-coplanar photon plan on an elliptic-cylinder body, each beam
// with an error-function penumbra, build-up, exponential attenuation, divergence and the
// inverse-square law, normalised to `prescription_gy` at the isocentre.
struct DosePlan {
    vec3 target_axes{30.0, 22.0, 26.0};
    vec3 target_center{4.0, -6.0, 0.0};
    double prescription_gy = 60.0;
    int beams = 5;
    double margin_mm = 6.0;
    double penumbra_mm = 3.5;
    double body_a_mm = 170.0, body_b_mm = 120.0;  // body half-axes in x and y
    double sad_mm = 1000.0;
    double mu_per_mm = 0.0045;
    double buildup_mm = 12.0;

    // Gantry angles evenly spread, couch kicks alternating so the beams also cross out of plane.
    void beam_frame(int i, vec3& b, vec3& u, vec3& w) const {
        const double gantry = 2.0 * pi * i / beams + 0.3;
        const double couch = glm::radians(i % 2 ? 22.0 : -14.0) * (beams > 2 ? 1.0 : 0.0);
        b = vec3(std::sin(gantry) * std::cos(couch), -std::cos(gantry) * std::cos(couch),
                 std::sin(couch));
        u = glm::normalize(glm::cross(b, vec3(0.0, 0.0, 1.0)));
        w = glm::cross(u, b);
    }

    // Half-extent of the target ellipsoid along a unit direction, its support function.
    double target_half_extent(const vec3& dir) const { return glm::length(target_axes * dir); }

    double beam_dose(const vec3& p, int i) const {
        vec3 b, u, w;  // source → isocentre, and the two field axes
        beam_frame(i, b, u, w);
        const vec3 q = p - target_center;
        const double along = glm::dot(q, b);  // + past the isocentre
        const double scale = (sad_mm + along) / sad_mm;
        if (!(scale > 0.05)) return 0.0;
        // The field covers the target's projection, opened by the margin.
        const double hw_u = target_half_extent(u) + margin_mm;
        const double hw_z = target_half_extent(w) + margin_mm;
        const double s_u = glm::dot(q, u) / scale, s_z = glm::dot(q, w) / scale;
        const double sig = penumbra_mm * std::sqrt(2.0);
        auto profile = [&](double s, double hw) {
            return 0.5 * (std::erf((hw - s) / sig) + std::erf((hw + s) / sig));
        };
        // Depth from where the beam enters the elliptic body: solve |(p − t b)/ab| = 1 for t ≥ 0.
        // (The body is infinite along z, so only the in-plane part of the beam matters.)
        const double ax = p.x / body_a_mm, ay = p.y / body_b_mm;
        const double bx = b.x / body_a_mm, by = b.y / body_b_mm;
        const double A = bx * bx + by * by, B = -2.0 * (ax * bx + ay * by),
                     C = ax * ax + ay * ay - 1.0;
        const double disc = B * B - 4.0 * A * C;
        const double depth = disc > 0.0 ? std::max(0.0, (-B + std::sqrt(disc)) / (2.0 * A)) : 0.0;
        const double pdd =
            (1.0 - 0.7 * std::exp(-depth / buildup_mm)) * std::exp(-mu_per_mm * depth);
        return profile(s_u, hw_u) * profile(s_z, hw_z) * pdd / (scale * scale);
    }
    double raw_dose(const vec3& p) const {
        double d = 0.0;
        for (int i = 0; i < beams; ++i) d += beam_dose(p, i);
        return d;
    }
};

PhantomParams with_defaults(const std::string& name, const PhantomInfo& info,
                            const PhantomParams& given) {
    PhantomParams out;
    for (const auto& [k, v] : info.defaults) out[k] = v;
    for (const auto& [k, v] : given) {
        if (!out.count(k)) {
            std::string known;
            for (const auto& [kk, vv] : info.defaults)
                known += std::string(known.empty() ? "" : ", ") + kk;
            throw InputError("phantom " + name + ": unknown parameter '" + k +
                             "'; expected one of " + known);
        }
        if (!std::isfinite(v))
            throw InputError("phantom " + name + ": parameter '" + k + "' is not finite");
        out[k] = v;
    }
    const double size = out["size"];
    if (!(size >= 2 && size <= 2048 && size == std::floor(size)))
        throw InputError("phantom " + name + ": size " + std::to_string(size) +
                         "; expected an integer in [2, 2048]");
    return out;
}

// A size³ float32 grid of the given extent centred on the origin, filled by f(world point).
template <class F>
Volume sample_field(int n, double extent_mm, const std::string& what, F f) {
    Grid grid;
    grid.dims = ivec3(n);
    grid.spacing = vec3(extent_mm / (n - 1));
    grid.origin = vec3(-0.5 * extent_mm);
    Volume volume(grid, SampleType::float32, what);
    float* s = volume.samples<float>();
    tbb::parallel_for(0, n, [&](int k) {
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                s[volume.linear_index(i, j, k)] = float(f(grid.index_to_world(vec3(i, j, k))));
    });
    volume.source = what;
    return volume;
}

}  // namespace

double sphere_field(const vec3& p, double radius_mm) { return radius_mm - glm::length(p); }

double torus_field(const vec3& p, double major_mm, double minor_mm) {
    const double rho = std::hypot(p.x, p.y) - major_mm;
    return minor_mm - std::hypot(rho, p.z);
}

double ellipsoid_field(const vec3& p, const vec3& axes_mm) {
    const double m = std::min(axes_mm.x, std::min(axes_mm.y, axes_mm.z));
    return (1.0 - glm::length(p / axes_mm)) * m;
}

double marschner_lobb(const vec3& p, double f_m, double alpha) {
    const double r = std::hypot(p.x, p.y);
    const double rho_r = std::cos(2.0 * pi * f_m * std::cos(pi * r / 2.0));
    return (1.0 - std::sin(pi * p.z / 2.0) + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha));
}

const std::vector<PhantomInfo>& phantom_catalogue() {
    static const std::vector<PhantomInfo> list = {
        {"sphere",
         "radius_mm − |p|: the sphere of radius_mm at isovalue 0",
         {{"size", 64}, {"extent_mm", 64}, {"radius_mm", 24}},
         0.0},
        {"torus",
         "tube of radius minor_mm about a circle of radius major_mm in the xy plane, isovalue 0",
         {{"size", 64}, {"extent_mm", 64}, {"major_mm", 18}, {"minor_mm", 7}},
         0.0},
        {"ellipsoid",
         "ellipsoid with semi-axes a_mm, b_mm, c_mm at isovalue 0",
         {{"size", 64}, {"extent_mm", 64}, {"a_mm", 26}, {"b_mm", 18}, {"c_mm", 12}},
         0.0},
        {"marschner_lobb",
         "Marschner–Lobb test signal on [−1, 1]³ (extent 2), isovalue 0.5",
         {{"size", 41}, {"f_m", 6}, {"alpha", 0.25}},
         0.5},
        {"dose",
         "synthetic 5-field plan: dose in Gy, 60 Gy at the isocentre; try 30 (50%) and 57 (95%)",
         {{"size", 128}, {"extent_mm", 160}, {"prescription_gy", 60}, {"beams", 5}},
         30.0},
        {"dose_target",
         "the dose phantom's ellipsoidal target (≈ signed distance, mm), isovalue 0",
         {{"size", 128}, {"extent_mm", 160}},
         0.0},
    };
    return list;
}

Volume make_phantom(const std::string& name, const PhantomParams& params) {
    const PhantomInfo* info = nullptr;
    for (const PhantomInfo& p : phantom_catalogue())
        if (name == p.name) info = &p;
    if (!info) {
        std::string known;
        for (const PhantomInfo& p : phantom_catalogue())
            known += std::string(known.empty() ? "" : ", ") + p.name;
        throw InputError("unknown phantom '" + name + "'; expected one of " + known);
    }
    PhantomParams p = with_defaults(name, *info, params);
    const int n = int(p["size"]);
    const std::string what = "phantom " + name;
    if (name == "sphere")
        return sample_field(n, p["extent_mm"], what,
                            [r = p["radius_mm"]](const vec3& x) { return sphere_field(x, r); });
    if (name == "torus")
        return sample_field(
            n, p["extent_mm"], what,
            [R = p["major_mm"], r = p["minor_mm"]](const vec3& x) { return torus_field(x, R, r); });
    if (name == "ellipsoid")
        return sample_field(n, p["extent_mm"], what,
                            [ax = vec3(p["a_mm"], p["b_mm"], p["c_mm"])](const vec3& x) {
                                return ellipsoid_field(x, ax);
                            });
    if (name == "marschner_lobb")
        return sample_field(n, 2.0, what, [f = p["f_m"], a = p["alpha"]](const vec3& x) {
            return marschner_lobb(x, f, a);
        });
    DosePlan plan;
    if (name == "dose_target")
        return sample_field(n, p["extent_mm"], what, [&](const vec3& x) {
            return ellipsoid_field(x - plan.target_center, plan.target_axes);
        });
    plan.prescription_gy = p["prescription_gy"];
    plan.beams = int(p["beams"]);
    if (plan.beams < 1 || plan.beams > 36)
        throw InputError("phantom dose: beams must be in [1, 36]");
    const double norm = plan.prescription_gy / plan.raw_dose(plan.target_center);
    return sample_field(n, p["extent_mm"], what,
                        [&](const vec3& x) { return norm * plan.raw_dose(x); });
}

}  // namespace isoink
