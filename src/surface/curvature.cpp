#include "surface/curvature.h"

#include <cmath>

namespace isoink {

void tangent_basis(const vec3& n, vec3& u, vec3& v) {
    const vec3 a = std::abs(n.x) <= std::abs(n.y) && std::abs(n.x) <= std::abs(n.z)
                       ? vec3(1, 0, 0)
                       : (std::abs(n.y) <= std::abs(n.z) ? vec3(0, 1, 0) : vec3(0, 0, 1));
    u = glm::normalize(glm::cross(a, n));
    v = glm::cross(n, u);
}

Curvature curvature_from_derivatives(const vec3& g, const mat3& H, double gradient_floor) {
    Curvature c;
    const double len = glm::length(g);
    if (!(len > gradient_floor) || !std::isfinite(len)) return c;
    c.valid = true;
    c.normal = -g / len;
    vec3 u, v;
    tangent_basis(c.normal, u, v);
    // G restricted to span(u, v): P u = u, so uᵀ G v = −uᵀ H v / |g|.
    const double a = -glm::dot(u, H * u) / len;
    const double b = -glm::dot(u, H * v) / len;
    const double d = -glm::dot(v, H * v) / len;
    const double mean = 0.5 * (a + d);
    const double half_gap = std::hypot(0.5 * (a - d), b);
    const double kp = mean + half_gap, km = mean - half_gap;
    const bool first_is_plus = std::abs(kp) >= std::abs(km);
    c.k1 = first_is_plus ? kp : km;
    c.k2 = first_is_plus ? km : kp;
    c.umbilic = 2.0 * half_gap <= 1e-6 * std::max(std::abs(kp), std::abs(km)) + 1e-12;
    if (c.umbilic) {
        c.e1 = u;
    } else {
        // Eigenvector of [[a, b], [b, d]] for k1: (b, k1 − a) or (k1 − d, b), the longer one.
        const vec2 p(b, c.k1 - a), q(c.k1 - d, b);
        const vec2 w = glm::length(p) >= glm::length(q) ? p : q;
        c.e1 = glm::normalize(w.x * u + w.y * v);
    }
    c.e2 = glm::cross(c.normal, c.e1);
    return c;
}

}  // namespace isoink
