#include "surface/analytic_shapes.h"

#include "surface/curvature.h"

#include <cmath>
#include <numbers>

namespace isoink {
namespace {
constexpr double pi = std::numbers::pi;
}

std::vector<SurfaceTruth> sphere_truth(double r, int count) {
    std::vector<SurfaceTruth> out;
    const int m = int(std::sqrt(double(count)));
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            // Fibonacci-like spread without the poles' clustering.
            const double z = 1.0 - 2.0 * (i + 0.5) / m, ph = 2 * pi * (j + 0.37 * i) / m;
            const double s = std::sqrt(1 - z * z);
            const vec3 n(s * std::cos(ph), s * std::sin(ph), z);
            out.push_back({r * n, n, 1.0 / r, 1.0 / r, vec3(0.0)});
        }
    return out;
}

std::vector<SurfaceTruth> torus_truth(double R, double r, int count) {
    std::vector<SurfaceTruth> out;
    const int m = int(std::sqrt(double(count)));
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            const double u = 2 * pi * (i + 0.5) / m,
                         v = 2 * pi * (j + 0.5) / m;  // around z, around the tube
            const vec3 n(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
            const vec3 p = vec3(R * std::cos(u), R * std::sin(u), 0.0) + r * n;
            // Around the tube: 1/r; along the ring: cos v / (R + r cos v). |1/r| is the larger.
            const vec3 tube(-std::sin(v) * std::cos(u), -std::sin(v) * std::sin(u), std::cos(v));
            out.push_back({p, n, 1.0 / r, std::cos(v) / (R + r * std::cos(v)), tube});
        }
    return out;
}

std::vector<SurfaceTruth> ellipsoid_truth(const vec3& ax, int count) {
    // The implicit F = Σ x²/a² has analytic derivatives; the geometry tensor of any implicit
    // function gives its level set's exact curvatures. (Checked against the closed-form Gaussian
    // and mean curvature in the tests.)
    std::vector<SurfaceTruth> out;
    const int m = int(std::sqrt(double(count)));
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            const double th = pi * (i + 0.5) / m, ph = 2 * pi * (j + 0.5) / m;
            const vec3 p(ax.x * std::sin(th) * std::cos(ph), ax.y * std::sin(th) * std::sin(ph),
                         ax.z * std::cos(th));
            // φ = 1 − F increases inward like the phantom: g = −∇F, H = −∇²F.
            const vec3 g = -2.0 * p / (ax * ax);
            const mat3 H = -2.0 * mat3(1 / (ax.x * ax.x), 0, 0, 0, 1 / (ax.y * ax.y), 0, 0, 0,
                                       1 / (ax.z * ax.z));
            const Curvature c = curvature_from_derivatives(g, H, 0.0);
            out.push_back({p, c.normal, c.k1, c.k2, c.umbilic ? vec3(0.0) : c.e1});
        }
    return out;
}

}  // namespace isoink
