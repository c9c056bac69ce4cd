// DICOM RT input on the three real plans of the shared data folder: identical dose whatever the
// transfer syntax, dose at the PTV in the range the plan was made for, structure fields whose
// slices have the polygons' areas and whose surface passes through the contour points, and the
// errors bad input gives.
#include "dicom/dicom_rt.h"

#include "contours/pixel_staircase.h"
#include "core/error.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene.h"
#include "test_util.h"
#include "volume/load_volume.h"
#include "volume/voxel_view.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

namespace isoink {
namespace {

double sample(const Volume& v, const vec3& p_world) {
    return VoxelView<float>(v).value(v.grid().world_to_index(p_world));
}

struct Range {
    double lo = 1e300, hi = -1e300, mean = 0;
    int n = 0;
};

Range dose_at_contours(const Volume& dose, const Roi& roi) {
    Range r;
    for (const Contour& c : roi.contours)
        for (const vec3& p : c.points) {
            const double d = sample(dose, p);
            r.lo = std::min(r.lo, d);
            r.hi = std::max(r.hi, d);
            r.mean += d;
            ++r.n;
        }
    r.mean /= std::max(1, r.n);
    return r;
}

std::string mcsquare(const std::string& data) { return data + "/rt_mcsquare_prostate/"; }

TEST(DicomRt, DoseIsIdenticalInEveryTransferSyntax) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    DoseInfo info;
    const Volume ref = read_rt_dose(mcsquare(data) + "Dose.dcm", &info);
    EXPECT_EQ(ref.dims(), ivec3(137, 100, 51));
    EXPECT_EQ(info.units, "GY");
    EXPECT_EQ(info.type, "PHYSICAL");
    EXPECT_NEAR(info.scaling, 0.0012773415, 1e-12);
    EXPECT_NEAR(ref.grid().origin.x, -224.528, 1e-9);
    EXPECT_NEAR(ref.grid().spacing.z, 3.0, 1e-9);
    for (const char* v : {"Dose_deflated.dcm", "Dose_explicit_big_endian.dcm",
                          "Dose_explicit_little_endian.dcm", "Dose_rle.dcm"}) {
        SCOPED_TRACE(v);
        DoseInfo i;
        const Volume d = read_rt_dose(mcsquare(data) + "variants/" + v, &i);
        ASSERT_EQ(d.dims(), ref.dims());
        EXPECT_EQ(std::memcmp(d.data(), ref.data(), ref.byte_count()), 0);
        EXPECT_EQ(glm::length(d.grid().origin - ref.grid().origin), 0.0);
        EXPECT_EQ(d.grid().spacing, ref.grid().spacing);
        EXPECT_NE(i.transfer_syntax, info.transfer_syntax);
    }
}

TEST(DicomRt, DoseAtEachPlansTargetIsWhatThePlanAimedFor) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    // Proton prostate, 76 Gy prescribed: the SOURCE check found 67.2 … 83.0 Gy (mean 76.8) at the
    // PTV contour points with nearest-voxel sampling.
    const Volume dose = read_rt_dose(mcsquare(data) + "Dose.dcm");
    const Range a =
        dose_at_contours(dose, read_structure_set(mcsquare(data) + "RTstructs.dcm").find("PTV"));
    EXPECT_GT(a.lo, 0.85 * 76);
    EXPECT_NEAR(a.mean, 76.0, 0.05 * 76);
    EXPECT_EQ(read_prescription_gy(mcsquare(data) + "Plan.dcm").value_or(0), 76.0);
    // Photon prostate (dose as SlicerRT's NRRD), 46 Gy: 44.4 … 46.3 Gy at the PTV.
    const std::string ecl = data + "/rt_slicerrt_eclipse_prostate/";
    const Volume d2 = load_volume(ecl + "EclipseProstate_Dose.nrrd");
    const Range b = dose_at_contours(
        d2, read_structure_set(ecl + "RS.1.2.246.352.71.4.2088656855.2404649.20110920153449.dcm")
                .find("PTV"));
    EXPECT_GT(b.lo, 0.9 * 46);
    EXPECT_NEAR(b.mean, 46.0, 0.03 * 46);
    // Proton water phantom, 2 Gy (EFFECTIVE): 1.54 … 2.09 Gy on the slope PTV.
    const std::string aptg = data + "/rt_aptg_proton_waterphantom/";
    DoseInfo info;
    const Volume d3 =
        read_rt_dose(aptg + "RD1.2.752.243.1.1.20250523160113556.3000.73252.dcm", &info);
    EXPECT_EQ(info.type, "EFFECTIVE");
    const Range c = dose_at_contours(
        d3, read_structure_set(aptg + "RS1.2.752.243.1.1.20250522124652761.2000.43711.dcm")
                .find("Slope101004"));
    EXPECT_NEAR(c.mean, 2.0, 0.05 * 2);
    EXPECT_GT(c.lo, 0.7 * 2);
}

TEST(DicomRt, InfoPrintsTheStoredRangeTimesTheScaling) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const auto r = test::run_isoink("info " + mcsquare(data) + "Dose.dcm");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // 65535 × 0.0012773415 = 83.7106 Gy.
    EXPECT_NE(r.out.find("range      0 .. 83.7106 Gy (stored 0 .. 65535 × scaling)"),
              std::string::npos)
        << r.out;
    const auto s = test::run_isoink("info " + mcsquare(data) + "RTstructs.dcm");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    EXPECT_NE(s.out.find("PTV"), std::string::npos);
    EXPECT_NE(s.out.find("33 closed planar contours"), std::string::npos) << s.out;
    const auto ct = test::run_isoink("info " + mcsquare(data) + "CT");
    ASSERT_EQ(ct.exit_code, 0) << ct.err;
    EXPECT_NE(ct.out.find("71 slices"), std::string::npos);
    EXPECT_NE(ct.out.find("-1000 .. 1390 HU"), std::string::npos) << ct.out;
}

TEST(DicomRt, CtSeriesIsSortedByPositionNotName) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const Volume ct = read_ct_series(mcsquare(data) + "CT");
    EXPECT_EQ(ct.dims(), ivec3(256, 256, 71));
    EXPECT_NEAR(ct.grid().origin.z, -108.0, 1e-6);  // the lowest slice (CT_63), not CT_1
    EXPECT_NEAR(ct.grid().spacing.z, 2.0, 1e-6);
    EXPECT_EQ(ct.type(), SampleType::int16);
}

TEST(DicomRt, StructureSlicesHaveThePolygonsAreas) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const StructureSet set = read_structure_set(mcsquare(data) + "RTstructs.dcm");
    const Roi& ptv = set.find("PTV");
    // A 0.5 mm grid whose slices lie on the contour planes (2 mm apart, from z = −58).
    Box box{vec3(1e300), vec3(-1e300)};
    for (const Contour& c : ptv.contours)
        for (const vec3& p : c.points) {
            box.lo = glm::min(box.lo, p);
            box.hi = glm::max(box.hi, p);
        }
    Grid g;
    g.spacing = vec3(0.5, 0.5, 2.0);
    g.origin = vec3(box.lo.x - 3, box.lo.y - 3, box.lo.z);
    g.dims =
        ivec3(int((box.hi.x - box.lo.x + 6) / 0.5) + 1, int((box.hi.y - box.lo.y + 6) / 0.5) + 1,
              int(std::round((box.hi.z - box.lo.z) / 2.0)) + 1);
    const Volume f = structure_field(ptv, g, 1, "RTstructs.dcm");
    // The field's grid is g's lattice cropped to the ROI with a margin: its slices still lie on
    // the contour planes, and it covers every contour.
    const Grid& fg = f.grid();
    EXPECT_EQ(fg.spacing, g.spacing);
    const vec3 shift = g.world_to_index(fg.origin);
    EXPECT_NEAR(shift.z, std::round(shift.z), 1e-9);
    EXPECT_LE(fg.world_bounds().lo.z, box.lo.z);
    EXPECT_GE(fg.world_bounds().hi.z, box.hi.z);
    double worst = 0;
    int planes = 0;
    for (int k = 0; k < fg.dims.z; ++k) {
        const double z = fg.index_to_world(vec3(0, 0, k)).z;
        std::vector<const Contour*> plane;
        for (const Contour& c : ptv.contours)
            if (std::abs(c.points[0].z - z) < 0.01) plane.push_back(&c);
        if (plane.empty()) continue;
        ++planes;
        std::size_t inside = 0;
        for (int j = 0; j < fg.dims.y; ++j)
            for (int i = 0; i < fg.dims.x; ++i) inside += f.value(i, j, k) >= 0.0;
        const double area = inside * 0.25, truth = contours_area(plane);
        worst = std::max(worst, std::abs(area - truth) / truth);
    }
    EXPECT_EQ(planes, g.dims.z);
    // Pixel centres on a 0.5 mm grid: the error is about the perimeter × 0.5 mm / 4 / area.
    EXPECT_LT(worst, 0.01);
}

TEST(DicomRt, StructureFieldIsTheInPlaneDistanceWithinItsBand) {
    // A sphere of radius 12 mm as 96-gons on planes 2 mm apart, on a 0.5 mm grid: on each
    // contour plane the field is r_k − |p − c| (the polygon's sagitta is < 0.01 mm), clamped at
    // ± the band of 4 base voxels.
    Roi roi;
    roi.name = "sphere";
    const double r = 12.0;
    for (int k = -5; k <= 5; ++k) {
        const double z = 2.0 * k, rk = std::sqrt(r * r - z * z);
        Contour c;
        c.type = "CLOSED_PLANAR";
        for (int q = 0; q < 96; ++q) {
            const double a = 2 * M_PI * q / 96;
            c.points.emplace_back(rk * std::cos(a), rk * std::sin(a), z);
        }
        roi.contours.push_back(c);
    }
    Grid base;
    base.spacing = vec3(0.5, 0.5, 2.0);
    base.dims = ivec3(1);
    const double band = 8.0;  // 4 × the largest spacing
    // Cubic (the default): on its planes the field is their distance, whole; linear (the earlier
    // reconstruction) also caps it half a gap beyond the end planes, and so at them.
    for (ContourInterpolation method :
         {ContourInterpolation::cubic, ContourInterpolation::linear}) {
        const Volume f = structure_field(roi, base, 1, "test", method);
        const Grid& g = f.grid();
        double worst = 0.0;
        int checked = 0;
        for (int k = 0; k < g.dims.z; ++k) {
            const double z = g.index_to_world(vec3(0, 0, k)).z;
            if (std::abs(z) > 10.0 + 1e-9) continue;
            const double rk = std::sqrt(r * r - z * z);
            const double cap =
                method == ContourInterpolation::linear ? std::min(z + 11.0, 11.0 - z) : 1e9;
            for (int j = 0; j < g.dims.y; ++j)
                for (int i = 0; i < g.dims.x; ++i) {
                    const vec3 p = g.index_to_world(vec3(i, j, k));
                    const double truth =
                        std::clamp(std::min(rk - glm::length(vec2(p)), cap), -band, band);
                    worst = std::max(worst, std::abs(f.value(i, j, k) - truth));
                    ++checked;
                }
        }
        EXPECT_GT(checked, 11 * 40 * 40);
        EXPECT_LT(worst, 0.01 + 1e-4) << contour_interpolation_name(method);
    }
    // On a grid tilted 30° about x the contours cross its slices: refused, not mixed.
    Grid tilted = base;
    const double a = glm::radians(30.0);
    tilted.direction =
        mat3(vec3(1, 0, 0), vec3(0, std::cos(a), std::sin(a)), vec3(0, -std::sin(a), std::cos(a)));
    try {
        structure_field(roi, tilted, 1, "test");
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("across the grid's slices"), std::string::npos)
            << e.what();
    }
}

TEST(DicomRt, StructureSurfacePassesThroughItsContourPoints) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const Volume dose = read_rt_dose(mcsquare(data) + "Dose.dcm");
    const StructureSet set = read_structure_set(mcsquare(data) + "RTstructs.dcm");
    const Roi& ptv = set.find("PTV");
    const Volume f = structure_field(ptv, dose.grid(), 2, "RTstructs.dcm");  // 1.5 mm grid
    // Its contours are traced on the CT's 1.8 mm pixels, so the reconstruction passes through
    // them smoothed (contours/pixel_staircase.h); the corners of the steps lie off that.
    double worst = 0, mean = 0, traced_mean = 0;
    int n = 0, traced_n = 0;
    for (const Contour& c : ptv.contours) {
        std::vector<vec2> poly;
        for (const vec3& p : c.points) {
            traced_mean += std::abs(sample(f, p));
            ++traced_n;
            poly.emplace_back(p.x, p.y);
        }
        ASSERT_TRUE(is_pixel_staircase(poly));
        for (const vec2& q : smoothed_staircase(poly)) {
            const double d = std::abs(sample(f, vec3(q, c.points[0].z)));
            worst = std::max(worst, d);
            mean += d;
            ++n;
        }
    }
    mean /= n;
    traced_mean /= traced_n;
    // The field is the signed distance in mm, so |f| at a contour point is how far the surface
    // passes from it (to first order). The grid's planes fall between the contours' (1.5 vs 2 mm
    // apart), so where the outline changes fast from plane to plane the interpolated surface
    // moves off it: measured mean 0.09 mm, worst 1.6 mm (a voxel), and 0.53 mm on average from
    // the traced points (through which it passed at 0.33 mm, worst 2.2 mm, before smoothing).
    EXPECT_LT(mean, 0.2);
    EXPECT_LT(worst, 2.5);
    EXPECT_LT(traced_mean, 0.75);
    std::printf(
        "PTV surface from its smoothed contours: mean %.3f, worst %.3f mm; from the "
        "traced points %.3f mm\n",
        mean, worst, traced_mean);
}

TEST(DicomRt, BadInputGivesClearErrors) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const std::string dir = test::scratch_dir("dicom_bad");
    auto message = [](const std::function<void()>& f) {
        try {
            f();
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(message([&] {
                  read_rt_dose(mcsquare(data) + "CT/CT_1.dcm");
              }).find("is a CT object; expected RTDOSE"),
              std::string::npos);
    EXPECT_NE(
        message([&] {
            read_structure_set(mcsquare(data) + "RTstructs.dcm").find("GTV");
        }).find("no ROI named 'GTV'; the structure set has: BODY, Prostate, Rectum, Bladder, PTV"),
        std::string::npos);
    // The dose without its Dose Grid Scaling.
    DcmFileFormat ff;
    ASSERT_TRUE(ff.loadFile((mcsquare(data) + "Dose.dcm").c_str()).good());
    ff.getDataset()->findAndDeleteElement(DCM_DoseGridScaling);
    ASSERT_TRUE(ff.saveFile((dir + "/noscale.dcm").c_str(), EXS_LittleEndianExplicit).good());
    EXPECT_NE(message([&] {
                  read_rt_dose(dir + "/noscale.dcm");
              }).find("noscale.dcm: has no Dose Grid Scaling"),
              std::string::npos);
    // Unevenly spaced frames are refused, not silently misplaced.
    DcmFileFormat uneven;
    ASSERT_TRUE(uneven.loadFile((mcsquare(data) + "Dose.dcm").c_str()).good());
    OFString offsets;
    uneven.getDataset()->findAndGetOFStringArray(DCM_GridFrameOffsetVector, offsets);
    std::string o(offsets.c_str());
    o.replace(o.find("\\3\\"), 3, "\\3.7\\");
    uneven.getDataset()->putAndInsertString(DCM_GridFrameOffsetVector, o.c_str());
    ASSERT_TRUE(uneven.saveFile((dir + "/uneven.dcm").c_str(), EXS_LittleEndianExplicit).good());
    EXPECT_NE(message([&] { read_rt_dose(dir + "/uneven.dcm"); }).find("unevenly spaced"),
              std::string::npos)
        << message([&] { read_rt_dose(dir + "/uneven.dcm"); });
    // ROIs declared without contours, and POINT contours, are reported, not drawn.
    const StructureSet ecl = read_structure_set(
        data +
        "/rt_slicerrt_eclipse_prostate/RS.1.2.246.352.71.4.2088656855.2404649.20110920153449.dcm");
    Grid g;
    g.dims = ivec3(8);
    EXPECT_NE(message([&] {
                  structure_field(ecl.find("CTV"), g, 1, "RS");
              }).find("ROI 'CTV' has no closed planar contours"),
              std::string::npos);
    const StructureSet aptg = read_structure_set(
        data + "/rt_aptg_proton_waterphantom/RS1.2.752.243.1.1.20250522124652761.2000.43711.dcm");
    EXPECT_NE(message([&] {
                  structure_field(aptg.find("LoPo"), g, 1, "RS");
              }).find("only 1 point or open contours"),
              std::string::npos);
    // Truncated in the pixel data.
    std::filesystem::copy_file(mcsquare(data) + "Dose.dcm", dir + "/short.dcm");
    std::filesystem::resize_file(dir + "/short.dcm", 400000);
    EXPECT_NE(message([&] { read_rt_dose(dir + "/short.dcm"); }).find("short.dcm"),
              std::string::npos);
    // Through the command line: exit 1, one line.
    const auto r = test::run_isoink("info " + dir + "/short.dcm");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(DicomRt, ProstatePlanSceneRendersTheIsodoseOverTheTarget) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    setenv("ISOINK_DATA", data.c_str(), 1);
    const std::string scene_path =
        std::string(ISOINK_SOURCE_DIR) + "/data/scenes/prostate_plan.json";
    json doc = read_scene_json(scene_path);
    doc["image"]["width"] = 96;
    doc["image"]["height"] = 96;
    doc["image"]["samples"] = 1;
    Report report;
    const Film film = render_scene(
        parse_scene(doc, scene_path, std::string(ISOINK_SOURCE_DIR) + "/data/scenes"), report);
    EXPECT_TRUE(test::film_is_finite(film));
    const json j = report.to_json();
    EXPECT_NEAR(j["settings"]["surfaces"][0]["isovalue"].get<double>(), 0.95 * 76,
                1e-9);  // from the RT Plan
    for (const auto& s : j["stages"])
        if (s["name"] == "bvh") EXPECT_GT(s["strokes"].get<double>(), 100);
}

}  // namespace
}  // namespace isoink
