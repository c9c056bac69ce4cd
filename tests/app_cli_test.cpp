// The command line end to end: exit codes, messages, no output left by a failed run, --help.
#include "io/image_reader.h"
#include "io/image_writer.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace isoink {
namespace {
namespace fs = std::filesystem;

TEST(Cli, HelpOnEverySubcommand) {
    for (const char* sub : {"", "render ", "info ", "phantom ", "probe ", "compare ", "study ",
                            "figure ", "batch "}) {
        const auto r = test::run_isoink(std::string(sub) + "--help");
        EXPECT_EQ(r.exit_code, 0) << sub;
        EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << r.out;
        // The same common flags on every subcommand.
        if (*sub) {
            EXPECT_NE(r.out.find("--threads"), std::string::npos) << sub;
            EXPECT_NE(r.out.find("-q,--quiet"), std::string::npos) << sub;
        }
    }
    const auto v = test::run_isoink("--version");
    EXPECT_EQ(v.exit_code, 0);
    EXPECT_EQ(v.out, "isoink " ISOINK_VERSION "\n");
}

TEST(Cli, BadCommandLinesExitWithTwo) {
    EXPECT_EQ(test::run_isoink("").exit_code, 2);
    EXPECT_EQ(test::run_isoink("frobnicate").exit_code, 2);
    EXPECT_EQ(test::run_isoink("render --threads 0 x.json").exit_code, 2);
    EXPECT_EQ(test::run_isoink("render").exit_code, 2);
    EXPECT_EQ(test::run_isoink("--max-memory lots info x.nrrd").exit_code, 2);
}

TEST(Cli, PhantomInfoAndQuickLookRender) {
    const std::string dir = test::scratch_dir("cli");
    auto r = test::run_isoink("phantom dose -p size=40 -o " + dir + "/dose.nrrd");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir + "/dose.nrrd"));
    EXPECT_TRUE(fs::exists(dir + "/dose_target.nrrd"));
    r = test::run_isoink("info " + dir + "/dose.nrrd");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("40 x 40 x 40"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("float32"), std::string::npos);
    r = test::run_isoink("render --volume " + dir +
                         "/dose.nrrd --iso 30 --iso 57 --set image.width=48 "
                         "--set image.height=40 -o " +
                         dir + "/q.png --report " + dir + "/q.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir + "/q.png"));
    EXPECT_TRUE(fs::exists(dir + "/q.json"));
    r = test::run_isoink("render --volume " + dir + "/dose.nrrd --iso 30 --set image.width=16 -o " +
                         dir + "/q.exr");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir + "/q.exr"));
}

// Outputs are checked before the work and committed together after it: a folder that does not
// exist is made (the README's own `render data/scenes/orbit_lines.json` writes into out/orbit/);
// an output without a format, or a report that cannot be made, fails at once — before the
// volume (here a missing file) is even looked at; and a report that fails after the render
// leaves no image behind.
TEST(Cli, OutputsAreCheckedBeforeTheWorkAndCommittedTogether) {
    const std::string dir = test::scratch_dir("cli_outputs");
    test::write_text(dir + "/s.json", R"({"volumes": {"s": {"phantom": "sphere", "size": 12}},
        "surfaces": [{"volume": "s", "isovalue": 0}], "image": {"width": 24, "height": 24}})");
    auto r = test::run_isoink("render " + dir + "/s.json -o " + dir +
                              "/new/deeper/a.png --report " + dir + "/reports/a.json -q");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir + "/new/deeper/a.png"));
    EXPECT_TRUE(fs::exists(dir + "/reports/a.json"));
    // Before the work: the volume is missing, and the output's error is the one given.
    test::write_text(dir + "/missing.json", R"({"volumes": {"s": {"file": "none.nrrd"}},
        "surfaces": [{"volume": "s", "isovalue": 0}]})");
    r = test::run_isoink("render " + dir + "/missing.json -o " + dir + "/noext -q");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("noext: image: no extension to say its format; expected .png"),
              std::string::npos)
        << r.err;
    test::write_text(dir + "/file", "a file, not a folder");
    r = test::run_isoink("render " + dir + "/missing.json -o " + dir + "/b.png --report " + dir +
                         "/file/r.json -q");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("cannot make the folder"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("none.nrrd"), std::string::npos) << r.err;
    fs::create_directories(dir + "/taken.json");
    r = test::run_isoink("render " + dir + "/missing.json -o " + dir + "/b.png --report " + dir +
                         "/taken.json -q");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("taken.json: report: a folder has that name"), std::string::npos) << r.err;
    // After the work: the report (3 kB) cannot be written under a 2 kB file-size limit while
    // the image (under 1 kB) could be; the image, written first, is not moved into place either.
    const std::string cmd = "ulimit -f 4; " + std::string(ISOINK_BINARY) + " render " + dir +
                            "/s.json -o " + dir + "/c.png --report " + dir + "/c.json -q 2>" + dir +
                            "/err.txt";
    const int status = std::system(cmd.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
    EXPECT_NE(test::read_file(dir + "/err.txt").find("c.json: could not write"), std::string::npos)
        << test::read_file(dir + "/err.txt");
    fs::remove(dir + "/err.txt");
    EXPECT_FALSE(fs::exists(dir + "/c.png")) << "a failed run left its image";
    EXPECT_FALSE(fs::exists(dir + "/c.json"));
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(Cli, FailedRunsExitWithOneAndLeaveNoOutput) {
    const std::string dir = test::scratch_dir("cli_fail");
    // Missing volume.
    auto r = test::run_isoink("render --volume " + dir + "/none.nrrd --iso 1 -o " + dir + "/x.png");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("none.nrrd: no such file"), std::string::npos) << r.err;
    // Unknown key in a scene file.
    test::write_text(dir + "/s.json", R"({"volumes": {"s": {"phantom": "sphere", "size": 8}},
        "surfaces": [{"volume": "s", "isovalue": 0, "opacty": 0.5}]})");
    r = test::run_isoink("render " + dir + "/s.json -o " + dir + "/x.png");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("surfaces[0].opacty: unknown key"), std::string::npos) << r.err;
    // An absurd image size against a small memory limit.
    test::write_text(dir + "/t.json", R"({"volumes": {"s": {"phantom": "sphere", "size": 8}},
        "surfaces": [{"volume": "s", "isovalue": 0}], "image": {"width": 30000, "height": 30000}})");
    r = test::run_isoink("--max-memory 1G render " + dir + "/t.json -o " + dir + "/x.png");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("memory limit"), std::string::npos) << r.err;
    // Syntax error in the JSON names the file.
    test::write_text(dir + "/u.json", "{ \"volumes\": ");
    r = test::run_isoink("render " + dir + "/u.json -o " + dir + "/x.png");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("u.json: not valid JSON"), std::string::npos) << r.err;
    // Unknown image extension.
    test::write_text(dir + "/v.json", R"({"volumes": {"s": {"phantom": "sphere", "size": 8}},
        "surfaces": [{"volume": "s", "isovalue": 0}], "image": {"width": 8}})");
    r = test::run_isoink("render " + dir + "/v.json -o " + dir + "/x.bmpx");
    EXPECT_EQ(r.exit_code, 1);
    // Nothing was left behind, not even a temporary file.
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        EXPECT_TRUE(name.ends_with(".json")) << "left behind: " << name;
    }
}

TEST(Cli, VectorOutputsHoldTheLinesAlone) {
    const std::string dir = test::scratch_dir("svg");
    const std::string scene = R"({"volumes": {"s": {"phantom": "torus", "size": 32}},
        "surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.4}],
        "image": {"width": 80, "height": 60, "samples": 1})";
    test::write_text(dir + "/plain.json", scene + "}");
    test::write_text(
        dir + "/lines.json",
        scene + R"(, "lines": {"style": {"hidden": {"omit": false, "dash_px": [3, 2]}}}})");
    auto r = test::run_isoink("render " + dir + "/plain.json -o " + dir + "/a.svg");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("holds the lines and annotations, and the scene has neither"),
              std::string::npos)
        << r.err;
    r = test::run_isoink("render " + dir + "/lines.json -o " + dir + "/b.svg --report " + dir +
                         "/b.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream svg(dir + "/b.svg");
    std::stringstream ss;
    ss << svg.rdbuf();
    EXPECT_NE(ss.str().find("viewBox=\"0 0 80 60\""), std::string::npos) << ss.str().substr(0, 300);
    // In pixels: a browser shows the 80×60 image as 80×60 pixels (cairo's default is points).
    EXPECT_NE(ss.str().find("width=\"80px\" height=\"60px\""), std::string::npos)
        << ss.str().substr(0, 300);
    EXPECT_NE(ss.str().find("<path"), std::string::npos);
    EXPECT_NE(ss.str().find("stroke-dasharray"), std::string::npos) << "hidden lines dashed";
    const std::string report = [&] {
        std::ifstream f(dir + "/b.json");
        std::stringstream s;
        s << f.rdbuf();
        return s.str();
    }();
    EXPECT_NE(report.find("\"the output holds lines only\""), std::string::npos)
        << "no raycast for vector output";
    r = test::run_isoink("render " + dir + "/lines.json -o " + dir + "/c.pdf");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_GT(fs::file_size(dir + "/c.pdf"), 500u);
}

TEST(Cli, VectorFiguresHoldTextAndTheRasterWhenAsked) {
    const std::string dir = test::scratch_dir("svg_figure");
    const std::string scene = R"({"volumes": {"s": {"phantom": "torus", "size": 32}},
        "surfaces": [{"volume": "s", "isovalue": 0, "label": "torus"}],
        "annotations": {"legend": true, "title": "A torus", "scale_bar": true},
        "image": {"width": 120, "height": 90, "samples": 1)";
    test::write_text(dir + "/text.json", scene + "}}");
    test::write_text(dir + "/raster.json", scene + R"(, "vector_raster": true}})");
    const auto read = [](const std::string& path) {
        std::ifstream f(path);
        std::stringstream ss;
        ss << f.rdbuf();
        return ss.str();
    };
    // Annotations alone (no lines, nothing raycast): glyphs as text, no image.
    auto r = test::run_isoink("render " + dir + "/text.json -o " + dir + "/a.svg --report " + dir +
                              "/a.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string svg = read(dir + "/a.svg");
    EXPECT_NE(svg.find("<symbol overflow=\"visible\" id=\"glyph"), std::string::npos);
    EXPECT_EQ(svg.find("<image"), std::string::npos);
    EXPECT_NE(read(dir + "/a.json").find("\"the output holds lines only\""), std::string::npos);
    // With the raster: the raycast image embedded beneath the text.
    r = test::run_isoink("render " + dir + "/raster.json -o " + dir + "/b.svg");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    svg = read(dir + "/b.svg");
    EXPECT_NE(svg.find("<image"), std::string::npos);
    EXPECT_LT(svg.find("<image"), svg.rfind("<use"));  // text drawn over the image
    r = test::run_isoink("render " + dir + "/raster.json -o " + dir + "/c.pdf");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(read(dir + "/c.pdf").find("/Font"), std::string::npos);
}

TEST(Cli, CompareLaysOutOneLabelledPanelPerTexture) {
    const std::string dir = test::scratch_dir("compare");
    test::write_text(dir + "/s.json", R"({"volumes": {"s": {"phantom": "torus", "size": 32}},
        "surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.4,
                      "texture": {"type": "strokes", "spacing_mm": 3, "radius_mm": 1}}],
        "image": {"width": 64, "height": 48, "samples": 1}})");
    auto r = test::run_isoink("compare " + dir + "/s.json --textures none,strokes,spots -o " + dir +
                              "/m.png");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto in = OIIO::ImageInput::open(dir + "/m.png");
    ASSERT_TRUE(in);
    // Three panels in a row, each with a label strip above it: wider than three images, taller than
    // one.
    EXPECT_GT(in->spec().width, 3 * 64);
    EXPECT_GT(in->spec().height, 48);
    r = test::run_isoink("compare " + dir + "/s.json --textures none,hatching -o " + dir +
                         "/n.png");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("unknown 'hatching'"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/n.png"));
}

TEST(Cli, ProbeReportsTheTorusCurvaturesAndRejectsBadPoints) {
    const std::string dir = test::scratch_dir("probe");
    ASSERT_EQ(test::run_isoink("phantom torus -o " + dir + "/t.nrrd").exit_code, 0);
    // Outer equator (R + r, 0, 0): k = 1/r and 1/(R + r); inner (0, R − r, 0): 1/r and −1/(R − r).
    test::write_text(dir + "/p.csv", "x,y,z\n25,0,0\n0,11,0\n");
    const auto r = test::run_isoink("probe " + dir + "/t.nrrd --points " + dir +
                                    "/p.csv --kernel bspline3 "
                                    "--quantities k1,k2 -o " +
                                    dir + "/out.csv");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(dir + "/out.csv");
    std::string header, a, b;
    std::getline(in, header);
    std::getline(in, a);
    std::getline(in, b);
    EXPECT_EQ(header, "x,y,z,k1,k2");
    double x, y, z, k1, k2;
    char c;
    std::istringstream(a) >> x >> c >> y >> c >> z >> c >> k1 >> c >> k2;
    EXPECT_NEAR(k1, 1.0 / 7, 2e-3);
    EXPECT_NEAR(k2, 1.0 / 25, 2e-3);
    std::istringstream(b) >> x >> c >> y >> c >> z >> c >> k1 >> c >> k2;
    EXPECT_NEAR(k1, 1.0 / 7, 2e-3);
    EXPECT_NEAR(k2, -1.0 / 11, 2e-3);
    test::write_text(dir + "/bad.csv", "x,y,z\n1,2\n");
    const auto bad = test::run_isoink("probe " + dir + "/t.nrrd --points " + dir + "/bad.csv");
    EXPECT_EQ(bad.exit_code, 1);
    EXPECT_NE(bad.err.find("bad.csv: line 2"), std::string::npos) << bad.err;
    EXPECT_EQ(test::run_isoink("probe " + dir + "/t.nrrd --points " + dir + "/p.csv --kernel cubic")
                  .exit_code,
              2);
}

TEST(Cli, StudyWritesTheErrorAgainstTimeTableAndPlot) {
    const std::string dir = test::scratch_dir("study");
    test::write_text(dir + "/s.json", R"({"volumes": {"s": {"phantom": "torus", "size": 32}},
        "surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.5}],
        "image": {"width": 48, "height": 48, "samples": 1}})");
    const auto r = test::run_isoink(
        "study " + dir + "/s.json --knob samples=1,4,16 --reference samples=64 --repeat 1 -o " +
        dir + "/out");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream csv(dir + "/out/study.csv");
    std::string header, line;
    std::getline(csv, header);
    EXPECT_EQ(header, "samples,seconds,rmse,max_error");
    std::vector<double> errors;
    while (std::getline(csv, line)) {
        std::stringstream s(line);
        std::string value, seconds, rmse;
        std::getline(s, value, ',');
        std::getline(s, seconds, ',');
        std::getline(s, rmse, ',');
        EXPECT_GT(std::stod(seconds), 0.0) << line;
        errors.push_back(std::stod(rmse));
    }
    ASSERT_EQ(errors.size(), 4u);     // three settings and the reference
    EXPECT_GT(errors[0], errors[1]);  // more samples, less aliasing against the 64-sample image
    EXPECT_GT(errors[1], errors[2]);
    EXPECT_EQ(errors[3], 0.0);
    EXPECT_TRUE(fs::exists(dir + "/out/study.md"));
    EXPECT_GT(fs::file_size(dir + "/out/study.png"), 1000u);
    EXPECT_EQ(
        test::run_isoink("study " + dir + "/s.json --knob samples -o " + dir + "/x").exit_code, 2);
    const auto bad =
        test::run_isoink("study " + dir + "/s.json --knob seeding=brute -o " + dir + "/x");
    EXPECT_EQ(bad.exit_code, 1);
    EXPECT_NE(bad.err.find("lines.seeding"), std::string::npos) << bad.err;
}

// The columns of one study.csv, by header name, one vector per row.
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    {
        std::stringstream s(line);
        std::string n;
        while (std::getline(s, n, ',')) names.push_back(n);
    }
    std::vector<std::map<std::string, std::string>> rows;
    while (std::getline(in, line)) {
        std::stringstream s(line);
        std::map<std::string, std::string> row;
        for (const std::string& n : names) std::getline(s, row[n], ',');
        rows.push_back(row);
    }
    return rows;
}

TEST(Cli, StudyMeasuresLineRecallAndCurvatureError) {
    const std::string dir = test::scratch_dir("study_lines");
    test::write_text(dir + "/s.json", R"({"volumes": {"s": {"phantom": "torus", "size": 40}},
        "surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.5, "texture": {"type": "strokes", "spacing_mm": 4}}],
        "image": {"width": 48, "height": 48, "samples": 1},
        "lines": {"suggestive": true, "style": {"hidden": {"omit": false, "dash_px": [2, 2]}}}})");
    auto r = test::run_isoink("study " + dir + "/s.json --knob probes=0,1,400 --repeat 1 -o " +
                              dir + "/probes");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto rows = read_csv(dir + "/probes/study.csv");
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_EQ(std::stod(rows[0].at("recall")), 0.0);  // no probes, no previous frame: nothing found
    EXPECT_EQ(std::stod(rows[2].at("recall")), 1.0);  // enough probes reach every loop of a torus
    for (const auto& row : rows) EXPECT_EQ(std::stod(row.at("precision")), 1.0);
    EXPECT_EQ(std::stod(rows[3].at("recall")), 1.0);  // the reference against itself
    r = test::run_isoink("study " + dir + "/s.json --knob visibility_stride=16,4,1 --repeat 1 -o " +
                         dir + "/stride");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    rows = read_csv(dir + "/stride/study.csv");
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_EQ(std::stod(rows[2].at("mislabelled")), 0.0);  // stride 1 is the reference
    EXPECT_LT(std::stod(rows[0].at("mislabelled")), 0.05);
    r = test::run_isoink("study " + dir +
                         "/s.json --knob kernel=trilinear,bspline3 --repeat 1 -o " + dir +
                         "/kernel");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    rows = read_csv(dir + "/kernel/study.csv");
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_GT(std::stod(rows[0].at("k1_rel_error")), 0.0);
    EXPECT_LT(std::stod(rows[0].at("k1_rel_error")), 0.5);
    EXPECT_GT(std::stod(rows[0].at("e1_angle_deg")), 0.0);
    EXPECT_EQ(std::stod(rows[1].at("k1_rel_error")), 0.0);
    EXPECT_LT(std::stod(rows[1].at("e1_angle_deg")), 1e-9);
}

TEST(Cli, AnimationsWriteNumberedFramesAndReportRecallPerFrame) {
    const std::string dir = test::scratch_dir("anim");
    test::write_text(dir + "/anim.json", R"({"volumes": {"s": {"phantom": "torus", "size": 40}},
        "surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.4}],
        "image": {"width": 48, "height": 40, "samples": 1},
        "lines": {"suggestive": true, "recall": true},
        "animation": {"frames": 5, "camera": {"azimuth_deg": [0, 40]}, "surfaces": [{"isovalue": [-1, 1]}]},
        "output": "f_%02d.png"})");
    auto r =
        test::run_isoink("render " + dir + "/anim.json --frames 1:3 --report " + dir + "/r.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/f_00.png"));
    for (const char* f : {"/f_01.png", "/f_02.png", "/f_03.png"})
        EXPECT_TRUE(fs::exists(dir + f)) << f;
    EXPECT_FALSE(fs::exists(dir + "/f_04.png"));
    std::ifstream in(dir + "/r.json");
    const nlohmann::json report = nlohmann::json::parse(in);
    const auto& frames = report.at("frames");
    ASSERT_EQ(frames.size(), 3u);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const auto& f = frames[i];
        EXPECT_EQ(f.at("index").get<int>(), int(i) + 1);
        const double recall = f.at("recall").get<double>();
        EXPECT_GE(recall, i == 0 ? 1.0 : 0.9)
            << "frame " << i + 1;  // the first frame is brute force
        EXPECT_LE(recall, 1.0);
        EXPECT_GT(f.at("reference_segments").get<int>(), 0);
        EXPECT_GE(f.at("reference_seconds").get<double>(), 0.0);
    }
    EXPECT_EQ(report.at("stages")[0].at("name"), "load");  // volumes loaded once, before the frames
    r = test::run_isoink("render " + dir + "/anim.json --frames 3:9");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--frames 3:9"), std::string::npos) << r.err;
    r = test::run_isoink("render " + dir + "/anim.json -o " + dir + "/still.png");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("frame number"), std::string::npos) << r.err;
}

// OpenImageIO (some 260 shared libraries) is loaded only by commands that read or write an EXR or
// TIFF (or draw a figure's text): with its module made unfindable, info, phantom, a render to SVG
// and one to PNG (libpng) still work, and a render to EXR fails naming the module and writes
// nothing.
TEST(Cli, ImageLibrariesLoadOnlyForRasterImages) {
#ifdef ISOINK_IMAGE_MODULE_LINKED
    GTEST_SKIP() << "sanitizer build: the image module is linked into the program";
#endif
    const std::string dir = test::scratch_dir("lazyio");
    ASSERT_EQ(test::run_isoink("phantom sphere -p size=16 --raw -o " + dir + "/s.nrrd").exit_code,
              0);
    const std::string quick =
        "render --volume " + dir + "/s.nrrd --iso 0 --set image.width=64 --set image.height=64 ";
    setenv("ISOINK_IMAGE_MODULE", (dir + "/missing.so").c_str(), 1);
    const auto info = test::run_isoink("info " + dir + "/s.nrrd");
    const auto svg =
        test::run_isoink(quick + "--set image.vector_raster=true -o " + dir + "/a.svg");
    const auto png = test::run_isoink(quick + "-o " + dir + "/a.png");
    const auto exr = test::run_isoink(quick + "-o " + dir + "/a.exr");
    unsetenv("ISOINK_IMAGE_MODULE");
    EXPECT_EQ(info.exit_code, 0) << info.err;
    EXPECT_EQ(svg.exit_code, 0) << svg.err;
    EXPECT_TRUE(std::filesystem::exists(dir + "/a.svg"));
    EXPECT_EQ(png.exit_code, 0) << png.err;
    EXPECT_EQ(exr.exit_code, 1);
    EXPECT_NE(exr.err.find("libisoink_image_io.so"), std::string::npos) << exr.err;
    EXPECT_NE(exr.err.find("missing.so"), std::string::npos) << exr.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/a.exr"));
    // Found again, the same render writes its EXR, and its pixels are the PNG's.
    EXPECT_EQ(test::run_isoink(quick + "-o " + dir + "/a.exr").exit_code, 0);
    EXPECT_TRUE(std::filesystem::exists(dir + "/a.exr"));
    auto in = OIIO::ImageInput::open(dir + "/a.png");
    ASSERT_TRUE(in);
    ASSERT_EQ(in->spec().width, 64);
    ASSERT_EQ(in->spec().nchannels, 4);
    std::vector<unsigned char> pixels(64 * 64 * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, pixels.data()));
    const Film film = read_exr(dir + "/a.exr");
    double worst = 0.0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const fvec4 d = display_pixel(film.rgba(x, y));
            for (int c = 0; c < 4; ++c)
                worst = std::max(worst, std::abs(pixels[(y * 64 + x) * 4 + c] / 255.0 - d[c]));
        }
    EXPECT_LE(worst, 0.5 / 255 + 1e-6);
}

}  // namespace
}  // namespace isoink
