// `isoink figure` on folders the tests write as clinics export them — random file names, two CT
// series in one folder, a stray second structure set — and DICOM as converters write it: VR UN
// elements, a dose grid offset from the CT by a fraction of a voxel, every patient position.
#include "core/error.h"
#include "dicom/dicom_file.h"
#include "dicom/dicom_rt.h"
#include "dicom_writer.h"
#include "figure/figure_scene.h"
#include "io/annotations.h"
#include "pipeline/figure_framing.h"
#include "pipeline/render_pipeline.h"
#include "plan_folder.h"
#include "render/film.h"
#include "scene/scene.h"
#include "test_util.h"
#include "volume/voxel_view.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace isoink {
namespace {

namespace fs = std::filesystem;

using test::body_hu;
using test::dose_gy;
using test::export_folder;
using test::frame;
using test::grid;
using test::organ;
using test::other_frame;
using test::ptv;
using test::scrambled;

std::string slurp(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

TEST(FigureCommand, ChoosesTheFilesByTheirReferencesAndReportsTheChoice) {
    const std::string d = export_folder();
    const std::string out = test::scratch_dir("export_out");
    const auto r = test::run_isoink("figure " + d + " -o " + out + "/fig.png --report " + out +
                                    "/r.json --write-scene " + out +
                                    "/scene.json --width 160 --height 120 --samples 1 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json report = json::parse(slurp(out + "/r.json"));
    const std::string choices = report["figure"]["choices"].dump();
    EXPECT_NE(choices.find(scrambled(5001) + ": the dose references it"), std::string::npos)
        << choices;
    EXPECT_NE(choices.find(scrambled(5002) + ": the plan references it"), std::string::npos)
        << choices;
    EXPECT_NE(choices.find("CT series 1.2.826.0.1.3680043.2.1143.777.100 (24 slices): the "
                           "structure set references it"),
              std::string::npos)
        << choices;
    // The standard figure: six isodose levels of the 50 Gy prescription, the two structures, an
    // axial plane (the oblique view's) through the plan's isocentre, every annotation.
    const json& settings = report["settings"];
    EXPECT_EQ(settings["surfaces"].size(), 8u);
    EXPECT_EQ(settings["slices"][0]["orientation"], "axial");
    EXPECT_EQ(settings["slices"][0]["through"], json({1.0, -2.0, 0.5}));
    bool annotated = false;
    for (const json& s : report["stages"])
        annotated |= s["name"] == "annotate" && !s["skipped"].get<bool>();
    EXPECT_TRUE(annotated);
    // The scene it wrote renders the same image again.
    const auto again =
        test::run_isoink("render " + out + "/scene.json -o " + out + "/again.png -q");
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(slurp(out + "/fig.png"), slurp(out + "/again.png"));
    EXPECT_NE(slurp(out + "/scene.json").find("// RT Plan "), std::string::npos);
    // The export folder lies outside the scene's folder, so the scene names it absolutely and
    // still renders the same image when moved.
    EXPECT_EQ(slurp(out + "/scene.json").find("\"../"), std::string::npos);
    const std::string moved = test::scratch_dir("export_moved");
    fs::copy_file(out + "/scene.json", moved + "/scene.json");
    ASSERT_EQ(
        test::run_isoink("render " + moved + "/scene.json -o " + moved + "/m.png -q").exit_code, 0);
    EXPECT_EQ(slurp(out + "/fig.png"), slurp(moved + "/m.png"));
}

// ROI names as European and other planning systems write them: ISO_IR 100 (Latin-1), ISO_IR 144
// (Cyrillic), ISO 2022 IR 100 (Latin-1 with code extensions), and 8-bit bytes in a file that
// declares no set. Each reaches the legend and the report as UTF-8 (the report is valid JSON,
// the annotate stage ran with every entry); the undeclared one is read as Latin-1 with a
// warning. Japanese in ISO 2022 IR 87 is beyond Debian's dcmdata + glibc (glibc's iconv has no
// "ISO-IR-87", the name dcmdata asks for): a warning names the set, and the run still succeeds.
TEST(FigureCommand, RoiNamesInAnyCharacterSetReachTheLegendAndReportAsUtf8) {
    struct Case {
        const char* set;
        std::string stored, utf8;
        const char* warning;  // "" = none
    };
    const Case cases[] = {
        {"ISO_IR 100",
         "R\xFC"
         "ckenmark",
         "Rückenmark", ""},
        {"ISO 2022 IR 100",
         "R\xFC"
         "ckenmark",
         "Rückenmark", ""},
        {"ISO_IR 144", "\xBF\xE0\xEF\xDC\xD0\xEF \xDA\xD8\xE8\xDA\xD0", "Прямая кишка", ""},
        {"",
         "R\xFC"
         "ckenmark",
         "Rückenmark", "read as Latin-1"},
        {"\\ISO 2022 IR 87", "\x1b$BD>D2\x1b(B", "", "'\\\\ISO 2022 IR 87' could not be converted"},
    };
    for (const Case& c : cases) {
        const std::string d = export_folder();
        test::TestRoi spinal = organ();
        spinal.name = c.stored;
        // Replace the referenced structure set with one in this character set.
        test::write_structure_set(d + "/" + scrambled(5002), {ptv(), spinal},
                                  {"1.2.826.0.1.3680043.2.1143.777.401", "", frame, "",
                                   "1.2.826.0.1.3680043.2.1143.777.100"},
                                  c.set);
        const std::string out = test::scratch_dir("export_charset");
        const auto r = test::run_isoink("figure " + d + " -o " + out + "/fig.png --report " + out +
                                        "/r.json --width 200 --height 150 --samples 1 -q");
        ASSERT_EQ(r.exit_code, 0) << c.set << ": " << r.err;
        json report;
        ASSERT_NO_THROW(report = json::parse(slurp(out + "/r.json"))) << c.set;
        if (!c.utf8.empty()) EXPECT_NE(report.dump().find(c.utf8), std::string::npos) << c.set;
        std::size_t entries = 0;
        for (const json& st : report["stages"])
            if (st["name"] == "annotate") entries = st.value("legend_entries", std::size_t(0));
        EXPECT_GE(entries, 3u) << c.set << ": the legend was drawn with its entries";
        const std::string warnings = report.value("warnings", json::array()).dump();
        if (*c.warning)
            EXPECT_NE(warnings.find(c.warning), std::string::npos) << c.set << warnings;
        else
            EXPECT_TRUE(warnings.find("Latin-1") == std::string::npos &&
                        warnings.find("converted") == std::string::npos)
                << c.set << warnings;
    }
}

// cairo refuses text that is not UTF-8 by putting its context in a sticky error state: that must
// be an error naming what was drawn, not an image whose legend silently vanished.
TEST(FigureCommand, AnAnnotationCairoCannotDrawIsAnError) {
    CameraSpec spec;
    const Camera camera(spec, 64, 48);
    Film film(64, 48);
    Annotations a;
    a.legend.push_back({vec3(1, 0, 0), "PTV", false});
    EXPECT_NO_THROW(draw_annotations_on_film(a, camera, film));
    a.legend.push_back({vec3(0, 1, 0),
                        "R\xFC"
                        "ckenmark",
                        false});  // Latin-1 bytes
    try {
        draw_annotations_on_film(a, camera, film);
        ADD_FAILURE() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("legend"), std::string::npos) << e.what();
    }
}

// `info --json` describes DICOM as it does volumes: a plan folder as its catalogue and the files
// the figure would choose, a structure set as its ROIs.
TEST(FigureCommand, InfoJsonDescribesDicomFoldersAndFiles) {
    const std::string d = export_folder();
    const auto r = test::run_isoink("info --json " + d);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json folder = json::parse(r.out);
    EXPECT_EQ(folder["objects"].size(), 4u);  // dose, plan, two structure sets
    EXPECT_EQ(folder["ct_series"].size(), 2u);
    EXPECT_NE(folder["plan_files"]["structures"].get<std::string>().find(scrambled(5002)),
              std::string::npos);
    const auto rs = test::run_isoink("info --json " + d + "/" + scrambled(5002));
    ASSERT_EQ(rs.exit_code, 0) << rs.err;
    const json set = json::parse(rs.out);
    EXPECT_EQ(set["modality"], "RTSTRUCT");
    ASSERT_EQ(set["rois"].size(), 2u);
    EXPECT_EQ(set["rois"][1]["name"], "Bladder");
    EXPECT_EQ(set["rois"][1]["display_color"], json({240, 200, 40}));
}

TEST(FigureCommand, ADoseGivenFromElsewhereStandsInForTheFolders) {
    // An RT Dose without an extension, outside the folder: known by its header; the folder's CT
    // and structures still come with it.
    const std::string d = export_folder();
    const std::string out = test::scratch_dir("export_dose");
    test::write_rt_dose(out + "/RD_no_extension", grid, dose_gy, 0.002, {"", "", frame, "", ""});
    const auto r = test::run_isoink("figure " + d + " --dose " + out + "/RD_no_extension -o " +
                                    out + "/fig.png --report " + out +
                                    "/r.json --width 96 --height 72 --samples 1 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json report = json::parse(slurp(out + "/r.json"));
    const std::string choices = report["figure"]["choices"].dump();
    EXPECT_NE(choices.find("RD_no_extension: given with --dose"), std::string::npos) << choices;
    EXPECT_NE(choices.find("CT series 1.2.826.0.1.3680043.2.1143.777.100"), std::string::npos)
        << choices;
    EXPECT_EQ(report["settings"]["slices"].size(), 1u);
    // Another patient's dose (another Frame of Reference) is refused like a folder's would be,
    // naming both frames; so is a --dose that is not an RT Dose.
    test::write_rt_dose(out + "/RD_other", grid, dose_gy, 0.002, {"", "", other_frame, "", ""});
    const auto other = test::run_isoink("figure " + d + " --dose " + out + "/RD_other -o " + out +
                                        "/other.png --width 96 --height 72 --samples 1 -q");
    EXPECT_EQ(other.exit_code, 1);
    EXPECT_NE(other.err.find(other_frame), std::string::npos) << other.err;
    EXPECT_NE(other.err.find(frame), std::string::npos) << other.err;
    EXPECT_FALSE(fs::exists(out + "/other.png"));
    const auto plan_as_dose =
        test::run_isoink("figure " + d + " --dose " + d + "/" + scrambled(5001) + " -o " + out +
                         "/p.png --width 96 --height 72 --samples 1 -q");
    EXPECT_EQ(plan_as_dose.exit_code, 1);
    EXPECT_NE(plan_as_dose.err.find("expected an RT Dose"), std::string::npos) << plan_as_dose.err;
}

TEST(FigureCommand, BadFoldersNameWhatIsMissing) {
    const auto figure = [](const std::string& dir, const std::string& extra = "") {
        return test::run_isoink("figure " + dir + " -o " + dir +
                                "/fig.png --width 32 "
                                "--height 32 --samples 1 -q " +
                                extra);
    };
    // An empty folder.
    const std::string empty = test::scratch_dir("export_empty");
    auto r = figure(empty);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("holds no DICOM files"), std::string::npos) << r.err;
    // No RT Dose.
    const std::string nodose = test::scratch_dir("export_nodose");
    test::write_ct_series(nodose + "/ct", grid, body_hu);
    test::write_structure_set(nodose + "/rs.dcm", {ptv()});
    r = figure(nodose);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("holds no RT Dose (it holds 0 RT Plans, 1 RT Structure Sets and 1 CT "
                         "series); give one with --dose FILE"),
              std::string::npos)
        << r.err;
    // A structure set in another Frame of Reference: refused, naming both.
    const std::string frames = test::scratch_dir("export_frames");
    test::write_rt_dose(frames + "/d.dcm", grid, dose_gy, 0.001, {"", "", frame, "", ""});
    test::write_structure_set(frames + "/s.dcm", {ptv()}, {"", "", other_frame, "", ""});
    r = figure(frames, "--prescription-gy 50");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(std::string("Frame of Reference ") + other_frame +
                         " differs from the dose's " + frame),
              std::string::npos)
        << r.err;
    // Percent levels without any prescription: the message says how to give one.
    const std::string norx = export_folder(0.0);
    r = figure(norx);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("the RT Plan states no prescription"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--prescription-gy GY"), std::string::npos) << r.err;
    r = figure(norx, "--prescription-gy 50");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    // Nothing half-written by the failures.
    EXPECT_FALSE(fs::exists(empty + "/fig.png"));
    EXPECT_FALSE(fs::exists(frames + "/fig.png"));
}

TEST(FigureCommand, ElementsStoredAsUnknownVrReadByTheirDictionaryVr) {
    const std::string d = test::scratch_dir("vr_un");
    test::write_rt_dose(d + "/plain.dcm", grid, dose_gy, 0.001);
    fs::copy_file(d + "/plain.dcm", d + "/un.dcm");
    test::rewrite_as_unknown_vr(d + "/un.dcm",
                                {"DoseGridScaling", "GridFrameOffsetVector", "ImagePositionPatient",
                                 "PixelSpacing", "Rows", "Columns", "NumberOfFrames"});
    EXPECT_FALSE(DicomFile(d + "/plain.dcm").had_unknown_vr());
    EXPECT_TRUE(DicomFile(d + "/un.dcm").had_unknown_vr());
    const Volume a = read_rt_dose(d + "/plain.dcm"), b = read_rt_dose(d + "/un.dcm");
    ASSERT_EQ(a.dims(), b.dims());
    EXPECT_EQ(glm::length(a.grid().origin - b.grid().origin), 0.0);
    EXPECT_EQ(a.grid().spacing, b.grid().spacing);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.byte_count()), 0);
}

TEST(FigureCommand, DoseOffsetByAFractionOfAVoxelIsPlacedExactly) {
    // A dose linear in position on a grid offset from the CT's by (0.37, −0.61, 0.25) mm: its
    // origin is exact and trilinear sampling at any world point gives the linear value.
    test::DicomGrid g = grid;
    g.origin += vec3(0.37, -0.61, 0.25);
    const auto linear = [](const vec3& p) { return 20.0 + 0.1 * p.x - 0.2 * p.y + 0.05 * p.z; };
    const std::string d = test::scratch_dir("offset");
    test::write_rt_dose(d + "/d.dcm", g, linear, 1e-3);
    const Volume v = read_rt_dose(d + "/d.dcm");
    EXPECT_NEAR(glm::length(v.grid().origin - g.origin), 0.0, 1e-9);
    const VoxelView<float> view(v);
    double worst = 0.0;
    for (int i = 0; i < 50; ++i) {
        const vec3 p = g.origin + vec3(3.1 + 1.7 * i, 2.3 + 1.3 * i, 4.2 + 1.1 * i);
        worst = std::max(worst, std::abs(view.value(v.grid().world_to_index(p)) - linear(p)));
    }
    EXPECT_LT(worst, 0.5e-3 + 1e-5);  // the stored values' rounding (scaling 1e-3 Gy)
}

TEST(FigureCommand, OrientationLabelsFollowThePatientInEveryPosition) {
    // DICOM's patient frame moves with the patient: in an anterior view the patient's left is
    // on the image's right whether they lay head or feet first, supine or prone.
    const std::string d = test::scratch_dir("positions");
    test::write_rt_dose(d + "/dose.dcm", grid, dose_gy, 0.001);
    test::write_structure_set(d + "/rs.dcm", {ptv()});
    for (const char* position : {"HFS", "FFS", "HFP", "FFP"}) {
        SCOPED_TRACE(position);
        test::write_ct_series(d + "/" + position, grid, body_hu, position);
        const Scene scene = parse_scene(parse_scene_text(std::string(R"({
            "volumes": {"ct": {"dicom_ct": ")") + position + R"("},
                        "dose": {"dicom_dose": "dose.dcm"}},
            "structures": {"file": "rs.dcm", "outlines": false},
            "camera": {"view": "anterior", "projection": "orthographic"},
            "image": {"width": 160, "height": 160, "samples": 1},
            "annotations": {"orientation": true}})",
                                                         "test"),
                                        "test", d);
        Report report;
        const RenderProducts p = render_products(scene, report);
        EXPECT_EQ(p.annotations->orientation_note, position);
        const AnnotationLayout& a = p.annotation_layout;
        for (const auto& l : a.axis_labels) {
            if (l.text == "L") EXPECT_GT(l.at.x, a.marker_centre.x + 3);
            if (l.text == "R") EXPECT_LT(l.at.x, a.marker_centre.x - 3);
            if (l.text == "S") EXPECT_LT(l.at.y, a.marker_centre.y - 3);
            if (l.text == "I") EXPECT_GT(l.at.y, a.marker_centre.y + 3);
        }
        EXPECT_EQ(a.axis_labels.size(), 4u);
    }
}

TEST(FigureCommand, QuickLookTakesAnRtDoseAndACtFolder) {
    const std::string d = test::scratch_dir("quick_dicom");
    test::write_rt_dose(d + "/dose.dcm", grid, dose_gy, 0.001);
    test::write_ct_series(d + "/ct", grid, body_hu);
    auto r = test::run_isoink("render --volume " + d + "/dose.dcm --iso 25 -o " + d + "/a.png -q");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    r = test::run_isoink("render --volume " + d + "/ct --iso -500 -o " + d + "/b.png -q");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(d + "/a.png") && fs::exists(d + "/b.png"));
    r = test::run_isoink("info " + d + "/ct");
    EXPECT_EQ(r.exit_code, 0) << r.err;
}

// Two plans of one patient: B is A's dose moved 2.5 mm (one voxel) toward +x.
std::string two_plans() {
    const std::string d = test::scratch_dir("two_plans");
    test::write_rt_dose(d + "/a.dcm", grid, dose_gy, 0.001);
    test::DicomGrid shifted = grid;
    shifted.origin.x += grid.spacing.x;
    test::write_rt_dose(
        d + "/b.dcm", shifted,
        [](const vec3& p) { return dose_gy(p - vec3(grid.spacing.x, 0.0, 0.0)); }, 0.001);
    test::write_rt_plan(d + "/plan_a.dcm", 50.0, vec3(0.0));
    return d;
}

TEST(FigureCommand, ASecondPlansIsodosesAreDrawnAsDashedOutlines) {
    const std::string d = two_plans();
    const Scene scene = parse_scene(parse_scene_text(R"({
        "volumes": {"a": {"dicom_dose": "a.dcm", "plan": "plan_a.dcm"},
                    "b": {"dicom_dose": "b.dcm", "prescription_gy": 50}},
        "isodoses": [{"volume": "a", "levels": [50]},
                     {"volume": "b", "levels": [50], "draw": "dashed", "label": "replan"}],
        "camera": {"view": "superior", "projection": "orthographic"},
        "annotations": {"legend": true},
        "image": {"width": 160, "height": 160, "samples": 1}})",
                                                     "test"),
                                    "test", d);
    ASSERT_EQ(scene.surfaces.size(), 2u);
    EXPECT_EQ(scene.surfaces[1].opacity, 0.0);               // B's surface itself is not drawn …
    EXPECT_EQ(scene.lines.surfaces, std::vector<int>({1}));  // … its outline is
    ASSERT_FALSE(scene.lines.style.rules.empty());
    EXPECT_EQ(scene.lines.style.rules[0].surface, 1);
    EXPECT_EQ(scene.lines.style.rules[0].color, scene.surfaces[1].color);
    EXPECT_TRUE(scene.lines.style.rules[0].dash_px && !scene.lines.style.rules[0].dash_px->empty());
    Report report;
    const RenderProducts p = render_products(scene, report);
    std::size_t points = 0;
    for (const Polyline& l : p.lines) points += l.points.size();
    EXPECT_GT(points, 20u);
    // B's 25 Gy outline is A's moved 2.5 mm toward +x: its points' mean x is 2.5 mm greater.
    vec3 mean(0.0);
    for (const Polyline& l : p.lines)
        for (const vec3& q : l.points) mean += q;
    mean /= double(points);
    EXPECT_NEAR(mean.x, 2.5, 0.3);
    // One legend, each entry naming its plan (A's RT Plan Label, B's set label) with a swatch
    // drawn as the level is: A's a shell, B's a dashed line.
    ASSERT_TRUE(p.annotations);
    ASSERT_EQ(p.annotations->legend.size(), 2u);
    EXPECT_EQ(p.annotations->legend[0].text, "50 % · 25.0 Gy · TestPlan");
    EXPECT_EQ(p.annotations->legend[0].swatch, Swatch::fill);
    EXPECT_EQ(p.annotations->legend[1].text, "50 % · 25.0 Gy · replan");
    EXPECT_EQ(p.annotations->legend[1].swatch, Swatch::dashed);
}

TEST(FigureCommand, PlanDifferenceIsAMinusBResampledOntoAsGrid) {
    const std::string d = two_plans();
    const Scene scene = parse_scene(parse_scene_text(R"({
        "volumes": {"a": {"dicom_dose": "a.dcm"}, "b": {"dicom_dose": "b.dcm"},
                    "a_minus_b": {"difference": ["a", "b"]}},
        "surfaces": [{"volume": "a_minus_b", "isovalue": 3, "color": [0.9, 0.2, 0.1], "label": "A − B ≥ 3 Gy"},
                     {"volume": "a_minus_b", "isovalue": -3, "color": [0.1, 0.3, 0.9], "label": "A − B ≤ −3 Gy"}],
        "image": {"width": 64, "height": 64, "samples": 1},
        "annotations": {"legend": true}})",
                                                     "test"),
                                    "test", d);
    const std::map<std::string, Volume> v = load_scene_volumes(scene);
    const Volume& diff = v.at("a_minus_b");
    EXPECT_EQ(diff.dims(), v.at("a").dims());
    // B's samples lie on A's lattice (one voxel over): the difference is exact but for the
    // stored rounding, and 0 − … where A's samples leave B's grid.
    double worst = 0.0;
    const Grid& g = diff.grid();
    for (int k = 0; k < g.dims.z; k += 3)
        for (int j = 0; j < g.dims.y; j += 3)
            for (int i = 1; i < g.dims.x; i += 3) {
                const vec3 p = g.index_to_world(vec3(i, j, k));
                const double truth = dose_gy(p) - dose_gy(p - vec3(grid.spacing.x, 0, 0));
                worst = std::max(worst, std::abs(diff.value(i, j, k) - truth));
            }
    EXPECT_LT(worst, 1.01e-3);
    // The ± pair: both levels are reached, on either side of the shift.
    Report report;
    const RenderProducts p = render_products(scene, report);
    EXPECT_FALSE(report.to_json().contains("warnings"));
    EXPECT_EQ(p.annotations->legend.size(), 2u);
}

TEST(FigureCommand, ComparePutsTwoPlansSideBySideThroughOneCamera) {
    const std::string d = two_plans();
    for (const char* plan : {"a", "b"})
        test::write_text(d + "/" + plan + ".json",
                         std::string(R"({"volumes": {"dose": {"dicom_dose": ")") + plan +
                             R"(.dcm", "prescription_gy": 50}},
            "isodoses": {"volume": "dose", "levels": [95, 50]},
            "image": {"width": 80, "height": 60, "samples": 1},
            "annotations": {"legend": true, "title": "Plan )" +
                             plan + R"("}})");
    const auto r = test::run_isoink("compare " + d + "/a.json --with " + d + "/b.json -o " + d +
                                    "/m.png --report " + d + "/m.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json report = json::parse(slurp(d + "/m.json"));
    ASSERT_EQ(report["renders"].size(), 2u);
    EXPECT_EQ(report["renders"][0]["settings"]["camera"]["eye"],
              report["renders"][1]["settings"]["camera"]["eye"]);
    EXPECT_EQ(report["renders"][0]["settings"]["camera"]["target"],
              report["renders"][1]["settings"]["camera"]["target"]);
    EXPECT_TRUE(fs::exists(d + "/m.png"));
}

// A plan's name may hold any letter: each panel's label is its own glyphs (an earlier text
// renderer drew "é" as ")").
TEST(FigureCommand, CompareLabelsAreUtf8) {
    const std::string d = two_plans();
    const char* titles[] = {"Plan é", "Plan e", "Plan )"};
    for (int k = 0; k < 3; ++k)
        test::write_text(d + "/t" + std::to_string(k) + ".json",
                         std::string(R"({"volumes": {"dose": {"dicom_dose": "a.dcm",
            "prescription_gy": 50}}, "isodoses": {"volume": "dose", "levels": [95]},
            "image": {"width": 80, "height": 60, "samples": 1},
            "annotations": {"title": ")") +
                             titles[k] + R"("}})");
    const auto r = test::run_isoink("compare " + d + "/t0.json --with " + d + "/t1.json --with " +
                                    d + "/t2.json -o " + d + "/u.png -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto in = OIIO::ImageInput::open(d + "/u.png");
    ASSERT_TRUE(in);
    const int W = in->spec().width, H = in->spec().height;
    std::vector<unsigned char> px(std::size_t(W) * H * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
    // Panels of 80 × 60 under label strips of 28 px, 4 px apart: panel n's strip starts at
    // x = 4 + 84 n, y = 4.
    const auto strip = [&](int n) {
        std::vector<unsigned char> s;
        for (int y = 4; y < 32; ++y)
            for (int x = 4 + 84 * n; x < 84 + 84 * n; ++x)
                s.push_back(px[(std::size_t(y) * W + x) * 3]);
        return s;
    };
    const auto ink = [](const std::vector<unsigned char>& s) {
        return std::count_if(s.begin(), s.end(), [](unsigned char v) { return v < 128; });
    };
    for (int n = 0; n < 3; ++n) EXPECT_GT(ink(strip(n)), 20) << titles[n];
    EXPECT_NE(strip(0), strip(1)) << "the accent drawn";
    EXPECT_NE(strip(0), strip(2)) << "é is not )";
}

// The paper's figure by default: one level (the prescription's) transparent with strokes, the
// others by their outlines; and in every named view the camera fits what is drawn beside the
// annotations — no surface or CT plane on the frame's edge, none under the legend, the
// orientation marker or the scale bar, and the content as wide or as tall as the free area.
TEST(FigureCommand, TheDefaultFigureStrokesThePrescriptionAndFitsEveryView) {
    const std::string dir = export_folder(40.0);  // 100 %: a sphere of 9.4 mm
    for (const char* view :
         {"anterior", "posterior", "left", "right", "superior", "inferior", "oblique"}) {
        SCOPED_TRACE(view);
        FigureOptions o;
        o.folder = dir;
        o.view = view;
        o.width = 320;
        o.height = 240;
        o.samples = 1;
        const FigureScene fs = figure_scene(o);
        const Scene scene = parse_scene(fs.doc, "figure", dir);
        int stroked = 0, outlined = 0;
        for (const SurfaceEntry& e : scene.surfaces) {
            if (e.role != SurfaceRole::isodose) continue;
            if (e.texture.type == TextureType::strokes) {
                ++stroked;
                EXPECT_EQ(e.isovalue_percent.value_or(0.0), 100.0);
                EXPECT_GT(e.opacity, 0.0);
                EXPECT_GT(e.texture.params.length_px, 0.0);  // sized for the image
            } else if (e.outline && e.opacity == 0.0) {
                ++outlined;
            }
        }
        EXPECT_EQ(stroked, 1);
        EXPECT_EQ(outlined, 5);
        Report report;
        const RenderProducts p = render_products(scene, report);
        const Film& film = p.film;
        const int W = film.width(), H = film.height();
        const auto drawn = [&](int x, int y) { return film.surface_id(x, y) >= 0.0f; };
        int edge = 0;
        for (int x = 0; x < W; ++x) edge += drawn(x, 0) + drawn(x, H - 1);
        for (int y = 0; y < H; ++y) edge += drawn(0, y) + drawn(W - 1, y);
        EXPECT_EQ(edge, 0) << "pixels of content on the frame's edge";
        const auto covered = [&](double x0, double y0, double x1, double y1) {
            int n = 0;
            for (int y = std::max(0, int(y0)); y <= std::min(H - 1, int(y1)); ++y)
                for (int x = std::max(0, int(x0)); x <= std::min(W - 1, int(x1)); ++x)
                    n += drawn(x, y);
            return n;
        };
        const AnnotationLayout& a = p.annotation_layout;
        ASSERT_FALSE(a.swatches.empty());
        for (const auto& sw : a.swatches)
            EXPECT_EQ(covered(sw.x, sw.y, sw.x + sw.w, sw.y + sw.h), 0) << "under the legend";
        EXPECT_EQ(covered(a.marker_centre.x - 3, a.marker_centre.y - 3, a.marker_centre.x + 3,
                          a.marker_centre.y + 3),
                  0)
            << "under the orientation marker";
        EXPECT_EQ(covered(a.bar_from.x, a.bar_from.y - 1, a.bar_to.x, a.bar_to.y + 1), 0)
            << "under the scale bar";
        // On this small page the legend reaches down its column: the bar stands beside it.
        ASSERT_TRUE(p.annotations);
        const AnnotationBoxes boxes = annotation_boxes(*p.annotations, W, H);
        ASSERT_TRUE(boxes.legend);
        const bool beside =
            a.bar_to.x < boxes.legend->x || a.bar_from.x > boxes.legend->x + boxes.legend->w;
        // The bar's box reaches 2.1 font sizes above its line (its label and padding).
        const double bar_top = a.bar_from.y - 2.1 * p.annotations->font_px;
        const bool apart =
            bar_top > boxes.legend->y + boxes.legend->h || a.bar_from.y < boxes.legend->y;
        EXPECT_TRUE(beside || apart) << "the scale bar crosses the legend";
        // The drawn pixels' box fills the largest free rectangle beside the annotations along
        // one axis, less the 4 % margins (and the blocks the framing bounds surfaces by).
        int x0 = W, x1 = -1, y0 = H, y1 = -1;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                if (drawn(x, y)) {
                    x0 = std::min(x0, x);
                    x1 = std::max(x1, x);
                    y0 = std::min(y0, y);
                    y1 = std::max(y1, y);
                }
        ASSERT_GE(x1, x0);
        const AnnotationLayout::Rect r = largest_free_rect(boxes, x1 - x0 + 1, y1 - y0 + 1);
        const double fill = std::max(double(x1 - x0 + 1) / r.w, double(y1 - y0 + 1) / r.h);
        EXPECT_GT(fill, 0.8) << "content " << (x1 - x0 + 1) << " × " << (y1 - y0 + 1) << " in "
                             << r.w << " × " << r.h;
        std::printf("%s: content %d × %d px in a free %.0f × %.0f\n", view, x1 - x0 + 1,
                    y1 - y0 + 1, r.w, r.h);
    }
}

// --stroke-level names the stroked level (added when --levels lacks it); 0 draws every level as
// a plain transparent shell, as before.
TEST(FigureCommand, StrokeLevelChoosesTheStrokedLevelOrNone) {
    const std::string dir = export_folder(40.0);
    const auto surfaces = [&](double stroke, std::vector<double> levels) {
        FigureOptions o;
        o.folder = dir;
        o.stroke_level = stroke;
        o.levels = levels;
        return parse_scene(figure_scene(o).doc, "figure", dir).surfaces;
    };
    int stroked = 0, shells = 0;
    for (const SurfaceEntry& e : surfaces(0.0, {}))
        if (e.role == SurfaceRole::isodose) {
            stroked += e.texture.type != TextureType::none;
            shells += !e.outline && e.opacity == 0.3;
        }
    EXPECT_EQ(stroked, 0);
    EXPECT_EQ(shells, 6);
    std::vector<double> percents;
    for (const SurfaceEntry& e : surfaces(95.0, {90.0, 50.0}))
        if (e.role == SurfaceRole::isodose) {
            percents.push_back(e.isovalue_percent.value_or(0.0));
            EXPECT_EQ(e.texture.type == TextureType::strokes, percents.back() == 95.0);
        }
    EXPECT_EQ(percents, (std::vector<double>{95.0, 90.0, 50.0}));
    const auto r = test::run_isoink("figure " + dir + " --stroke-level 1200 -o x.png");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("--stroke-level"), std::string::npos) << r.err;
}

// A written figure scene's CT plane faces the view it is rendered with, and its caption names
// the plane drawn: the oblique figure's axial plane becomes coronal from the front, sagittal
// from the side.
TEST(FigureCommand, TheCtPlaneAndItsCaptionFollowAnEditedView) {
    const std::string dir = export_folder(40.0);
    FigureOptions o;
    o.folder = dir;
    o.width = 160;
    o.height = 120;
    o.samples = 1;
    json doc = figure_scene(o).doc;
    EXPECT_EQ(doc["slices"][0]["orientation"], "facing");
    for (const auto& [view, plane] :
         std::vector<std::pair<std::string, std::string>>{{"oblique", "axial"},
                                                          {"anterior", "coronal"},
                                                          {"left", "sagittal"},
                                                          {"superior", "axial"}}) {
        SCOPED_TRACE(view);
        doc["camera"]["view"] = view;
        const Scene scene = parse_scene(doc, "figure", dir);
        Report report;
        const RenderProducts p = render_products(scene, report);
        EXPECT_EQ(report.settings()["slices"][0]["orientation"], plane);
        ASSERT_TRUE(p.annotations);
        EXPECT_NE(p.annotations->caption.find(plane + " CT through the isocentre"),
                  std::string::npos)
            << p.annotations->caption;
    }
}

TEST(FigureCommand, AFigureRendersFromEachSharedPlan) {
    const std::string data = test::shared_data_dir();
    ISOINK_REQUIRE_DATA(data);
    const std::string out = test::scratch_dir("shared_figures");
    struct Case {
        const char* folder;
        std::string extra;
        std::size_t structures;  // surfaces beyond the six isodose levels
        bool slice;
    };
    const std::string eclipse = data + "/rt_slicerrt_eclipse_prostate";
    const Case cases[] = {
        {"rt_mcsquare_prostate", "", 6, true},  // BODY left out
        {"rt_aptg_proton_waterphantom", "", 3, false},
        {"rt_slicerrt_eclipse_prostate", "--dose " + eclipse + "/EclipseProstate_Dose.nrrd", 5,
         false},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.folder);
        const std::string report = out + "/" + c.folder + ".json";
        const auto r = test::run_isoink(
            "figure " + data + "/" + c.folder + " " + c.extra + " -o " + out + "/" + c.folder +
            ".png --width 96 --height 72 --samples 1 -q --report " + report);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const json j = json::parse(slurp(report));
        EXPECT_EQ(j["settings"]["surfaces"].size(), 6 + c.structures);
        EXPECT_EQ(j["settings"].contains("slices"), c.slice);
        EXPECT_FALSE(j["figure"]["choices"].empty());
    }
}

}  // namespace
}  // namespace isoink
