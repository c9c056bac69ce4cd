#include "core/camera.h"
#include "core/error.h"

#include <gtest/gtest.h>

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
