#include "core/camera.h"

#include "core/error.h"

#include <cmath>

namespace isoink {

vec3 orbit_eye(const vec3& center, double azimuth_deg, double elevation_deg, double distance_mm) {
    const double az = glm::radians(azimuth_deg), el = glm::radians(elevation_deg);
    return center + distance_mm * vec3(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el),
                                       std::sin(el));
}

Camera::Camera(const CameraSpec& spec, int width, int height)
    : spec_(spec), width_(width), height_(height) {
    const vec3 view = spec.target - spec.eye;
    if (!(glm::length(view) > 0.0))
        throw InputError("camera: eye and target coincide; expected distinct points");
    forward_ = glm::normalize(view);
    vec3 r = glm::cross(forward_, spec.up);
    if (glm::length(r) < 1e-9 * glm::length(spec.up) || !(glm::length(spec.up) > 0.0)) {
        // Looking straight along up (an orbit at ±90° elevation): pick the y axis instead.
        r = glm::cross(forward_, std::abs(forward_.y) < 0.9 ? vec3(0, 1, 0) : vec3(1, 0, 0));
    }
    right_ = glm::normalize(r);
    up_ = glm::cross(right_, forward_);
    if (spec.projection == Projection::perspective) {
        if (!(spec.fov_deg > 0.0 && spec.fov_deg < 179.0))
            throw InputError("camera.fov_deg: expected a value in (0, 179), found " +
                             std::to_string(spec.fov_deg));
        half_h_ = std::tan(glm::radians(spec.fov_deg) * 0.5);
    } else {
        if (!(spec.height_mm > 0.0))
            throw InputError("camera.height_mm: expected a positive size, found " +
                             std::to_string(spec.height_mm));
        half_h_ = spec.height_mm * 0.5;
    }
}

Ray Camera::ray(double x, double y) const {
    // Normalised device coordinates: sx in [-aspect, aspect], sy in [-1, 1], y up.
    const double aspect = double(width_) / double(height_);
    const double sx = (2.0 * x / width_ - 1.0) * aspect;
    const double sy = 1.0 - 2.0 * y / height_;
    if (spec_.projection == Projection::perspective) {
        const vec3 d = forward_ + half_h_ * (sx * right_ + sy * up_);
        return Ray{spec_.eye, glm::normalize(d)};
    }
    return Ray{spec_.eye + half_h_ * (sx * right_ + sy * up_), forward_};
}

vec2 Camera::project(const vec3& p_world, double* depth_mm) const {
    const vec3 q = p_world - spec_.eye;
    const double z = glm::dot(q, forward_);
    if (depth_mm) *depth_mm = z;
    double sx = glm::dot(q, right_), sy = glm::dot(q, up_);
    if (spec_.projection == Projection::perspective) {
        sx /= z * half_h_;
        sy /= z * half_h_;
    } else {
        sx /= half_h_;
        sy /= half_h_;
    }
    const double aspect = double(width_) / double(height_);
    return vec2((sx / aspect + 1.0) * 0.5 * width_, (1.0 - sy) * 0.5 * height_);
}

vec3 Camera::view_vector(const vec3& p_world) const {
    if (spec_.projection == Projection::orthographic) return -forward_;
    return glm::normalize(spec_.eye - p_world);
}

double Camera::pixels_per_mm() const {
    // half_h_ is tan(fov/2) (perspective) or half the view's height in mm (orthographic).
    const double half_mm = spec_.projection == Projection::orthographic
                               ? half_h_
                               : half_h_ * glm::length(spec_.target - spec_.eye);
    return 0.5 * height_ / half_mm;
}

}  // namespace isoink
