// The error metrics every study, report and test uses, on hand-made inputs with known answers.
#include "core/error.h"
#include "metrics/curvature_error.h"
#include "metrics/image_error.h"
#include "metrics/line_agreement.h"

#include <gtest/gtest.h>

#include <cmath>

namespace isoink {
namespace {

TEST(Metrics, ImageErrorIsTheRmsAndMaxOverRgbChannels) {
    Film a(4, 2), b(4, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) a.rgba(x, y) = b.rgba(x, y) = fvec4(0.5f, 0.5f, 0.5f, 1.0f);
    a.rgba(1, 1) = fvec4(0.5f, 0.75f, 0.5f, 0.0f);  // alpha differs too: not compared
    a.rgba(3, 0) = fvec4(0.375f, 0.5f, 0.5f, 1.0f);
    const ImageError e = image_error(a, b, 0.2);
    // 24 channel values, two differ by 0.25 and 0.125.
    EXPECT_NEAR(e.rmse, std::sqrt((0.25 * 0.25 + 0.125 * 0.125) / 24.0), 1e-12);
    EXPECT_DOUBLE_EQ(e.max, 0.25);
    EXPECT_EQ(e.pixels_over, 1u);
    EXPECT_EQ(image_error(a, a).rmse, 0.0);
    EXPECT_THROW(image_error(a, Film(2, 4)), InputError);
}

Curvature valid(double k1, double k2, vec3 e1) {
    Curvature c;
    c.k1 = k1;
    c.k2 = k2;
    c.e1 = e1;
    c.valid = true;
    return c;
}

TEST(Metrics, CurvatureErrorIsRelativeSignFreeAndSkipsUmbilicsAndInvalidPoints) {
    const std::vector<Curvature> ref = {valid(0.2, 0.1, vec3(1, 0, 0)),
                                        valid(0.5, 0.0, vec3(0, 1, 0)),
                                        valid(0.3, 0.3, vec3(1, 0, 0)), Curvature{}};
    std::vector<Curvature> got = {valid(0.22, 0.1, vec3(-1, 0, 0)),   // 10 % in k1, e1 flipped
                                  valid(0.5, 0.0005, vec3(1, 0, 0)),  // 90°; k2 vs the 1e-3 floor
                                  valid(0.9, 0.0, vec3(0, 0, 1)), valid(1, 1, vec3(1, 0, 0))};
    got[2].umbilic = true;  // skipped, as is the invalid reference point
    const CurvatureError e = curvature_error(got, ref);
    EXPECT_EQ(e.compared, 2u);
    EXPECT_NEAR(e.k1, (0.1 + 0.0) / 2, 1e-12);
    EXPECT_NEAR(e.k2, (0.0 + 0.5) / 2, 1e-12);
    EXPECT_NEAR(e.e1_deg, (0.0 + 90.0) / 2, 1e-9);
    EXPECT_THROW(curvature_error(std::vector<Curvature>(2), ref), InputError);
    // Per-surface lists pool their points.
    const CurvatureError pooled = curvature_error(std::vector<std::vector<Curvature>>{got, got},
                                                  std::vector<std::vector<Curvature>>{ref, ref});
    EXPECT_EQ(pooled.compared, 4u);
    EXPECT_NEAR(pooled.e1_deg, 45.0, 1e-9);
}

TEST(Metrics, LineAgreementMatchesVerticesByPositionOnce) {
    Polyline ref, found;
    ref.points = {vec3(0, 0, 0), vec3(1, 0, 0), vec3(2, 0, 0), vec3(3, 0, 0)};
    ref.visible = {true, true, false, false};
    // Two reference vertices found (one 1e-7 mm off, within the match), one twice, one
    // mislabelled, and one vertex that is not in the reference.
    found.points = {vec3(1e-7, 0, 0), vec3(1, 0, 0), vec3(1, 0, 0), vec3(5, 0, 0)};
    found.visible = {true, false, false, true};
    const LineAgreement a = compare_lines(std::vector<Polyline>{found}, std::vector<Polyline>{ref});
    EXPECT_EQ(a.reference, 4u);
    EXPECT_EQ(a.found, 3u);
    EXPECT_EQ(a.matched, 2u);
    EXPECT_EQ(a.mislabelled, 1u);
    EXPECT_DOUBLE_EQ(a.recall(), 0.5);
    EXPECT_DOUBLE_EQ(a.precision(), 2.0 / 3.0);
    EXPECT_DOUBLE_EQ(a.mislabelled_share(), 0.5);
    // 1e-5 mm apart is another vertex.
    found.points[0] = vec3(1e-5, 0, 0);
    EXPECT_EQ(compare_lines(std::vector<Polyline>{found}, std::vector<Polyline>{ref}).matched, 1u);
    // Segments give both endpoints; nothing against nothing is full agreement.
    LineSegment s;
    s.a = vec3(0, 0, 0);
    s.b = vec3(1, 0, 0);
    const LineAgreement sa =
        compare_lines(std::vector<LineSegment>{s}, std::vector<LineSegment>{s});
    EXPECT_EQ(sa.reference, 2u);
    EXPECT_EQ(sa.recall(), 1.0);
    const LineAgreement none =
        compare_lines(std::vector<LineSegment>{}, std::vector<LineSegment>{});
    EXPECT_EQ(none.recall(), 1.0);
    EXPECT_EQ(none.precision(), 1.0);
}

}  // namespace
}  // namespace isoink
