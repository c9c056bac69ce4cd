// A sheet of views (`isoink figure --views`, the scene's "sheet"): one page, one legend, a marker
// per panel, one scale. The layout against brute force over equal grids; the page against what
// it must show — every panel at the same mm per pixel, a scale bar as long as it says at that
// scale, nothing under the legend or cut at a panel's edge, each marker's axes as its view sees
// them — and the command line against its written scene, bit for bit.
#include "figure/figure_scene.h"
#include "io/annotations.h"
#include "pipeline/figure_framing.h"
#include "pipeline/view_sheet.h"
#include "plan_folder.h"
#include "scene/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

namespace isoink {
namespace {

namespace fs = std::filesystem;
using Rect = AnnotationLayout::Rect;

bool overlap(const Rect& a, const Rect& b) {
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

bool inside(const Rect& r, const Rect& outer) {
    return r.x >= outer.x - 1e-9 && r.y >= outer.y - 1e-9 &&
           r.x + r.w <= outer.x + outer.w + 1e-9 && r.y + r.h <= outer.y + outer.h + 1e-9;
}

// A panel's annotations as a sheet draws them: a heading and an orientation marker.
Annotations panel_marks(double font) {
    Annotations a;
    a.font_px = font;
    a.title = "Superior";
    a.orientation = true;
    a.orientation_note = "HFS";
    return a;
}

TEST(FigureSheet, TheLayoutShowsEveryPanelAtOneScaleNoSmallerThanTheBestEqualGrid) {
    // Contents of unlike shapes (mm): wide, tall, square, very wide, tiny.
    const std::vector<vec2> lo{{-180, -70}, {-50, -120}, {-90, -90}, {-210, -40}, {-5, -5}};
    const std::vector<vec2> hi{{180, 60}, {50, 110}, {90, 90}, {210, 45}, {5, 5}};
    const double gap = 10;
    for (const Rect grid : {Rect{20, 60, 1400, 1000}, Rect{0, 0, 600, 1500}, Rect{5, 5, 900, 300}})
        for (std::size_t n = 1; n <= lo.size(); ++n) {
            SCOPED_TRACE(testing::Message()
                         << "grid " << grid.w << "×" << grid.h << ", " << n << " panels");
            const std::vector<vec2> l(lo.begin(), lo.begin() + long(n));
            const std::vector<vec2> h(hi.begin(), hi.begin() + long(n));
            const auto boxes = [&](int w, int h, std::size_t) {
                return annotation_boxes(panel_marks(18), w, h);
            };
            const SheetLayout s = layout_sheet(grid, l, h, boxes, gap, 0);
            ASSERT_EQ(s.panels.size(), n);
            ASSERT_GT(s.pixels_per_mm, 0.0);
            for (std::size_t i = 0; i < n; ++i) {
                EXPECT_TRUE(inside(s.panels[i], grid)) << "panel " << i;
                for (std::size_t j = 0; j < i; ++j)
                    EXPECT_FALSE(overlap(s.panels[i], s.panels[j])) << i << " meets " << j;
                // Every content fits its panel at the common scale.
                const Rect& r = s.panels[i];
                EXPECT_GE(content_scale(l[i], h[i], boxes(int(r.w), int(r.h), i)),
                          s.pixels_per_mm * (1.0 - 1e-12));
            }
            // Brute force: equal panels for every column count; the layout does no worse.
            double best = 0.0;
            for (std::size_t c = 1; c <= n; ++c) {
                const std::size_t rows = (n + c - 1) / c;
                const int pw = int((grid.w - double(c - 1) * gap) / double(c));
                const int ph = int((grid.h - double(rows - 1) * gap) / double(rows));
                double scale = 1e300;
                for (std::size_t i = 0; i < n; ++i)
                    scale = std::min(scale, content_scale(l[i], h[i], boxes(pw, ph, i)));
                best = std::max(best, scale);
            }
            EXPECT_GE(s.pixels_per_mm, best * (1.0 - 1e-9));
            std::printf("%4.0f×%-4.0f %zu panels: %d×%d, %.4f px/mm (equal grids: %.4f)\n", grid.w,
                        grid.h, n, s.columns, s.rows, s.pixels_per_mm, best);
        }
    // A column count given is kept.
    const auto boxes = [&](int w, int h, std::size_t) {
        return annotation_boxes(panel_marks(18), w, h);
    };
    const SheetLayout one = layout_sheet(Rect{0, 0, 1400, 1000}, lo, hi, boxes, gap, 1);
    EXPECT_EQ(one.columns, 1);
    EXPECT_EQ(one.rows, 5);
}

// The figure's scene for a sheet of `views` on a small page.
Scene sheet_scene(const std::string& dir, const std::vector<std::string>& views, int w, int h) {
    FigureOptions o;
    o.folder = dir;
    o.views = views;
    o.width = w;
    o.height = h;
    o.samples = 1;
    return parse_scene(figure_scene(o).doc, "figure", dir);
}

TEST(FigureSheet, FourViewsShareOneScaleOneLegendAndOneScaleBar) {
    const std::string dir = test::export_folder(40.0);
    const Scene scene = sheet_scene(dir, {"anterior", "left", "superior", "oblique"}, 960, 720);
    Report report;
    const SheetProducts sheet = render_sheet(scene, report, {});
    AnnotationLayout page;
    const Film film = sheet_film(sheet, &page);
    ASSERT_EQ(sheet.panels.size(), 4u);
    ASSERT_GT(sheet.pixels_per_mm, 0.0);
    EXPECT_EQ(film.width(), 960);
    EXPECT_EQ(film.height(), 720);
    // One scale: every panel's camera at the sheet's mm per pixel.
    for (const SheetPanel& p : sheet.panels) {
        SCOPED_TRACE(p.view);
        EXPECT_NEAR(p.products.camera.pixels_per_mm(), sheet.pixels_per_mm,
                    1e-9 * sheet.pixels_per_mm);
        EXPECT_EQ(p.products.camera.spec().projection, Projection::orthographic);
        // Nothing cut off: no content on the panel's edge.
        const Film& f = p.products.film;
        int edge = 0;
        for (int x = 0; x < f.width(); ++x)
            edge += (f.surface_id(x, 0) >= 0) + (f.surface_id(x, f.height() - 1) >= 0);
        for (int y = 0; y < f.height(); ++y)
            edge += (f.surface_id(0, y) >= 0) + (f.surface_id(f.width() - 1, y) >= 0);
        EXPECT_EQ(edge, 0);
        ASSERT_TRUE(p.products.annotations);
        EXPECT_TRUE(p.products.annotations->legend.empty()) << "the page has the one legend";
        EXPECT_FALSE(p.products.annotations->scale_bar);
    }
    // One legend, on the page, beside the panels.
    ASSERT_FALSE(page.swatches.empty());
    for (const Rect& sw : page.swatches)
        for (const SheetPanel& p : sheet.panels) EXPECT_FALSE(overlap(sw, p.rect)) << p.view;
    // One scale bar, as long as it says at that scale, drawn where no panel is.
    ASSERT_GT(page.bar_mm, 0.0);
    const double len = glm::length(page.bar_to - page.bar_from);
    EXPECT_NEAR(len, page.bar_mm * sheet.pixels_per_mm, 1e-6);
    const Rect bar{page.bar_from.x, page.bar_from.y - 1, len, 2};
    for (const SheetPanel& p : sheet.panels) EXPECT_FALSE(overlap(bar, p.rect)) << p.view;
    // Measured in the image: the run of dark pixels along the bar's middle row.
    const int row = int(std::floor(page.bar_from.y));
    int dark = 0;
    for (int x = 0; x < film.width(); ++x) {
        const fvec4 c = film.rgba(x, row);
        dark += c.r < 0.05f && c.g < 0.05f && c.b < 0.05f && x > page.bar_from.x - 3 &&
                x < page.bar_to.x + 3;
    }
    EXPECT_NEAR(dark, len, 1.5) << "dark pixels along the bar";
    std::printf("%d × %d panels at %.4f mm/px; bar %g mm = %.1f px (%d dark)\n", sheet.columns,
                sheet.rows, 1.0 / sheet.pixels_per_mm, page.bar_mm, len, dark);
    // A marker per panel, its axes as the panel's view sees them (DESIGN.md "Figures", LPS).
    std::map<std::string, std::map<std::string, vec2>> labels;
    for (const SheetPanel& p : sheet.panels)
        for (const AnnotationLayout::Label& l : p.products.annotation_layout.axis_labels)
            labels[p.view][l.text] = l.at;
    EXPECT_LT(labels["anterior"]["R"].x, labels["anterior"]["L"].x);
    EXPECT_LT(labels["anterior"]["S"].y, labels["anterior"]["I"].y);
    EXPECT_LT(labels["left"]["A"].x, labels["left"]["P"].x);
    EXPECT_LT(labels["superior"]["A"].y, labels["superior"]["P"].y);
    EXPECT_EQ(labels["oblique"].size(), 6u);
    // The strokes, the same size in mm at one scale, are built once for the four panels.
    const json& panels = report.extra()["sheet"]["panels"];
    ASSERT_EQ(panels.size(), 4u);
    for (std::size_t i = 0; i < panels.size(); ++i)
        for (const json& st : panels[i]["stages"])
            if (st["name"] == "centres")
                EXPECT_EQ(st.value("reused", false), i > 0) << panels[i]["view"];
}

TEST(FigureSheet, TheCommandLineSheetIsItsWrittenSceneBitForBitAtAnyThreadCount) {
    const std::string dir = test::export_folder(40.0);
    const std::string out = test::scratch_dir("sheet");
    const std::string common = " figure '" + dir +
                               "' --views anterior,superior,left --width 720 --height 420 "
                               "--samples 1 -q";
    const test::CommandResult a =
        test::run_isoink(common + " -o '" + out + "/a.png' --write-scene '" + out +
                         "/s.json' --report '" + out + "/r.json'");
    ASSERT_EQ(a.exit_code, 0) << a.err;
    const json r = json::parse(test::read_file(out + "/r.json"));
    EXPECT_EQ(r["sheet"]["panels"].size(), 3u);
    const test::CommandResult b =
        test::run_isoink("render '" + out + "/s.json' -o '" + out + "/b.png' -q --threads 1");
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(test::read_file(out + "/a.png"), test::read_file(out + "/b.png"));
    // Vector: each panel's image embedded once, beneath vector lines and text.
    const test::CommandResult c = test::run_isoink(common + " -o '" + out + "/a.svg'");
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const std::string svg = test::read_file(out + "/a.svg");
    std::size_t images = 0;
    for (std::size_t at = 0; (at = svg.find("<image", at)) != std::string::npos; ++at) ++images;
    EXPECT_EQ(images, 3u);
    const test::CommandResult d = test::run_isoink(common + " -o '" + out + "/a.pdf'");
    ASSERT_EQ(d.exit_code, 0) << d.err;
    EXPECT_EQ(test::read_file(out + "/a.pdf").rfind("%PDF", 0), 0u);
}

TEST(FigureSheet, BadSheetsAreClearErrorsAndWriteNothing) {
    const std::string dir = test::export_folder(40.0);
    const std::string out = test::scratch_dir("sheet_bad");
    const test::CommandResult a =
        test::run_isoink("figure '" + dir + "' --views anterior,sideways -o '" + out + "/a.png'");
    EXPECT_NE(a.exit_code, 0);
    EXPECT_NE(a.err.find("sideways"), std::string::npos) << a.err;
    const test::CommandResult b = test::run_isoink(
        "figure '" + dir + "' --view left --views anterior -o '" + out + "/b.png'");
    EXPECT_NE(b.exit_code, 0);
    EXPECT_NE(b.err.find("--view"), std::string::npos) << b.err;
    // A scene's sheet needs an orthographic camera, and known view names.
    FigureOptions o;
    o.folder = dir;
    o.views = {"anterior", "left"};
    json doc = figure_scene(o).doc;
    doc["camera"]["projection"] = "perspective";
    try {
        parse_scene(doc, "s.json", dir);
        ADD_FAILURE() << "a perspective sheet parsed";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("sheet.views"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("orthographic"), std::string::npos) << e.what();
    }
    doc = figure_scene(o).doc;
    doc["sheet"]["views"] = {"anterior", "sideways"};
    try {
        parse_scene(doc, "s.json", dir);
        ADD_FAILURE() << "an unknown view parsed";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("sheet.views[1]"), std::string::npos) << e.what();
    }
    // Sixteen panels on a 100 × 80 page: no room, no output.
    doc = figure_scene(o).doc;
    doc["sheet"]["views"] = json::array();
    for (int i = 0; i < 16; ++i) doc["sheet"]["views"].push_back("anterior");
    doc["image"]["width"] = 100;
    doc["image"]["height"] = 80;
    test::write_text(out + "/tiny.json", doc.dump());
    const test::CommandResult c =
        test::run_isoink("render '" + out + "/tiny.json' -o '" + out + "/tiny.png'");
    EXPECT_NE(c.exit_code, 0);
    EXPECT_NE(c.err.find("leaves no room"), std::string::npos) << c.err;
    EXPECT_FALSE(fs::exists(out + "/tiny.png"));
}

}  // namespace
}  // namespace isoink
