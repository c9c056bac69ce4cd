// Pinhole (perspective) and orthographic cameras: image point → world ray, world point → image.
// Image coordinates: x right, y down, pixel (i, j) covers [i, i+1) × [j, j+1).
#pragma once

#include "core/math.h"

namespace isoink {

enum class Projection { perspective, orthographic };

struct CameraSpec {
    Projection projection = Projection::perspective;
    vec3 eye{0.0, -400.0, 0.0};
    vec3 target{0.0};
    vec3 up{0.0, 0.0, 1.0};
    double fov_deg = 30.0;     // vertical field of view, perspective only
    double height_mm = 200.0;  // height of the view, orthographic only
};

// Orbit about a centre: azimuth 0 looks from −y toward +y (the anterior view in LPS),
// azimuth 90 from +x; elevation lifts the eye toward +z, which stays up.
vec3 orbit_eye(const vec3& center, double azimuth_deg, double elevation_deg, double distance_mm);

class Camera {
public:
    // Throws InputError when eye == target, up is parallel to the view, or angles are out of range.
    Camera(const CameraSpec& spec, int width, int height);

    // The ray through image point (x, y) in pixels; dir is unit length, t in millimetres.
    Ray ray(double x, double y) const;
    // ray() for n image points, 8 at a time in SIMD lanes (core/camera_lanes.cpp): the same
    // operations in the same order, so the same bits.
    void rays(const double* x, const double* y, int n, Ray* out) const;
    // The image point of a world point and its depth along the view axis (mm, > 0 in front).
    vec2 project(const vec3& p_world, double* depth_mm = nullptr) const;
    // View vector at a world point: unit, from the point toward the eye (perspective) or −forward.
    vec3 view_vector(const vec3& p_world) const;

    const CameraSpec& spec() const { return spec_; }
    const vec3& forward() const { return forward_; }
    const vec3& right() const { return right_; }  // the image's +x direction in world space
    // Pixels per millimetre in the plane through the target normal to the view (exact
    // everywhere for an orthographic camera, at the target's depth for a perspective one).
    double pixels_per_mm() const;
    int width() const { return width_; }
    int height() const { return height_; }

private:
    CameraSpec spec_;
    int width_, height_;
    vec3 forward_, right_, up_;
    double half_h_;  // half image height: tan(fov/2) (perspective) or mm (orthographic)
};

}  // namespace isoink
