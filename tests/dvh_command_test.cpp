// `isoink dvh` on plan folders the tests write (tests/plan_folder.h): the JSON a plan review
// reads, its numbers against the library's on the same volumes, the CSV and the plot, and the
// odd inputs a clinic's export has — a name that matches no ROI, no structure set, no
// prescription, a ROI partly outside the dose grid.
#include "io/image_reader.h"
#include "plan_folder.h"
#include "render/film.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

namespace isoink {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

TEST(DvhCommand, APlanFoldersStatisticsCurvesAndPlot) {
    const std::string dir = test::export_folder(40.0);
    const std::string out = test::scratch_dir("dvh");
    const test::CommandResult r =
        test::run_isoink("dvh '" + dir + "' --json '" + out + "/d.json' --csv '" + out +
                         "/d.csv' -o '" + out + "/d.png'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(test::read_file(out + "/d.json"));
    EXPECT_DOUBLE_EQ(j["prescription_gy"].get<double>(), 40.0);
    const json* ptv = nullptr;
    for (const json& roi : j["rois"])
        if (roi["name"] == "PTV") ptv = &roi;
    ASSERT_TRUE(ptv) << j.dump(1);
    for (const char* key :
         {"volume_cc", "min_gy", "mean_gy", "max_gy", "D98_gy", "D95_gy", "D50_gy", "D2_gy",
          "V95_pct", "V100_pct", "coverage_pct", "paddick_ci", "homogeneity_index"})
        EXPECT_TRUE(ptv->contains(key)) << key;
    const json& p = *ptv;
    // Ordered as doses are: min ≤ D98 ≤ D95 ≤ D50 ≤ D2 ≤ max, the mean between min and max.
    EXPECT_LE(p["min_gy"].get<double>(), p["D98_gy"].get<double>());
    EXPECT_LE(p["D98_gy"].get<double>(), p["D95_gy"].get<double>());
    EXPECT_LE(p["D95_gy"].get<double>(), p["D50_gy"].get<double>());
    EXPECT_LE(p["D50_gy"].get<double>(), p["D2_gy"].get<double>());
    EXPECT_LE(p["D2_gy"].get<double>(), p["max_gy"].get<double>());
    // The PTV: a sphere of 9 mm drawn as 48-gons on five 3 mm planes; reconstructed from them
    // (docs/structures.md) it comes within 3 % of the sphere.
    const double cc = p["volume_cc"].get<double>();
    EXPECT_NEAR(cc, 4.0 / 3.0 * M_PI * 729.0 / 1000.0, 0.03 * 3.054);
    EXPECT_NEAR(p["coverage_pct"].get<double>(), 100.0, 1e-9);
    const double hi = p["homogeneity_index"].get<double>();
    EXPECT_NEAR(hi,
                (p["D2_gy"].get<double>() - p["D98_gy"].get<double>()) / p["D50_gy"].get<double>(),
                1e-9);
    // The curves: every ROI from 100 % at 0 Gy down to 0 above its maximum.
    const std::string csv = test::read_file(out + "/d.csv");
    EXPECT_EQ(csv.rfind("plan,roi,dose_gy,dose_pct,volume_pct,volume_cc\n", 0), 0u);
    EXPECT_NE(csv.find(",\"PTV\",0,0,100,"), std::string::npos);
    EXPECT_EQ(test::read_file(out + "/d.png").rfind("\x89PNG", 0), 0u);
    // Only the ROIs asked for (any case, globs).
    const test::CommandResult s =
        test::run_isoink("dvh '" + dir + "' --rois ptv --json '" + out + "/p.json'");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    EXPECT_EQ(json::parse(test::read_file(out + "/p.json"))["rois"].size(), 1u);
}

TEST(DvhCommand, OddInputsAreClearMessages) {
    const std::string dir = test::export_folder(40.0);
    const std::string out = test::scratch_dir("dvh_bad");
    const test::CommandResult a =
        test::run_isoink("dvh '" + dir + "' --rois NoSuchRoi --json '" + out + "/a.json'");
    EXPECT_NE(a.exit_code, 0);
    EXPECT_NE(a.err.find("NoSuchRoi"), std::string::npos) << a.err;
    EXPECT_NE(a.err.find("PTV"), std::string::npos) << "the names there are: " << a.err;
    EXPECT_FALSE(fs::exists(out + "/a.json"));
    // No structure set in the folder.
    const std::string bare = test::scratch_dir("dvh_bare");
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file()) {
            const std::string text = test::read_file(e.path().string());
            if (text.find("RTSTRUCT") == std::string::npos)
                fs::copy_file(e.path(), fs::path(bare) / e.path().filename());
        }
    const test::CommandResult b = test::run_isoink("dvh '" + bare + "' -q");
    EXPECT_NE(b.exit_code, 0);
    EXPECT_NE(b.err.find("Structure Set"), std::string::npos) << b.err;
    // A plan that states no prescription: Gy only, no V95, and said so.
    const std::string norx = test::export_folder(0.0);
    const test::CommandResult c =
        test::run_isoink("dvh '" + norx + "' --json '" + out + "/c.json'");
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const json j = json::parse(test::read_file(out + "/c.json"));
    EXPECT_TRUE(j["prescription_gy"].is_null());
    EXPECT_TRUE(j["rois"][0]["V95_pct"].is_null());
    EXPECT_NE(c.err.find("no prescription"), std::string::npos) << c.err;
    // A ROI declared without contours: named in a warning, the others histogrammed; asked for by
    // name, a clear error.
    const std::string empty = test::scratch_dir("dvh_empty_roi");
    test::write_rt_dose(empty + "/d.dcm", test::grid, test::dose_gy, 0.001,
                        {"", "", test::frame, "", ""});
    test::write_structure_set(empty + "/s.dcm", {test::ptv(), {"Marker", "MARKER", {0, 0, 255}}},
                              {"", "", test::frame, "", ""});
    const test::CommandResult e =
        test::run_isoink("dvh '" + empty + "' --prescription-gy 40 --json '" + out + "/e.json'");
    ASSERT_EQ(e.exit_code, 0) << e.err;
    EXPECT_NE(e.err.find("Marker"), std::string::npos) << e.err;
    EXPECT_NE(e.err.find("without contours"), std::string::npos) << e.err;
    EXPECT_EQ(json::parse(test::read_file(out + "/e.json"))["rois"].size(), 1u);
    const test::CommandResult em = test::run_isoink("dvh '" + empty +
                                                    "' --prescription-gy 40 --rois Marker "
                                                    "--json '" +
                                                    out + "/em.json'");
    EXPECT_NE(em.exit_code, 0);
    EXPECT_NE(em.err.find("Marker"), std::string::npos) << em.err;
    EXPECT_FALSE(fs::exists(out + "/em.json"));
    // A structure set in another Frame of Reference than the dose's: refused, both UIDs named.
    const std::string frames = test::scratch_dir("dvh_frames");
    test::write_rt_dose(frames + "/d.dcm", test::grid, test::dose_gy, 0.001,
                        {"", "", test::frame, "", ""});
    test::write_structure_set(frames + "/s.dcm", {test::ptv()},
                              {"", "", test::other_frame, "", ""});
    const test::CommandResult f =
        test::run_isoink("dvh '" + frames + "' --prescription-gy 40 --json '" + out + "/f.json'");
    EXPECT_NE(f.exit_code, 0);
    EXPECT_NE(f.err.find(test::other_frame), std::string::npos) << f.err;
    EXPECT_NE(f.err.find(test::frame), std::string::npos) << f.err;
    EXPECT_FALSE(fs::exists(out + "/f.json"));
    // An unknown flag value, a bad output format.
    const test::CommandResult d = test::run_isoink("dvh '" + dir + "' -o '" + out + "/d.gif'");
    EXPECT_NE(d.exit_code, 0);
    EXPECT_FALSE(fs::exists(out + "/d.gif"));
}

// `isoink figure --dvh`: the view exactly as `isoink figure` draws it, the plot beside it.
TEST(DvhCommand, TheFiguresDvhStandsBesideTheUnchangedView) {
    const std::string dir = test::export_folder(40.0);
    const std::string out = test::scratch_dir("figure_dvh");
    const std::string size = " --width 320 --height 240 --samples 1 -q";
    ASSERT_EQ(test::run_isoink("figure '" + dir + "' -o '" + out + "/view.exr'" + size).exit_code,
              0);
    const test::CommandResult r =
        test::run_isoink("figure '" + dir + "' --dvh -o '" + out + "/page.exr' --report '" + out +
                         "/r.json'" + size);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Film view = read_exr(out + "/view.exr"), page = read_exr(out + "/page.exr");
    ASSERT_EQ(page.height(), 240);
    ASSERT_EQ(page.width(), 320 + 264);  // the plot 1.1 × as wide as the page is tall
    int differ = 0, dark = 0;
    for (int y = 0; y < 240; ++y) {
        for (int x = 0; x < 320; ++x) differ += !(page.rgba(x, y) == view.rgba(x, y));
        for (int x = 320; x < page.width(); ++x) dark += page.rgba(x, y).r < 0.2f;
    }
    EXPECT_EQ(differ, 0) << "the view is the figure's, bit for bit";
    EXPECT_GT(dark, 500) << "the plot's axes, curves and text";
    const json j = json::parse(test::read_file(out + "/r.json"));
    EXPECT_FALSE(j["dvh"]["rois"].empty());
    // A vector page; and --dvh with --views is refused.
    EXPECT_EQ(
        test::run_isoink("figure '" + dir + "' --dvh -o '" + out + "/page.pdf'" + size).exit_code,
        0);
    EXPECT_EQ(test::read_file(out + "/page.pdf").rfind("%PDF", 0), 0u);
    const test::CommandResult v =
        test::run_isoink("figure '" + dir + "' --dvh --views anterior -o '" + out + "/x.png'");
    EXPECT_NE(v.exit_code, 0);
    EXPECT_FALSE(fs::exists(out + "/x.png"));
}

// A batch job may ask for the DVH beside its image: the numbers `isoink dvh` gives its scene.
TEST(DvhCommand, ABatchJobWritesTheDvhBesideItsImage) {
    const std::string dir = test::export_folder(40.0);
    const std::string out = test::scratch_dir("batch_dvh");
    ASSERT_EQ(test::run_isoink("figure '" + dir +
                               "' --width 160 --height 120 --samples 1 -q "
                               "--write-scene '" +
                               out + "/s.json' -o '" + out + "/f.png'")
                  .exit_code,
              0);
    test::write_text(out + "/m.jsonl",
                     "{\"scene\": \"s.json\", \"output\": \"a.png\", \"dvh\": \"a_dvh.json\"}\n"
                     "{\"scene\": \"s.json\", \"set\": {\"camera.view\": \"left\"}, \"output\": "
                     "\"b.png\"}\n");
    const test::CommandResult b = test::run_isoink("batch '" + out + "/m.jsonl' -q");
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_TRUE(fs::exists(out + "/a.png") && fs::exists(out + "/b.png"));
    EXPECT_FALSE(fs::exists(out + "/b_dvh.json"));
    ASSERT_EQ(test::run_isoink("dvh '" + out + "/s.json' --json '" + out + "/d.json' -q").exit_code,
              0);
    const json batch = json::parse(test::read_file(out + "/a_dvh.json"));
    const json direct = json::parse(test::read_file(out + "/d.json"));
    ASSERT_EQ(batch["rois"].size(), direct["rois"].size());
    for (std::size_t i = 0; i < batch["rois"].size(); ++i)
        for (const char* key : {"name", "volume_cc", "mean_gy", "D95_gy", "D2_gy"})
            EXPECT_EQ(batch["rois"][i][key], direct["rois"][i][key]) << key;
    // Resumed: nothing to do while the DVH is there; without it the job runs again.
    const auto resumed = [&] {
        const test::CommandResult r = test::run_isoink("batch '" + out +
                                                       "/m.jsonl' --resume -q "
                                                       "--summary '" +
                                                       out + "/sum.json'");
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return json::parse(test::read_file(out + "/sum.json"));
    };
    EXPECT_EQ(resumed()["skipped"], 2);
    fs::remove(out + "/a_dvh.json");
    const json again = resumed();
    EXPECT_EQ(again["done"], 1);
    EXPECT_EQ(again["skipped"], 1);
    EXPECT_TRUE(fs::exists(out + "/a_dvh.json"));
}

// `isoink compare A --with B --dvh`: both plans' DVHs on a last panel, each plan's numbers its
// own. Plan B's dose is plan A's × 0.9 over the same ROIs, so its every dose statistic is 0.9 ×
// A's (to the stored doses' 1 mGy steps) and its volumes are A's.
TEST(DvhCommand, CompareOverlaysTwoPlansDvhs) {
    const std::string a = test::export_folder(40.0), b = test::export_folder(40.0, 0.9);
    const std::string out = test::scratch_dir("compare_dvh");
    const std::string size = " --width 240 --height 180 --samples 1 -q";
    for (const auto& [dir, name] : {std::pair{a, "a"}, std::pair{b, "b"}})
        ASSERT_EQ(test::run_isoink("figure '" + dir + "' --write-scene '" + out + "/" + name +
                                   ".json' -o '" + out + "/" + name + ".png'" + size)
                      .exit_code,
                  0);
    const test::CommandResult r =
        test::run_isoink("compare '" + out + "/a.json' --with '" + out + "/b.json' --dvh -o '" +
                         out + "/m.png' --report '" + out + "/r.json' -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json dvh = json::parse(test::read_file(out + "/r.json"))["dvh"];
    ASSERT_EQ(dvh["plans"].size(), 2u) << dvh.dump(1);
    const json &pa = dvh["plans"][0], &pb = dvh["plans"][1];
    EXPECT_NE(pa["label"], pb["label"]) << "each plan known by its panel";
    ASSERT_EQ(pa["rois"].size(), pb["rois"].size());
    for (std::size_t i = 0; i < pa["rois"].size(); ++i) {
        const json &ra = pa["rois"][i], &rb = pb["rois"][i];
        EXPECT_EQ(ra["name"], rb["name"]);
        EXPECT_DOUBLE_EQ(ra["volume_cc"].get<double>(), rb["volume_cc"].get<double>());
        for (const char* key : {"mean_gy", "D98_gy", "D95_gy", "D50_gy", "D2_gy", "max_gy"})
            EXPECT_NEAR(rb[key].get<double>(), 0.9 * ra[key].get<double>(), 0.003)
                << ra["name"] << " " << key;
    }
    // Plan A's numbers are what `isoink dvh` gives its scene.
    ASSERT_EQ(test::run_isoink("dvh '" + out + "/a.json' --json '" + out + "/d.json' -q").exit_code,
              0);
    const json direct = json::parse(test::read_file(out + "/d.json"));
    for (std::size_t i = 0; i < direct["rois"].size(); ++i)
        for (const char* key : {"name", "volume_cc", "mean_gy", "D95_gy", "D2_gy"})
            EXPECT_EQ(pa["rois"][i][key], direct["rois"][i][key]) << key;
    // Three panels in a row: the two views and the plot, whose axes and curves are dark.
    auto in = OIIO::ImageInput::open(out + "/m.png");
    ASSERT_TRUE(in);
    const int W = in->spec().width, H = in->spec().height, C = in->spec().nchannels;
    EXPECT_GT(W, 3 * 240);
    std::vector<unsigned char> px(std::size_t(W) * H * C);
    ASSERT_TRUE(in->read_image(OIIO::TypeDesc::UINT8, px.data()));
    int dark = 0;
    for (int y = 0; y < H; ++y)
        for (int x = W - 240; x < W; ++x) dark += px[(std::size_t(y) * W + x) * C] < 50;
    EXPECT_GT(dark, 300) << "the plot's axes, curves and text";
    // --dvh without a second plan, and --rois without --dvh, are refused before any output.
    for (const std::string& bad :
         {std::string(" --dvh"), std::string(" --with '" + out + "/b.json' --rois PTV")}) {
        const test::CommandResult e =
            test::run_isoink("compare '" + out + "/a.json'" + bad + " -o '" + out + "/x.png' -q");
        EXPECT_NE(e.exit_code, 0) << bad;
        EXPECT_NE(e.err.find("--"), std::string::npos) << e.err;
        EXPECT_FALSE(fs::exists(out + "/x.png")) << bad;
    }
}

}  // namespace
}  // namespace isoink
