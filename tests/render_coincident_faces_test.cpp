// Clean faces (#29): a box-shaped target contoured every 3 mm and a dose level lying along its
// faces, as in the shared water-phantom plan. The dose is computed on its own 2 mm grid, offset
// half a voxel, with a little noise in every voxel (its level wanders ±0.18 mm about the face,
// as a Monte Carlo dose's does), so which of the two crossings is nearer is the noise's choice,
// pixel by pixel. The level lies within the coincidence tolerance of the face everywhere, so
// every pixel of each face must show it — the face's shade tinted by the level, not patches of
// the bare face where the noise put the level behind.
#include "core/random.h"
#include "dicom/dicom_rt.h"
#include "render/render.h"
#include "test_util.h"
#include "volume/macrocells.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace isoink {
namespace {

// A box [−h, h]² × the planes' span, contoured on axial planes every 3 mm from z0 to z1 and
// moved by `shift` (so its faces fall on, or between, the field's lattice planes).
Roi box_roi(double h, double z0, double z1, const vec3& shift) {
    Roi roi;
    roi.name = "box";
    for (double z = z0; z <= z1 + 1e-9; z += 3.0) {
        Contour c;
        c.type = "CLOSED_PLANAR";
        for (const vec2 q : {vec2(-h, -h), vec2(h, -h), vec2(h, h), vec2(-h, h)})
            c.points.push_back(vec3(q, z) + shift);
        roi.contours.push_back(c);
    }
    return roi;
}

// The signed distance to an axis-aligned box (positive inside).
double box_distance(const vec3& p, const vec3& lo, const vec3& hi) {
    const vec3 c = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    const vec3 q = glm::abs(p - c) - half;
    const double outside = glm::length(glm::max(q, vec3(0.0)));
    const double inside = std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
    return -(outside + inside);
}

struct Face {
    std::string name;
    CameraSpec camera;
    int axis;     // the face is normal to this world axis …
    double sign;  // … on this side of the box
};

TEST(RenderCoincidentFaces, ADoseLevelAlongATargetsFaceTintsEveryPixelOfIt) {
    for (const vec3 shift : {vec3(0.0), vec3(0.37, 0.61, 0.23)}) {
        // Contours at z = −15 … 15: the lids lie half a gap beyond, at ±16.5 (stacked slabs).
        const double h = 15.0;
        const Roi roi = box_roi(h, -15.0, 15.0, shift);
        Grid base;
        base.spacing = vec3(1.0);
        base.dims = ivec3(1);
        const Volume target = structure_field(roi, base, 1, "box");
        const vec3 lo = vec3(-h, -h, -16.5) + shift, hi = vec3(h, h, 16.5) + shift;

        // The dose: 95 % of 2 Gy on the box's faces, rising inside over a 3 mm penumbra.
        Grid dg;
        dg.spacing = vec3(2.0);
        dg.origin = vec3(-31.0);
        dg.dims = ivec3(32);
        Volume dose(dg, SampleType::float32);
        std::uint64_t state = 2029;
        for (int k = 0; k < dg.dims.z; ++k)
            for (int j = 0; j < dg.dims.y; ++j)
                for (int i = 0; i < dg.dims.x; ++i) {
                    const double sd = box_distance(dg.index_to_world(vec3(i, j, k)), lo, hi);
                    const double noise = 0.006 * (2.0 * unit_double(splitmix64(state)) - 1.0);
                    dose.set_value(i, j, k, 2.0 * (0.95 + 0.05 * std::tanh(sd / 3.0)) + noise);
                }
        const Macrocells dose_blocks(dose), target_blocks(target);
        // The level first (a figure's isodoses come before its structures), transparent.
        SurfaceLayer level;
        level.volume = &dose;
        level.blocks = &dose_blocks;
        level.isovalue = 1.9;
        level.color = vec3(0.0, 0.58, 0.0);
        level.opacity = 0.3;
        level.first_crossing_only = true;
        SurfaceLayer box;
        box.volume = &target;
        box.blocks = &target_blocks;
        box.color = vec3(1.0, 1.0, 0.0);
        box.opacity = 1.0;

        const auto view = [](const vec3& eye) {
            CameraSpec s;
            s.projection = Projection::orthographic;
            s.eye = eye;
            s.target = vec3(0.0);
            s.up = std::abs(eye.z) > 0.0 ? vec3(0, 1, 0) : vec3(0, 0, 1);
            s.height_mm = 48.0;
            return s;
        };
        // A side face (across the planes, in the contours) and a lid (beyond the end plane).
        const Face faces[] = {{"anterior side face", view(vec3(0, -150, 0)), 1, -1.0},
                              {"left side face", view(vec3(150, 0, 0)), 0, 1.0},
                              {"superior lid", view(vec3(0, 0, 150)), 2, 1.0}};
        for (const Face& face : faces) {
            const Camera cam(face.camera, 96, 96);
            Film film(96, 96);
            render({level, box}, cam, ShadingParams{}, RenderSettings{}, film);
            ASSERT_TRUE(test::film_is_finite(film));
            // The face's shade: the box's, tinted by the level in front (both facing the eye).
            const ShadingParams shading;
            const vec3 n = -cam.forward(), v = -cam.forward();
            const vec3 bare = shade(shading, box.color, n, v);
            const vec3 tinted = 0.3 * shade(shading, level.color, n, v) + 0.7 * bare;
            const double gap = glm::length(tinted - bare);
            int inner = 0, off = 0;
            double worst = 0.0;
            for (int y = 0; y < 96; ++y)
                for (int x = 0; x < 96; ++x) {
                    const Ray r = cam.ray(x + 0.5, y + 0.5);
                    const double plane = face.sign > 0 ? hi[face.axis] : lo[face.axis];
                    const double t = (plane - r.origin[face.axis]) / r.dir[face.axis];
                    const vec3 p = r.at(t);
                    bool in = true;  // 3 mm inside the face's edges
                    for (int a = 0; a < 3; ++a)
                        if (a != face.axis && !(p[a] > lo[a] + 3.0 && p[a] < hi[a] - 3.0))
                            in = false;
                    if (!in) continue;
                    ++inner;
                    const double d = glm::length(vec3(film.rgba(x, y)) - tinted);
                    worst = std::max(worst, d);
                    off += d > 0.25 * gap;
                }
            EXPECT_GT(inner, 1500) << face.name;
            // The level's own bumps (its normal wanders with the noise) shade it a little; a
            // pixel where the bare face shows is a whole `gap` off.
            EXPECT_EQ(off, 0) << face.name << ", shift " << shift.x << ": " << off << " of "
                              << inner << " pixels off the tinted shade (worst " << worst
                              << ", the level hidden is " << gap << ")";
        }
    }
}

}  // namespace
}  // namespace isoink
