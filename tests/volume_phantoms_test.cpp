// Phantoms hold the fields they claim, and the dose phantom behaves like a treatment plan.
#include "core/error.h"
#include "volume/phantoms.h"
#include "volume/voxel_view.h"

#include <gtest/gtest.h>

namespace isoink {
namespace {

TEST(Phantoms, AnalyticFieldsAtVoxels) {
    const Volume s = make_phantom("sphere", {{"size", 33}, {"extent_mm", 32}, {"radius_mm", 10}});
    EXPECT_EQ(s.dims(), ivec3(33));
    EXPECT_NEAR(glm::length(s.grid().index_to_world(vec3(16))), 0.0, 1e-12);  // centred
    EXPECT_NEAR(s.value(16, 16, 16), 10.0, 1e-6);
    EXPECT_NEAR(s.value(0, 16, 16), 10.0 - 16.0, 1e-5);
    const Volume t =
        make_phantom("torus", {{"size", 33}, {"extent_mm", 64}, {"major_mm", 18}, {"minor_mm", 6}});
    // Voxel 16 + 9 along x is at 18 mm: the centre of the tube.
    EXPECT_NEAR(t.value(16 + 9, 16, 16), 6.0, 1e-5);
    const Volume ml = make_phantom("marschner_lobb", {{"size", 41}});
    EXPECT_NEAR(ml.value(20, 20, 20), marschner_lobb(vec3(0)), 1e-6);
    EXPECT_THROW(make_phantom("cube"), InputError);
    EXPECT_THROW(make_phantom("sphere", {{"size", 1}}), InputError);
    EXPECT_THROW(make_phantom("sphere", {{"wobble", 1}}), InputError);
}

TEST(Phantoms, DoseCoversTheTargetAndFallsOffOutside) {
    const Volume dose = make_phantom("dose", {{"size", 81}});
    const Volume target = make_phantom("dose_target", {{"size", 81}});
    const VoxelView<float> d(dose), t(target);
    const mat3 w2i = glm::inverse(dose.grid().index_to_world_linear());
    auto at = [&](const VoxelView<float>& v, const vec3& p) {
        return v.value(w2i * (p - dose.grid().origin));
    };
    const vec3 centre(4, -6, 0);
    EXPECT_NEAR(at(d, centre), 60.0, 0.6);  // normalised to the prescription at the isocentre
    EXPECT_GT(at(t, centre), 0.0);
    // Every point of the target surface gets most of the prescription; far corners get little.
    double min_on_target = 1e9;
    for (int a = 0; a < 24; ++a)
        for (int b = 1; b < 12; ++b) {
            const double th = M_PI * b / 12, ph = 2 * M_PI * a / 24;
            const vec3 p = centre + vec3(30 * std::sin(th) * std::cos(ph),
                                         22 * std::sin(th) * std::sin(ph), 26 * std::cos(th));
            min_on_target = std::min(min_on_target, at(d, p));
        }
    EXPECT_GT(min_on_target, 0.8 * 60.0);
    EXPECT_LT(at(d, vec3(75, 75, 75)), 0.05 * 60.0);
}

}  // namespace
}  // namespace isoink
