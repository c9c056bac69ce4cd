// `isoink structure`: the list of a structure set's ROIs, and a ROI's field written as NRRD and
// NIfTI that read back as the same samples in the same patient frame.
#include "dicom/dicom_rt.h"
#include "dicom_writer.h"
#include "test_util.h"
#include "volume/load_volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace isoink {
namespace {

namespace fs = std::filesystem;

// A sphere of radius 9 mm about (10, −20, 3), contoured every 3 mm, and a box beside it.
std::string structure_set(const std::string& dir) {
    const std::string path = dir + "/RS.dcm";
    test::TestRoi sphere{"Sphere",
                         "PTV",
                         {230, 30, 30},
                         true,
                         test::circle_stack(vec3(10, -20, 3), 9.0, -5.5, 3.0, 6, 128)};
    test::TestRoi box{"Box", "ORGAN", {30, 200, 40}, true, {}};
    for (int k = 0; k < 4; ++k) {
        const double z = 20.0 + 2.0 * k;
        box.contours.push_back(
            {vec3(-10, -10, z), vec3(10, -10, z), vec3(10, 10, z), vec3(-10, 10, z)});
    }
    test::write_structure_set(path, {sphere, box});
    return path;
}

TEST(StructureCommand, ListsTheRoisWithColoursPlanesAndVolumes) {
    const std::string dir = test::scratch_dir("structure_list");
    const auto r = test::run_isoink("structure " + structure_set(dir) + " --list");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("2 ROIs"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Sphere"), std::string::npos);
    EXPECT_NE(r.out.find("230,30,30"), std::string::npos) << r.out;
    // The box: 4 planes 2 mm apart, 20 × 20 mm: stacked slabs of 2 mm, 3.2 cm³.
    EXPECT_NE(r.out.find("ORGAN      30,200,40          4        4       0         3.20"),
              std::string::npos)
        << r.out;
    EXPECT_EQ(r.out.find("traced on pixel edges"), std::string::npos) << r.out;
}

// A disc of radius 12 mm traced on 1.8 mm pixels on 3 planes: its contours are counted as
// traced on pixels, and the list says what that means.
TEST(StructureCommand, CountsContoursTracedOnPixels) {
    const std::string dir = test::scratch_dir("structure_traced");
    test::TestRoi disc{"Disc", "ORGAN", {20, 90, 200}, true, {}};
    for (int k = 0; k < 3; ++k) {
        // Up the right side of the pixels whose centres lie inside, down the left.
        std::vector<vec3> c;
        const double s = 1.8, z = 3.0 * k;
        struct Row {
            int j, lo, hi;  // pixels lo … hi of row j
        };
        std::vector<Row> rows;
        for (int j = -8; j < 8; ++j) {
            const double y = (j + 0.5) * s, half = std::sqrt(std::max(0.0, 144.0 - y * y));
            const int lo = int(std::ceil(-half / s - 0.5)), hi = int(std::floor(half / s - 0.5));
            if (lo <= hi) rows.push_back({j, lo, hi});
        }
        for (const Row& w : rows) {
            c.emplace_back((w.hi + 1) * s, w.j * s, z);
            c.emplace_back((w.hi + 1) * s, (w.j + 1) * s, z);
        }
        for (auto w = rows.rbegin(); w != rows.rend(); ++w) {
            c.emplace_back(w->lo * s, (w->j + 1) * s, z);
            c.emplace_back(w->lo * s, w->j * s, z);
        }
        disc.contours.push_back(c);
    }
    test::write_structure_set(dir + "/RS.dcm", {disc});
    const auto r = test::run_isoink("structure " + dir + "/RS.dcm --list");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("ORGAN      20,90,200          3        3       3"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("traced on pixel edges"), std::string::npos) << r.out;
}

TEST(StructureCommand, WritesTheFieldAsNrrdAndNiftiInThePatientFrame) {
    const std::string dir = test::scratch_dir("structure_field");
    const std::string rs = structure_set(dir);
    const StructureSet set = read_structure_set(rs);
    Grid base;
    base.spacing = vec3(0.5);
    const Volume truth = structure_field(set.find("Sphere"), base, 1, rs);
    for (const char* ext : {".nrrd", ".nii", ".nii.gz"}) {
        const std::string out = dir + "/sphere" + ext;
        const auto r = test::run_isoink("structure " + rs + " --roi sphere --spacing-mm 0.5 -o " +
                                        out + " -q");
        ASSERT_EQ(r.exit_code, 0) << ext << ": " << r.err;
        const Volume v = load_volume(out);
        ASSERT_EQ(v.dims(), truth.dims()) << ext;
        EXPECT_LT(glm::length(v.grid().origin - truth.grid().origin), 1e-4) << ext;
        EXPECT_LT(glm::length(v.grid().spacing - truth.grid().spacing), 1e-6) << ext;
        double worst = 0;
        for (int k = 0; k < v.dims().z; ++k)
            for (int j = 0; j < v.dims().y; ++j)
                for (int i = 0; i < v.dims().x; ++i)
                    worst = std::max(worst, std::abs(v.value(i, j, k) - truth.value(i, j, k)));
        EXPECT_EQ(worst, 0.0) << ext;
        // On the contour plane z = 3.5, 8 mm from the axis: inside by r − 8 (r = √(81 − 0.25));
        // 12 mm to its left: outside.
        const vec3 c = v.grid().world_to_index(vec3(18, -20, 3.5));
        EXPECT_NEAR(v.value(int(std::lround(c.x)), int(std::lround(c.y)), int(std::lround(c.z))),
                    std::sqrt(81.0 - 0.25) - 8.0, 0.01)
            << ext;
        const vec3 l = v.grid().world_to_index(vec3(-2, -20, 3.5));
        EXPECT_LT(v.value(int(std::lround(l.x)), int(std::lround(l.y)), int(std::lround(l.z))),
                  0.0);
    }
}

TEST(StructureCommand, BadRequestsNameWhatIsWrongAndWriteNothing) {
    const std::string dir = test::scratch_dir("structure_bad");
    const std::string rs = structure_set(dir);
    auto r = test::run_isoink("structure " + rs + " --roi kidney -o " + dir + "/k.nrrd");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("no ROI named 'kidney'; the structure set has: Sphere, Box"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir + "/k.nrrd"));
    r = test::run_isoink("structure " + rs + " --roi Box -o " + dir + "/k.png");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("expected .nrrd, .nii or .nii.gz"), std::string::npos) << r.err;
    r = test::run_isoink("structure " + rs + " -o " + dir + "/k.nrrd");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("-o needs --roi"), std::string::npos) << r.err;
    r = test::run_isoink("structure " + dir + "/missing.dcm --list");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("missing.dcm"), std::string::npos) << r.err;
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename(), "RS.dcm") << "left behind: " << e.path();
}

}  // namespace
}  // namespace isoink
