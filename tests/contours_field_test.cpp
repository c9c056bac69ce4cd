// Structures from planar contours against analytic truth (contours/contour_field.h): ellipsoids,
// a torus lying in the axial plane and two merging spheres, contoured every 2, 3 and 5 mm and
// reconstructed on lattices of 0.5 and 1 mm. The cubic reconstruction meets the targets at 3 mm
// on the 0.5 mm lattice; the linear one, kept for comparison, is measured beside it (the table
// of docs/structures.md is this test's output).
#include "contours/contour_field.h"
#include "contours/plane_distance.h"
#include "shapes/analytic_contours.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace isoink {
namespace {

using test::FieldMeasures;

const test::AnalyticShape& shape(int i) {
    static const test::AnalyticShape shapes[] = {
        test::ellipsoid(vec3(0.0), vec3(20, 14, 11)),
        test::torus(vec3(0.0), 15.0, 6.0),
        test::merging_spheres(vec3(0.0), 10.0, 6.0, 1.5),
    };
    return shapes[i];
}

FieldMeasures measured(int i, double gap, ContourInterpolation m, double spacing = 0.5) {
    return test::measure(shape(i), test::reconstruct(shape(i), gap, 0.37, spacing, m));
}

TEST(ContourField, MeetsTheTargetsAtThreeMillimetrePlanes) {
    std::printf(
        "| shape | planes | lattice | method | normal mean ° | normal p95 ° | "
        "distance p95 mm | IoU top | IoU side |\n|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < 3; ++i)
        for (double gap : {2.0, 3.0, 5.0})
            for (double spacing : {0.5, 1.0})
                for (ContourInterpolation m :
                     {ContourInterpolation::linear, ContourInterpolation::cubic}) {
                    const FieldMeasures f = measured(i, gap, m, spacing);
                    std::printf(
                        "| %s | %.0f mm | %.1f mm | %s | %.2f | %.2f | %.3f | %.4f | %.4f |\n",
                        shape(i).name.c_str(), gap, spacing, contour_interpolation_name(m),
                        f.normal_mean_deg, f.normal_p95_deg, f.distance_p95_mm, f.iou_top,
                        f.iou_side);
                }
    const FieldMeasures e = measured(0, 3.0, ContourInterpolation::cubic);
    EXPECT_LE(e.normal_mean_deg, 1.2);
    EXPECT_LE(e.normal_p95_deg, 2.5);
    EXPECT_LE(e.distance_p95_mm, 0.15);
    EXPECT_GE(std::min(e.iou_top, e.iou_side), 0.985);
    const FieldMeasures t = measured(1, 3.0, ContourInterpolation::cubic);
    EXPECT_LE(t.normal_p95_deg, 15.0);
    EXPECT_LE(t.distance_p95_mm, 0.15);
    EXPECT_GE(std::min(t.iou_top, t.iou_side), 0.96);
    const FieldMeasures s = measured(2, 3.0, ContourInterpolation::cubic);
    EXPECT_LE(s.normal_p95_deg, 4.5);
    EXPECT_LE(s.distance_p95_mm, 0.15);
    EXPECT_GE(std::min(s.iou_top, s.iou_side), 0.985);
    // The linear reconstruction misses them: the kink at every plane, the flat lids.
    const FieldMeasures l = measured(0, 3.0, ContourInterpolation::linear);
    EXPECT_GT(l.normal_p95_deg, 2.0 * e.normal_p95_deg);
    EXPECT_GT(l.distance_p95_mm, 2.0 * e.distance_p95_mm);
}

// The torus's hole: the field's zero along +x through its centre, at its mid-plane.
TEST(ContourField, TheTorusHoleKeepsItsRadius) {
    for (double gap : {2.0, 3.0, 5.0}) {
        const test::SampledField f =
            test::reconstruct(shape(1), gap, 0.37, 0.5, ContourInterpolation::cubic);
        double prev = f.at(vec3(0.0)), hole = 0.0;
        for (double x = 0.01; x < 15.0; x += 0.01) {
            const double v = f.at(vec3(x, 0, 0));
            if (prev <= 0 && v > 0) {
                hole = x - 0.01 * v / (v - prev);
                break;
            }
            prev = v;
        }
        EXPECT_NEAR(hole, 15.0 - 6.0, 0.5) << gap << " mm planes";
    }
}

// Each contour lies on the reconstructed surface: on a plane that falls on a lattice slice the
// field is the plane's own distance image, exactly.
TEST(ContourField, PassesThroughEveryContourOnItsPlane) {
    const test::AnalyticShape& s = shape(2);
    // Planes every 2 mm from a slice of the 0.5 mm lattice (the box's bottom is −10 mm).
    const test::SampledField f = test::reconstruct(s, 2.0, 0.25, 0.5, ContourInterpolation::cubic);
    int planes = 0;
    for (double z = s.lo.z + 0.5; z < s.hi.z; z += 2.0) {
        ContourPlane p;
        p.w = z - f.origin.z;
        for (auto poly : s.section(z)) {
            for (vec2& q : poly) q -= vec2(f.origin);
            p.polygons.push_back(poly);
        }
        if (p.polygons.empty()) continue;
        const std::vector<float> d =
            plane_distance_image(p, f.grid.dims.x, f.grid.dims.y, 0.5, 0.5, 4.0);
        const int k = int(std::lround(p.w / 0.5));
        ASSERT_NEAR(k * 0.5, p.w, 1e-9);
        const std::size_t per = d.size();
        for (std::size_t q = 0; q < per; ++q)
            ASSERT_EQ(f.values[std::size_t(k) * per + q], d[q]) << "plane z = " << z;
        ++planes;
    }
    EXPECT_GE(planes, 8);
}

// C1 across the planes, also where they are unevenly spaced and where one is missing: along a
// column the slope just below a plane equals the slope just above it; the linear
// reconstruction's differs.
TEST(ContourField, IsSmoothAcrossUnevenAndMissingPlanes) {
    const test::AnalyticShape s = test::ellipsoid(vec3(0.0), vec3(12, 10, 9));
    std::vector<ContourPlane> planes;
    const double w0 = -9.0 + 0.6;
    double slopes[2] = {0, 0};
    for (double z : {w0, w0 + 2.0, w0 + 5.0, w0 + 6.5, w0 + 11.5, w0 + 13.0, w0 + 15.5}) {
        ContourPlane p;
        p.w = z + 20.0;  // the lattice starts at z = −20
        for (auto poly : s.section(z)) {
            for (vec2& q : poly) q += vec2(20.0);
            p.polygons.push_back(poly);
        }
        planes.push_back(p);
    }
    // A column near the rim, sampled 0.01 mm apart around the planes at w0 + 5 and w0 + 11.5
    // (after the gap where a plane is missing).
    ContourFieldGrid g;
    g.dims = ivec3(41, 41, 4001);
    g.spacing = vec3(1.0, 1.0, 0.01);
    for (int m = 0; m < 2; ++m) {
        const ContourInterpolation method =
            m == 0 ? ContourInterpolation::cubic : ContourInterpolation::linear;
        std::vector<float> out(std::size_t(g.dims.x) * g.dims.y * g.dims.z);
        fill_contour_field(planes, g, 8.0, 3.0, method, out.data());
        const std::size_t column = std::size_t(20) * g.dims.x + 29;  // x = 9, y = 0
        const auto at = [&](double w) {
            return double(out[std::size_t(std::lround(w / 0.01)) * g.dims.x * g.dims.y + column]);
        };
        double worst = 0;
        for (double plane : {w0 + 5.0 + 20.0, w0 + 11.5 + 20.0}) {
            const double below = (at(plane) - at(plane - 0.05)) / 0.05,
                         above = (at(plane + 0.05) - at(plane)) / 0.05;
            worst = std::max(worst, std::abs(above - below));
        }
        slopes[m] = worst;
    }
    EXPECT_LT(slopes[0], 0.02) << "cubic: the slope jumps across a plane";
    EXPECT_GT(slopes[1], 0.1) << "linear: expected its kink";
}

// A keyhole contour — an annulus drawn as one polygon that runs out along a cut and back — is
// the annulus: the cut's doubled edges part nothing.
TEST(ContourField, AKeyholeContourIsItsAnnulus) {
    const auto circle = [](double r, bool clockwise) {
        std::vector<vec2> p;
        for (int i = 0; i < 96; ++i) {
            const double t = 2 * M_PI * i / 96 * (clockwise ? -1 : 1);
            p.emplace_back(20 + r * std::cos(t), 20 + r * std::sin(t));
        }
        return p;
    };
    ContourPlane two, one;
    two.polygons = {circle(12, false), circle(5, true)};
    // Outer circle from angle 0 around, out along the cut to the inner circle, around it the other
    // way, and back along the cut.
    std::vector<vec2> keyhole = circle(12, false);
    keyhole.push_back(vec2(32, 20));
    const std::vector<vec2> inner = circle(5, true);
    keyhole.insert(keyhole.end(), inner.begin(), inner.end());
    keyhole.push_back(vec2(25, 20));
    one.polygons = {keyhole};
    const std::vector<float> a = plane_distance_image(two, 41, 41, 1.0, 1.0, 6.0),
                             b = plane_distance_image(one, 41, 41, 1.0, 1.0, 6.0);
    double worst = 0;
    for (std::size_t q = 0; q < a.size(); ++q)
        worst = std::max(worst, double(std::abs(a[q] - b[q])));
    EXPECT_LT(worst, 1e-5);
    EXPECT_NEAR(enclosed_area(two), M_PI * (144 - 25), 3.0);
}

// A ROI on one plane closes half the slice spacing to either side, rounded: its centre
// column reaches zero there, a column nearer its rim sooner.
TEST(ContourField, AContourOnOnePlaneBecomesARoundedSlab) {
    ContourPlane p;
    p.w = 10.0;
    for (int i = 0; i < 96; ++i) {
        const double t = 2 * M_PI * i / 96;
        p.polygons.resize(1);
        p.polygons[0].emplace_back(20 + 10 * std::cos(t), 20 + 10 * std::sin(t));
    }
    ContourFieldGrid g;
    g.dims = ivec3(41, 41, 2001);
    g.spacing = vec3(1.0, 1.0, 0.01);
    std::vector<float> out(std::size_t(g.dims.x) * g.dims.y * g.dims.z);
    fill_contour_field({p}, g, 6.0, 3.0, ContourInterpolation::cubic, out.data());
    const auto reach = [&](int x, int sign) {
        for (int k = 1000; k >= 0 && k <= 2000; k += sign)
            if (out[std::size_t(k) * 41 * 41 + 20 * 41 + x] <= 0) return std::abs(k - 1000) * 0.01;
        return 99.0;
    };
    EXPECT_NEAR(reach(20, 1), 1.5, 0.1);
    EXPECT_NEAR(reach(20, -1), 1.5, 0.1);
    EXPECT_LT(reach(28, 1), reach(20, 1) - 0.3);
    for (float v : out) ASSERT_TRUE(std::isfinite(v));
}

// A box's sections do not shrink toward its ends: it closes with flat lids half a gap beyond
// the end planes (the stacked slabs planning systems count), its walls straight up to them —
// not a dome that a rounded cap would put on every face of a water phantom's cube.
TEST(ContourField, ABoxEndsInFlatLidsHalfAGapOut) {
    std::vector<ContourPlane> planes;
    for (int k = 0; k < 6; ++k) {
        ContourPlane p;
        p.w = 4.5 + 3.0 * k;  // 4.5 … 19.5 mm
        p.polygons = {{vec2(5, 5), vec2(35, 5), vec2(35, 25), vec2(5, 25)}};
        planes.push_back(p);
    }
    ContourFieldGrid g;
    g.dims = ivec3(41, 31, 2401);
    g.spacing = vec3(1.0, 1.0, 0.01);
    std::vector<float> out(std::size_t(g.dims.x) * g.dims.y * g.dims.z);
    fill_contour_field(planes, g, 6.0, 3.0, ContourInterpolation::cubic, out.data());
    const auto at = [&](int i, int j, int k) {
        return out[(std::size_t(k) * g.dims.y + j) * g.dims.x + i];
    };
    double worst_lid = 0.0, worst_wall = 0.0;
    for (int j = 6; j <= 24; ++j)
        for (int i = 6; i <= 34; ++i) {
            // Where the column leaves the box above and below.
            int top = 1950, bottom = 450;
            while (top < g.dims.z - 1 && at(i, j, top + 1) > 0.0f) ++top;
            while (bottom > 0 && at(i, j, bottom - 1) > 0.0f) --bottom;
            worst_lid =
                std::max({worst_lid, std::abs(top * 0.01 - 21.0), std::abs(bottom * 0.01 - 3.0)});
            // Half a millimetre under the lid the field is the distance to the box's walls and
            // lid, as near them as the walls are to the end plane's contour.
            const double inside = std::min({i - 5.0, 35.0 - i, j - 5.0, 25.0 - j, 0.5});
            worst_wall = std::max(worst_wall, std::abs(at(i, j, 2050) - inside));
        }
    EXPECT_LT(worst_lid, 0.015);
    EXPECT_LT(worst_wall, 1e-4);
}

}  // namespace
}  // namespace isoink
