#include "core/camera.h"
#include "core/error.h"
#include "core/simd.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

namespace isoink {

TEST(Camera, CentreRayLooksAtTheTarget) {
    CameraSpec spec;
    spec.eye = vec3(10, -300, 40);
    spec.target = vec3(5, 2, -1);
    const Camera cam(spec, 640, 480);
    const Ray r = cam.ray(320, 240);
    EXPECT_NEAR(glm::length(glm::cross(r.dir, glm::normalize(spec.target - spec.eye))), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(r.dir), 1.0, 1e-12);
}

TEST(Camera, ProjectInvertsRayForBothProjections) {
    for (Projection proj : {Projection::perspective, Projection::orthographic}) {
        CameraSpec spec;
        spec.projection = proj;
        spec.eye = orbit_eye(vec3(1, 2, 3), 40, 25, 250);
        spec.target = vec3(1, 2, 3);
        spec.height_mm = 120;
        const Camera cam(spec, 300, 200);
        for (const vec2 px : {vec2(0.5, 0.5), vec2(299.5, 10.25), vec2(150, 100), vec2(17, 190)}) {
            const Ray r = cam.ray(px.x, px.y);
            double depth = 0.0;
            const vec2 back = cam.project(r.at(173.0), &depth);
            EXPECT_NEAR(back.x, px.x, 1e-9);
            EXPECT_NEAR(back.y, px.y, 1e-9);
            EXPECT_GT(depth, 0.0);
        }
    }
}

// Camera::rays gives ray()'s rays to the bit, on every instruction set, for both projections,
// an odd aspect, points inside and at the edges of the image, and batches of 1 … 21.
TEST(Camera, RaysInLanesAreRayBits) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const std::string& isa : simd_targets_available()) {
        limit_simd(isa);
        for (Projection proj : {Projection::perspective, Projection::orthographic}) {
            CameraSpec spec;
            spec.projection = proj;
            spec.eye = vec3(31.5, -280.25, 77.0);
            spec.target = vec3(-3, 4, 11);
            spec.up = vec3(0.1, 0.2, 1.0);
            spec.fov_deg = 33.0;
            spec.height_mm = 187.0;
            const Camera cam(spec, 97, 61);
            for (int n = 1; n <= 21; ++n) {  // several calls' worth of lanes too
                double x[21], y[21];
                for (int i = 0; i < n; ++i) {
                    x[i] = i == 0 ? 0.0 : i == 1 ? 97.0 : 97.0 * u(rng);
                    y[i] = i == 0 ? 61.0 : i == 1 ? 0.0 : 61.0 * u(rng);
                }
                Ray got[21];
                cam.rays(x, y, n, got);
                for (int i = 0; i < n; ++i) {
                    const Ray want = cam.ray(x[i], y[i]);
                    EXPECT_EQ(std::memcmp(&want.origin, &got[i].origin, sizeof(vec3)), 0)
                        << isa << " point " << i;
                    EXPECT_EQ(std::memcmp(&want.dir, &got[i].dir, sizeof(vec3)), 0)
                        << isa << " point " << i;
                }
            }
        }
    }
    limit_simd("best");
}

TEST(Camera, OrbitAzimuthZeroLooksFromMinusY) {
    const vec3 eye = orbit_eye(vec3(0), 0, 0, 100);
    EXPECT_NEAR(eye.y, -100, 1e-12);
    EXPECT_NEAR(orbit_eye(vec3(0), 90, 0, 100).x, 100, 1e-12);
    EXPECT_NEAR(orbit_eye(vec3(0), 0, 90, 100).z, 100, 1e-12);
}

TEST(Camera, LookingAlongUpStillGivesAFrame) {
    CameraSpec spec;
    spec.eye = vec3(0, 0, 100);
    spec.target = vec3(0);
    const Camera cam(spec, 64, 64);
    const Ray r = cam.ray(10, 50);
    EXPECT_TRUE(std::isfinite(r.dir.x) && std::isfinite(r.dir.y) && std::isfinite(r.dir.z));
}

TEST(Camera, RefusesCoincidentEyeAndTarget) {
    CameraSpec spec;
    spec.eye = spec.target = vec3(1, 1, 1);
    EXPECT_THROW(Camera(spec, 10, 10), InputError);
}

}  // namespace isoink
