// Real volumes from the shared data folder ($ISOINK_DATA): each loads with the dims, type,
// spacing and range its README states, lands in the right place in the world, and renders
// through the quick-look scene with no NaN and a visible surface.
#include "core/error.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene.h"
#include "test_util.h"
#include "volume/load_volume.h"
#include "volume/volume_stats.h"

#include <gtest/gtest.h>

#include <cstring>

namespace isoink {
namespace {

struct Expected {
    const char* file;
    ivec3 dims;
    SampleType type;
    vec3 spacing;
    double lo, hi;  // stored range from the README table
    std::vector<double> isovalues;
};

const Expected datasets[] = {
    {"nucleon/nucleon.nhdr", {41, 41, 41}, SampleType::uint8, {1, 1, 1}, 0, 249, {100}},
    {"neghip_slc/neghip.nrrd", {66, 66, 66}, SampleType::uint8, {1, 1, 1}, 0, 255, {64, 128}},
    {"ironprot/ironProt.nrrd", {68, 68, 68}, SampleType::uint8, {1, 1, 1}, 0, 255, {64}},
    {"hydrogen_orbital/hydrogen.nrrd", {64, 64, 64}, SampleType::float32, {1, 1, 1}, 0, 1, {0.1}},
    {"head_mr_volume/HeadMRVolume.nhdr", {48, 62, 42}, SampleType::uint8, {4, 4, 4}, 0, 255, {20}},
    {"heart_ct_tiny/heart.nrrd", {32, 32, 12}, SampleType::float32, {1, 1, 4}, 0, 255, {150}},
    {"headsq/headsq.nhdr", {64, 64, 93}, SampleType::int16, {3.2, 3.2, 1.5}, 0, 3926, {500, 1150}},
    {"carotid_flow/carotid.nrrd", {76, 49, 45}, SampleType::float32, {1, 1, 1}, 0, 580, {190}},
    {"nibabel_anatomical/anatomical.nrrd",
     {33, 41, 25},
     SampleType::int16,
     {2, 2, 2},
     -610,
     30393,
     {3000}},
    {"walnut_ct/walnut.nhdr",
     {128, 96, 114},
     SampleType::uint16,
     {0.015625, 0.015625, 0.015625},
     0,
     22526,
     {3000, 7500}},
    {"lidc2_ct/lidc2.nhdr",
     {256, 256, 133},
     SampleType::uint8,
     {1.40625, 1.40625, 2.5},
     0,
     255,
     {100}},
};

TEST(RealData, VolumesLoadAsTheirReadmeStates) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    for (const Expected& e : datasets) {
        SCOPED_TRACE(e.file);
        const Volume v = load_volume(data + "/" + e.file);
        EXPECT_EQ(v.dims(), e.dims);
        EXPECT_EQ(v.type(), e.type);
        for (int a = 0; a < 3; ++a)
            EXPECT_NEAR(v.grid().spacing[a], e.spacing[a], 1e-4 * e.spacing[a]);
        const VolumeStats st = compute_stats(v);
        // The README rounds ranges; the stored extremes agree to its precision.
        EXPECT_NEAR(st.min, e.lo, 1e-3 * (e.hi - e.lo) + 0.5);
        EXPECT_NEAR(st.max, e.hi, 1e-3 * (e.hi - e.lo) + 0.5);
    }
}

TEST(RealData, RotatedGridOfHeadsqIsThirtyDegreesAboutZ) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const Volume v = load_volume(data + "/headsq/headsq.nhdr");
    const vec3 i_axis = v.grid().direction[0];
    EXPECT_NEAR(glm::degrees(std::atan2(i_axis.y, i_axis.x)), 30.0, 0.01);
    EXPECT_NEAR(i_axis.z, 0.0, 1e-12);
    // Voxel (10, 20, 30) sits at 10·(2.7712, 1.6, 0) + 20·(−1.6, 2.7712, 0) + 30·(0, 0, 1.5).
    const vec3 w = v.grid().index_to_world(vec3(10, 20, 30));
    EXPECT_NEAR(w.x, 27.712 - 32.0, 1e-9);
    EXPECT_NEAR(w.y, 16.0 + 55.424, 1e-9);
    EXPECT_NEAR(w.z, 45.0, 1e-9);
}

TEST(RealData, NiftiAndItsNrrdCopyAgreeSampleForSampleAndInTheWorld) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const Volume nii = load_volume(data + "/nibabel_anatomical/anatomical.nii");
    const Volume nrrd = load_volume(data + "/nibabel_anatomical/anatomical.nrrd");  // big-endian
    ASSERT_EQ(nii.dims(), nrrd.dims());
    ASSERT_EQ(nii.type(), nrrd.type());
    EXPECT_EQ(std::memcmp(nii.data(), nrrd.data(), nii.byte_count()), 0);
    for (const vec3 p : {vec3(0), vec3(32, 40, 24), vec3(5, 17, 9)})
        EXPECT_NEAR(glm::length(nii.grid().index_to_world(p) - nrrd.grid().index_to_world(p)), 0.0,
                    1e-4);
    EXPECT_LT(nrrd.grid().direction[1].y, 0.0);  // the flipped y axis
}

TEST(RealData, MetaImageHeaderNamesItsMissingDataFile) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    // The .mhd names HeadMRVolume.raw, which is shipped only gzipped.
    try {
        load_volume(data + "/head_mr_volume/HeadMRVolume.mhd");
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("HeadMRVolume.raw: no such file"), std::string::npos)
            << e.what();
    }
}

TEST(RealData, EachRendersThroughTheQuickLook) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    for (const Expected& e : datasets) {
        SCOPED_TRACE(e.file);
        json surfaces = json::array();
        for (std::size_t i = 0; i < e.isovalues.size(); ++i)
            surfaces.push_back({{"volume", "v"},
                                {"isovalue", e.isovalues[i]},
                                {"opacity", i + 1 == e.isovalues.size() ? 1.0 : 0.35}});
        const json doc = {
            {"volumes", {{"v", {{"file", data + "/" + e.file}}}}},
            {"surfaces", surfaces},
            {"image",
             {{"width", 64}, {"height", 64}, {"samples", 1}, {"background", {0, 0, 0, 0}}}}};
        Report report;
        const Film film = render_scene(parse_scene(doc, "quick look", ""), report);
        EXPECT_TRUE(test::film_is_finite(film));
        double coverage = 0.0;
        for (const fvec4& p : film.rgba_data()) coverage += p.a;
        coverage /= film.rgba_data().size();
        EXPECT_GT(coverage, 0.05) << "the surface fills part of the frame";
    }
}

TEST(RealData, QuickLookFlagsRenderCtSkinAndBoneOnTheRotatedGrid) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const std::string dir = test::scratch_dir("quick");
    const auto r = test::run_isoink("render --volume " + data +
                                    "/headsq/headsq.nhdr --iso 500 --iso 1150 "
                                    "--set image.width=96 --set image.height=96 -o " +
                                    dir + "/h.exr --report " + dir + "/h.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json report = read_scene_json(dir + "/h.json");
    bool found = false;
    for (const auto& s : report["stages"])
        if (s["name"] == "raycast") {
            found = true;
            EXPECT_GT(s["hits"].get<double>(), 96.0 * 96 * 4 * 0.2);  // skin and bone both hit
        }
    EXPECT_TRUE(found);
    EXPECT_EQ(report["settings"]["surfaces"][0]["isovalue"], 500.0);  // the skin, transparent
    EXPECT_EQ(report["settings"]["surfaces"][0]["opacity"], 0.35);
    EXPECT_EQ(report["settings"]["surfaces"][1]["opacity"], 1.0);
}

}  // namespace
}  // namespace isoink
