// Contours against truth: a sphere's orthographic contour is a great circle, its perspective
// contour the circle of tangency; a torus seen from its axis has two loops; every loop is closed
// or ends on the volume's boundary.
#include "lines/brute_force.h"
#include "lines/visibility.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>

namespace isoink {
namespace {

TEST(Contours, SphereOrthographicContourIsAGreatCircle) {
    const double R = 20.0;
    const Volume v = make_phantom("sphere", {{"size", 64}, {"extent_mm", 64}, {"radius_mm", R}});
    const Macrocells b(v);
    CameraSpec spec;
    spec.projection = Projection::orthographic;
    spec.eye = vec3(3, -200, 2);  // looking along +y, slightly off the axis of the grid
    spec.target = vec3(3, 0, 2);
    const Camera cam(spec, 256, 256);
    LineCounters c;
    const std::vector<Polyline> lines = extract_contours(v, b, 0.0, cam, &c);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_TRUE(lines[0].closed);
    EXPECT_EQ(c.open_ends, 0u);
    double worst_r = 0, worst_y = 0;
    for (const vec3& p : lines[0].points) {
        worst_r = std::max(worst_r, std::abs(glm::length(p) - R));
        worst_y = std::max(worst_y, std::abs(p.y));
    }
    // Measured: radius within 0.017 mm (the mesh's chords inside the sphere), plane within
    // 9e-5 mm. Bounds 1.5× and 10×.
    EXPECT_LT(worst_r, 0.026);
    EXPECT_LT(worst_y, 1e-3);
    EXPECT_GT(lines[0].points.size(), 100u);
}

TEST(Terminator, SphereTerminatorIsTheGreatCircleFacingTheLight) {
    // n̂·l = 0 on a sphere is the great circle in the plane through the centre normal to l, from
    // any viewpoint: it needs no camera.
    const double R = 20.0;
    const Volume v = make_phantom("sphere", {{"size", 64}, {"extent_mm", 64}, {"radius_mm", R}});
    const Macrocells b(v);
    LineFunction fn;
    fn.kind = LineType::terminator;
    fn.normal = glm::normalize(vec3(1, 2, 2));
    LineCounters c;
    const std::vector<Polyline> lines = extract_lines(v, b, 0.0, fn, &c);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_TRUE(lines[0].closed);
    EXPECT_EQ(lines[0].type, LineType::terminator);
    double worst_r = 0, worst_plane = 0, length = 0;
    const auto& pts = lines[0].points;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        worst_r = std::max(worst_r, std::abs(glm::length(pts[i]) - R));
        worst_plane = std::max(worst_plane, std::abs(glm::dot(pts[i], fn.normal)));
        length += glm::length(pts[(i + 1) % pts.size()] - pts[i]);
    }
    EXPECT_LT(worst_r, 0.026);     // as the contour: the mesh's chords
    EXPECT_LT(worst_plane, 0.05);  // central-difference normals of a linear-in-r field
    EXPECT_NEAR(length, 2 * 3.14159265358979 * R, 0.01 * 2 * 3.14159265358979 * R);
}

TEST(Contours, SpherePerspectiveContourIsTheCircleOfTangency) {
    const double R = 20.0, D = 80.0;
    const Volume v = make_phantom("sphere", {{"size", 64}, {"extent_mm", 64}, {"radius_mm", R}});
    const Macrocells b(v);
    CameraSpec spec;
    spec.eye = vec3(0, -D, 0);
    spec.target = vec3(0);
    spec.fov_deg = 60;
    const Camera cam(spec, 256, 256);
    const std::vector<Polyline> lines = extract_contours(v, b, 0.0, cam);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_TRUE(lines[0].closed);
    // Tangent rays from the eye touch the sphere on the plane y = −R²/D, in a circle of radius
    // R·sqrt(1 − R²/D²).
    const double plane = -R * R / D, radius = R * std::sqrt(1 - R * R / (D * D));
    double worst_plane = 0, worst_radius = 0;
    for (const vec3& p : lines[0].points) {
        worst_plane = std::max(worst_plane, std::abs(p.y - plane));
        worst_radius = std::max(worst_radius, std::abs(std::hypot(p.x, p.z) - radius));
    }
    // Measured 0.0042 and 0.017 mm.
    EXPECT_LT(worst_plane, 0.0063);
    EXPECT_LT(worst_radius, 0.026);
}

TEST(Contours, TorusFromItsAxisHasTwoLoopsAndObliqueViewsStayClosed) {
    const Volume v =
        make_phantom("torus", {{"size", 64}, {"extent_mm", 64}, {"major_mm", 18}, {"minor_mm", 7}});
    const Macrocells b(v);
    CameraSpec spec;
    spec.projection = Projection::orthographic;
    spec.eye = vec3(0.3, 0.2, 200);
    spec.target = vec3(0.3, 0.2, 0);
    spec.up = vec3(0, 1, 0);
    const Camera top(spec, 128, 128);
    const auto loops = extract_contours(v, b, 0.0, top);
    ASSERT_EQ(loops.size(), 2u);  // the outer and inner equators
    double r0 = 0, r1 = 0;
    for (const vec3& p : loops[0].points) r0 += std::hypot(p.x, p.y) / loops[0].points.size();
    for (const vec3& p : loops[1].points) r1 += std::hypot(p.x, p.y) / loops[1].points.size();
    EXPECT_NEAR(std::max(r0, r1), 25.0, 0.035);  // measured 24.978 and 11.012
    EXPECT_NEAR(std::min(r0, r1), 11.0, 0.035);
    for (double az : {10.0, 47.0, 80.0}) {
        CameraSpec s;
        s.eye = orbit_eye(vec3(0), az, 35, 150);
        s.target = vec3(0);
        LineCounters c;
        const auto lines = extract_contours(v, b, 0.0, Camera(s, 128, 128), &c);
        EXPECT_EQ(c.open_ends, 0u) << az;  // the torus lies inside the volume: every loop closes
        for (const Polyline& l : lines) EXPECT_TRUE(l.closed) << az;
    }
}

TEST(Contours, SurfacesCutByTheVolumeBoundaryGiveOpenLinesEndingThere) {
    // A sphere larger than the box: its contour leaves the volume.
    const Volume v = make_phantom("sphere", {{"size", 40}, {"extent_mm", 40}, {"radius_mm", 24}});
    const Macrocells b(v);
    CameraSpec spec;
    spec.projection = Projection::orthographic;
    spec.eye = vec3(0, -200, 0);
    spec.target = vec3(0);
    LineCounters c;
    const auto lines = extract_contours(v, b, 0.0, Camera(spec, 64, 64), &c);
    ASSERT_FALSE(lines.empty());
    EXPECT_GT(c.open_ends, 0u);
    for (const Polyline& l : lines) {
        if (l.closed) continue;
        for (const vec3& end : {l.points.front(), l.points.back()}) {
            const double edge = std::max({std::abs(end.x), std::abs(end.y), std::abs(end.z)});
            EXPECT_NEAR(edge, 20.0, 1.1) << "open ends lie in the boundary cells";
        }
    }
}

TEST(Visibility, ASpherePartlyBehindAnotherHidesWhatItShould) {
    // Two spheres of radius 10: A at x = −6, B at x = +6, y = 25 (farther from an eye at −y).
    Grid g;
    g.dims = ivec3(72, 72, 48);
    g.origin = vec3(-36, -20, -24);
    Volume v(g, SampleType::float32);
    const vec3 a(-6, 0, 0), b(6, 25, 0);
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i) {
                const vec3 p = g.index_to_world(vec3(i, j, k));
                v.set_value(i, j, k,
                            std::max(10.0 - glm::length(p - a), 10.0 - glm::length(p - b)));
            }
    const Macrocells blocks(v);
    CameraSpec spec;
    spec.projection = Projection::orthographic;
    spec.eye = vec3(0, -200, 0);
    spec.target = vec3(0);
    const Camera cam(spec, 128, 128);
    std::vector<Polyline> lines = extract_contours(v, blocks, 0.0, cam);
    ASSERT_EQ(lines.size(), 2u);
    for (int stride : {1, 4}) {
        VisibilityCounters c;
        compute_visibility(lines, {Occluder{&v, &blocks, 0.0}}, cam, stride, 0.5, &c);
        int wrong = 0, hidden = 0;
        for (const Polyline& l : lines)
            for (std::size_t i = 0; i < l.points.size(); ++i) {
                const vec3 p = l.points[i];
                // Seen along +y, a point of B's contour (y ≈ 25) is hidden when it lies inside A's
                // disc in x–z; A's contour (y ≈ 0) is in front of everything.
                const bool truth = p.y < 12.0 || std::hypot(p.x - a.x, p.z - a.z) > 10.0;
                // Skip points within 0.3 mm of the disc's rim, where the mesh decides.
                if (p.y > 12.0 && std::abs(std::hypot(p.x - a.x, p.z - a.z) - 10.0) < 0.3) continue;
                wrong += l.visible[i] != truth;
                hidden += !l.visible[i];
            }
        EXPECT_EQ(wrong, 0) << "stride " << stride;
        EXPECT_GT(hidden, 20) << "stride " << stride;
        if (stride == 4) EXPECT_LT(c.tested, c.vertices / 2);
    }
}

TEST(CuttingPlanes, ASphereIsCutInItsAnalyticCircles) {
    const double R = 20.0;
    const Volume v = make_phantom("sphere", {{"size", 64}, {"extent_mm", 64}, {"radius_mm", R}});
    const Macrocells b(v);
    for (const vec3 normal : {vec3(0, 0, 1), vec3(1, 0, 0), glm::normalize(vec3(1, 2, 2))})
        for (double offset : {0.0, 8.0, -13.5}) {
            LineFunction fn;
            fn.kind = LineType::plane;
            fn.normal = normal;
            fn.offset_mm = offset;
            LineCounters c;
            const auto lines = extract_lines(v, b, 0.0, fn, &c);
            ASSERT_EQ(lines.size(), 1u) << offset;
            EXPECT_TRUE(lines[0].closed);
            const double radius = std::sqrt(R * R - offset * offset);
            double worst_plane = 0, worst_radius = 0;
            for (const vec3& p : lines[0].points) {
                worst_plane = std::max(worst_plane, std::abs(glm::dot(p, normal) - offset));
                worst_radius =
                    std::max(worst_radius, std::abs(glm::length(p - offset * normal) - radius));
            }
            EXPECT_LT(worst_plane, 1e-9);    // the cut of a linear mesh by a plane is exact
            EXPECT_LT(worst_radius, 0.026);  // the mesh's chords, as for contours
        }
}

}  // namespace
}  // namespace isoink
