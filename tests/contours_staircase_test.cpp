// Contours traced on pixel edges (contours/pixel_staircase.h) against the ellipse they were
// traced from: the boundary of the pixels whose centres lie inside it, as a planning system
// exports it — bare, or with its outer corners cut a third of a pixel (the shared MCsquare
// prostate's every ROI). Smoothed, the contour lies near the ellipse and runs along it; as
// traced, its edges are 45° or 90° off the ellipse's tangent and up to half a pixel away.
#include "contours/pixel_staircase.h"
#include "dicom/dicom_rt.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace isoink {
namespace {

struct Ellipse {
    vec2 c;
    double a, b;
    bool inside(const vec2& p) const {
        const vec2 q = (p - c) / vec2(a, b);
        return glm::dot(q, q) < 1.0;
    }
};

// The boundary of the pixels (size s) whose centres lie inside a convex shape: up its right
// side, down its left, counter-clockwise; every corner a vertex.
std::vector<vec2> traced(const Ellipse& e, double s) {
    std::vector<std::pair<int, int>> rows;  // per row j from j0: first and last pixel inside
    int j0 = 0;
    for (int j = -64; j < 64; ++j) {
        int lo = 1 << 20, hi = -(1 << 20);
        for (int i = -64; i < 64; ++i)
            if (e.inside(vec2((i + 0.5) * s, (j + 0.5) * s))) {
                lo = std::min(lo, i);
                hi = std::max(hi, i);
            }
        if (lo > hi) continue;
        if (rows.empty()) j0 = j;
        rows.emplace_back(lo, hi);
    }
    std::vector<vec2> p;
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const double x = (rows[r].second + 1) * s, y = (j0 + int(r)) * s;
        p.emplace_back(x, y);
        p.emplace_back(x, y + s);
    }
    for (std::size_t r = rows.size(); r-- > 0;) {
        const double x = rows[r].first * s, y = (j0 + int(r)) * s;
        p.emplace_back(x, y + s);
        p.emplace_back(x, y);
    }
    // Without repeated points and straight-through vertices.
    std::vector<vec2> q;
    for (const vec2& v : p)
        if (q.empty() || glm::length(v - q.back()) > 1e-9) q.push_back(v);
    if (glm::length(q.front() - q.back()) < 1e-9) q.pop_back();
    std::vector<vec2> out;
    for (std::size_t i = 0; i < q.size(); ++i) {
        const vec2 a = q[i] - q[(i + q.size() - 1) % q.size()], b = q[(i + 1) % q.size()] - q[i];
        if (std::abs(a.x * b.y - a.y * b.x) > 1e-9) out.push_back(q[i]);
    }
    return out;
}

// Outer (left-turning) corners cut a third of a pixel along both edges.
std::vector<vec2> chamfered(const std::vector<vec2>& q, double s) {
    std::vector<vec2> out;
    for (std::size_t i = 0; i < q.size(); ++i) {
        const vec2 prev = q[(i + q.size() - 1) % q.size()], next = q[(i + 1) % q.size()];
        const vec2 a = q[i] - prev, b = next - q[i];
        if (a.x * b.y - a.y * b.x > 0.0) {
            out.push_back(q[i] - glm::normalize(a) * (s / 3));
            out.push_back(q[i] + glm::normalize(b) * (s / 3));
        } else {
            out.push_back(q[i]);
        }
    }
    return out;
}

struct Fit {
    double distance_max = 0.0;  // mm from the ellipse
    double distance_p95 = 0.0, distance_mean = 0.0;
    double angle_p95 = 0.0;  // degrees between an edge and the ellipse's tangent
};

// Measured at points every 0.05 mm along the polygon against a dense sampling of the ellipse.
Fit fit(const std::vector<vec2>& poly, const Ellipse& e) {
    std::vector<vec2> curve;
    for (int k = 0; k < 20000; ++k) {
        const double t = 2 * M_PI * k / 20000;
        curve.push_back(e.c + vec2(e.a * std::cos(t), e.b * std::sin(t)));
    }
    Fit f;
    std::vector<double> angles, dists;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const vec2 p0 = poly[i], p1 = poly[(i + 1) % poly.size()];
        const int steps = std::max(1, int(glm::length(p1 - p0) / 0.05));
        for (int s = 0; s < steps; ++s) {
            const vec2 p = glm::mix(p0, p1, (s + 0.5) / steps);
            std::size_t best = 0;
            double d2 = 1e300;
            for (std::size_t k = 0; k < curve.size(); ++k) {
                const double dk = glm::dot(curve[k] - p, curve[k] - p);
                if (dk < d2) {
                    d2 = dk;
                    best = k;
                }
            }
            f.distance_max = std::max(f.distance_max, std::sqrt(d2));
            dists.push_back(std::sqrt(d2));
            const vec2 tangent = glm::normalize(curve[(best + 1) % curve.size()] -
                                                curve[(best + curve.size() - 1) % curve.size()]);
            const double c = std::abs(glm::dot(tangent, glm::normalize(p1 - p0)));
            angles.push_back(glm::degrees(std::acos(std::min(1.0, c))));
        }
    }
    std::sort(angles.begin(), angles.end());
    f.angle_p95 = angles[std::size_t(0.95 * double(angles.size() - 1))];
    std::sort(dists.begin(), dists.end());
    f.distance_p95 = dists[std::size_t(0.95 * double(dists.size() - 1))];
    for (double d : dists) f.distance_mean += d / double(dists.size());
    return f;
}

TEST(PixelStaircase, SmoothedContoursFollowTheEllipseTheyWereTracedFrom) {
    const double s = 1.8;  // the shared prostate CT's pixel
    for (const Ellipse e :
         {Ellipse{vec2(0.31, 0.67), 20.0, 13.0}, Ellipse{vec2(-0.4, 0.2), 9.0, 6.5}}) {
        for (bool cut : {false, true}) {
            const std::vector<vec2> raw = cut ? chamfered(traced(e, s), s) : traced(e, s);
            ASSERT_TRUE(is_pixel_staircase(raw)) << e.a << (cut ? " chamfered" : " bare");
            const Fit before = fit(raw, e), after = fit(smoothed_staircase(raw), e);
            std::printf(
                "ellipse %g×%g %s: distance mean %.3f → %.3f, p95 %.3f → %.3f, max %.3f → %.3f mm, "
                "angle p95 "
                "%.1f° → %.1f°\n",
                e.a, e.b, cut ? "chamfered" : "bare", before.distance_mean, after.distance_mean,
                before.distance_p95, after.distance_p95, before.distance_max, after.distance_max,
                before.angle_p95, after.angle_p95);
            // As traced, the edges cross the ellipse's tangent at 45° and 90°; smoothed they
            // run along it, nearer on average, and no farther than the tracing strays (a pixel
            // centre inside decides a whole pixel, so neither can be nearer than that allows).
            // Measured: angle p95 68–77° → 7.5–16.4°, mean 0.41–0.48 → 0.19–0.31 mm, max
            // 1.03–1.22 → 0.62–0.80 mm.
            EXPECT_GT(before.angle_p95, 60.0);
            EXPECT_LT(after.angle_p95, 20.0);
            EXPECT_LT(after.distance_mean, 0.75 * before.distance_mean);
            EXPECT_LT(after.distance_max, 0.5 * s);
        }
    }
}

// Every contour of the shared MCsquare prostate is traced on its CT's pixels (1.8 mm, cut
// corners); smoothed, each stays within a pixel of its tracing (measured: at most 1.76 mm, on a
// femoral head's right-angled corner) and keeps its area.
TEST(PixelStaircase, TheSharedProstatesContoursStayWithinAPixel) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const StructureSet set = read_structure_set(data + "/rt_mcsquare_prostate/RTstructs.dcm");
    const auto segment = [](const vec2& p, const vec2& a, const vec2& b) {
        const vec2 ab = b - a;
        const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
        return glm::length(p - (a + t * ab));
    };
    const auto distance = [&](const vec2& p, const std::vector<vec2>& q) {
        double d = 1e300;
        for (std::size_t i = 0; i < q.size(); ++i)
            d = std::min(d, segment(p, q[i], q[(i + 1) % q.size()]));
        return d;
    };
    const auto area = [](const std::vector<vec2>& q) {
        double a = 0.0;
        for (std::size_t i = 0, j = q.size() - 1; i < q.size(); j = i++)
            a += q[j].x * q[i].y - q[i].x * q[j].y;
        return 0.5 * std::abs(a);
    };
    std::size_t traced = 0, contours = 0;
    double worst = 0.0, worst_area = 0.0;
    for (const Roi& roi : set.rois)
        for (const Contour& c : roi.contours) {
            std::vector<vec2> poly;
            for (const vec3& p : c.points) poly.emplace_back(p.x, p.y);
            ++contours;
            if (!is_pixel_staircase(poly)) continue;
            ++traced;
            const std::vector<vec2> smooth = smoothed_staircase(poly);
            for (const vec2& p : smooth) worst = std::max(worst, distance(p, poly));
            for (const vec2& p : poly) worst = std::max(worst, distance(p, smooth));
            worst_area = std::max(worst_area, std::abs(area(smooth) / area(poly) - 1.0));
        }
    EXPECT_GE(traced, contours - 1);  // one femoral head's smallest section is not
    EXPECT_LT(worst, 1.8);
    EXPECT_LT(worst_area, 0.01);
    std::printf("%zu of %zu contours traced; smoothed within %.2f mm, area within %.2f %%\n",
                traced, contours, worst, 100.0 * worst_area);
}

TEST(PixelStaircase, LeavesWhatIsNotAStaircaseAsDrawn) {
    // A rectangle, a smooth circle, a keyhole ring traced on pixels (it touches itself).
    const std::vector<vec2> rect{{0, 0}, {100, 0}, {100, 40}, {0, 40}};
    EXPECT_FALSE(is_pixel_staircase(rect));
    std::vector<vec2> circle;
    for (int i = 0; i < 96; ++i)
        circle.emplace_back(20 * std::cos(2 * M_PI * i / 96), 20 * std::sin(2 * M_PI * i / 96));
    EXPECT_FALSE(is_pixel_staircase(circle));
    std::vector<vec2> keyhole = traced(Ellipse{vec2(0.0), 20.0, 13.0}, 1.8);
    const std::vector<vec2> hole = traced(Ellipse{vec2(0.0), 8.0, 5.0}, 1.8);
    keyhole.push_back(keyhole.front());
    keyhole.insert(keyhole.end(), hole.rbegin(), hole.rend());
    keyhole.push_back(hole.back());
    EXPECT_FALSE(is_pixel_staircase(keyhole));
    ContourPlane plane;
    plane.polygons = {rect, circle};
    EXPECT_EQ(smooth_pixel_staircases(plane), 0);
    EXPECT_EQ(plane.polygons[0], rect);
}

}  // namespace
}  // namespace isoink
