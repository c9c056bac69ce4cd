// Cross-hatching against the torus's closed-form curvatures: the e1 strokes are exactly the
// principal-direction strokes, and a second stroke along e2 appears where |k2| ≥ ratio·|k1|.
#include "strokes/centres.h"
#include "strokes/hatch.h"
#include "strokes/texture_table.h"
#include "surface/marching_cubes.h"
#include "volume/kernels.h"
#include "volume/macrocells.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>

#include <cmath>

namespace isoink {
namespace {

struct Measured {
    std::vector<vec3> centres;
    std::vector<Curvature> curvature;
};

Measured measure(const Volume& v, double d_min) {
    const Macrocells b(v);
    Measured m;
    m.centres = select_centres(triangle_centres(marching_cubes(v, b, 0.0)), d_min, 1);
    const FieldProbe probe(v, Kernel::bspline3);
    for (const vec3& p : m.centres) {
        const Derivatives d = probe.at_world(p);
        m.curvature.push_back(curvature_from_derivatives(d.gradient, d.hessian, 1e-9));
    }
    return m;
}

TEST(Hatch, CrossesWhereTheTorusSecondCurvatureIsComparable) {
    // Torus R = 18, r = 7: |k1| = 1/7, k2 = cos v / (R + r cos v) from 1/25 (outside) to −1/11.
    const double R = 18, r = 7, ratio = 0.45;
    const Volume v =
        make_phantom("torus", {{"size", 96}, {"extent_mm", 64}, {"major_mm", R}, {"minor_mm", r}});
    const Measured m = measure(v, 2.5);
    const StrokeStyle style;
    const Slabs single = curvature_slabs(m.centres, m.curvature, style);
    SlabStats st;
    const Slabs h = hatch_slabs(m.centres, m.curvature, style, ratio, &st);
    ASSERT_EQ(single.size(), m.centres.size());
    ASSERT_GT(h.size(), single.size());
    // The first strokes are the principal-direction strokes, bit for bit.
    for (std::size_t i = 0; i < single.size(); ++i) {
        ASSERT_EQ(h.centre[i], single.centre[i]);
        ASSERT_EQ(h.axis_l[i], single.axis_l[i]);
        ASSERT_EQ(h.half[i], single.half[i]);
    }
    // The second strokes: where the analytic |k2|/|k1| clears the ratio (a 0.03 band around
    // it is left to the measurement), along the tube's circle direction (the analytic e2).
    std::vector<int> crossed(m.centres.size(), 0);
    double worst_deg = 0;
    for (std::size_t i = single.size(); i < h.size(); ++i) {
        const vec3 p = h.centre[i];
        std::size_t c = 0;
        while (m.centres[c] != p) ++c;
        crossed[c] = 1;
        const double u = std::atan2(p.y, p.x);
        const vec3 around(-std::sin(u), std::cos(u), 0.0);
        worst_deg = std::max(
            worst_deg,
            glm::degrees(std::acos(std::min(1.0, std::abs(glm::dot(h.axis_l[i], around))))));
        EXPECT_NEAR(glm::dot(h.axis_l[i], h.axis_w[i]), 0.0, 1e-9);
    }
    EXPECT_LT(worst_deg, 1.0);
    int checked = 0;
    for (std::size_t c = 0; c < m.centres.size(); ++c) {
        const vec3 p = m.centres[c];
        const double rho = std::hypot(p.x, p.y) - R, cos_v = std::cos(std::atan2(p.z, rho));
        const double analytic = std::abs(cos_v / (R + r * cos_v)) * r;  // |k2| / |k1|
        if (std::abs(analytic - ratio) < 0.03) continue;
        ++checked;
        EXPECT_EQ(crossed[c], analytic > ratio ? 1 : 0)
            << "at " << p.x << ", " << p.y << ", " << p.z << ": |k2|/|k1| = " << analytic;
    }
    EXPECT_GT(checked, int(m.centres.size() * 8 / 10));
}

TEST(Hatch, EverySpherePointIsCrossedAtRightAngles) {
    // An umbilic everywhere: |k2| = |k1|, so every centre gets two strokes of equal length.
    const Volume v = make_phantom("sphere", {{"size", 64}, {"radius_mm", 20}});
    const Measured m = measure(v, 3.0);
    const Slabs h = hatch_slabs(m.centres, m.curvature, StrokeStyle{}, 0.9);
    ASSERT_EQ(h.size(), 2 * m.centres.size());
    const std::size_t n = m.centres.size();
    for (std::size_t i = 0; i < n; ++i) {
        EXPECT_NEAR(glm::dot(h.axis_l[i], h.axis_l[n + i]), 0.0, 1e-9);
        EXPECT_NEAR(h.half[i].x, h.half[n + i].x, 0.02 * h.half[i].x + 1e-9);
    }
}

TEST(Hatch, IsATextureOfTheTableThatNeedsCurvatureAndSlabs) {
    const TextureKind* k = find_texture_kind("hatch");
    ASSERT_NE(k, nullptr);
    EXPECT_TRUE(k->needs.mesh && k->needs.centres && k->needs.curvature && k->needs.slabs);
    EXPECT_NE(k->make_slabs, nullptr);
    const TextureParams defaults;
    EXPECT_EQ(defaults.hatch_ratio, 0.5);
}

}  // namespace
}  // namespace isoink
