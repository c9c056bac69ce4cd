// Math aliases over GLM, and the ray and box types every stage shares.
#pragma once

#include <glm/glm.hpp>

namespace isoink {

using vec2 = glm::dvec2;
using vec3 = glm::dvec3;
using vec4 = glm::dvec4;
using mat3 = glm::dmat3;
using ivec3 = glm::ivec3;
using fvec3 = glm::vec3;
using fvec4 = glm::vec4;

// A ray o + t d. In world space t is in millimetres when d is a unit vector.
struct Ray {
    vec3 origin{0.0};
    vec3 dir{0.0, 0.0, 1.0};
    vec3 at(double t) const { return origin + t * dir; }
};

// An axis-aligned box.
struct Box {
    vec3 lo{0.0};
    vec3 hi{0.0};
    vec3 center() const { return 0.5 * (lo + hi); }
    vec3 extent() const { return hi - lo; }
};

// Clips the ray to the box: returns false when they do not meet in [t_min, t_max].
inline bool clip_ray_to_box(const Ray& ray, const Box& box, double& t_min, double& t_max) {
    for (int a = 0; a < 3; ++a) {
        if (ray.dir[a] == 0.0) {
            if (ray.origin[a] < box.lo[a] || ray.origin[a] > box.hi[a]) return false;
            continue;
        }
        const double inv = 1.0 / ray.dir[a];
        double t0 = (box.lo[a] - ray.origin[a]) * inv;
        double t1 = (box.hi[a] - ray.origin[a]) * inv;
        if (t0 > t1) std::swap(t0, t1);
        t_min = t0 > t_min ? t0 : t_min;
        t_max = t1 < t_max ? t1 : t_max;
        if (t_min > t_max) return false;
    }
    return true;
}

}  // namespace isoink
