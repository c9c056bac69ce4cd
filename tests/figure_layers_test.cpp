// Figure layers on DICOM files the tests write (so every answer is known): a ROI's display colour
// is the colour its surface shows, the legend's swatches are the surfaces' colours, the patient's
// left is on the image's right in an anterior view and so is the L label, the scale bar is as
// long as it says to a pixel, and a CT plane's pixel is the windowed trilinear CT value.
#include "core/color.h"
#include "core/error.h"
#include "dicom_writer.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>

namespace isoink {
namespace {

// HU of the test CT: smooth, and not trilinear, so interpolation is tested.
double ct_hu(const vec3& p) {
    return 300.0 * std::sin(p.x / 9.0) * std::cos(p.y / 7.0) + 4.0 * p.z;
}
double dose_gy(const vec3& p) { return 60.0 * std::exp(-glm::dot(p, p) / (2.0 * 15.0 * 15.0)); }

const test::DicomGrid grid{ivec3(48, 40, 30), vec3(2.0, 2.0, 2.5), vec3(-48.0, -40.0, -37.5)};
const vec3 isocentre(2.0, -4.0, 1.25);

// One patient folder for every test: CT, dose, plan (50 Gy), and a structure set with a PTV at
// the centre, an organ on the patient's left (+x) and a ROI declared without contours.
const std::string& patient() {
    static const std::string dir = [] {
        const std::string d = test::scratch_dir("figure_patient");
        test::write_ct_series(d + "/CT", grid, ct_hu);
        test::write_rt_dose(d + "/dose.dcm", grid, dose_gy, 0.001);
        test::write_rt_plan(d + "/plan.dcm", 50.0, isocentre);
        test::TestRoi ptv{
            "PTV", "PTV", {255, 40, 40}, true, test::circle_stack(vec3(0.0), 10.0, -20.0, 2.5, 17)};
        test::TestRoi left{"LeftMarker",
                           "ORGAN",
                           {40, 180, 220},
                           true,
                           test::circle_stack(vec3(25.0, 0.0, 0.0), 8.0, -20.0, 2.5, 17)};
        test::TestRoi empty{"Empty", "ORGAN", {0, 0, 0}, false, {}};
        test::write_structure_set(d + "/rs.dcm", {ptv, left, empty});
        return d;
    }();
    return dir;
}

struct Rendered {
    Scene scene;
    RenderProducts products;
    json report;
};

Rendered render_json(const std::string& text) {
    Scene scene = parse_scene(parse_scene_text(text, "test"), "test", patient());
    Report report;
    RenderProducts products = render_products(scene, report);
    return Rendered{std::move(scene), std::move(products), report.to_json()};
}

const char* flat_shading =
    R"("shading": {"ambient": 1, "diffuse": 0, "specular": 0, "headlight": 0})";

// The mean image position of the pixels whose nearest layer is `id`.
vec2 centroid(const Film& film, int id, int* count = nullptr) {
    vec2 sum(0.0);
    int n = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x)
            if (int(film.surface_id(x, y)) == id) {
                sum += vec2(x + 0.5, y + 0.5);
                ++n;
            }
    if (count) *count = n;
    return n ? sum / double(n) : vec2(-1.0);
}

double srgb_of(float linear) { return linear_to_srgb(std::clamp(double(linear), 0.0, 1.0)); }

TEST(FigureLayers, RoiDisplayColourIsTheColourItsSurfaceShows) {
    const Rendered r = render_json(std::string(R"({
        "volumes": {"dose": {"dicom_dose": "dose.dcm"}},
        "structures": {"file": "rs.dcm", "rois": ["ptv", "Left*"], "spacing_mm": 1,
                       "outlines": false, "style": {"LeftMarker": {"opacity": 1}}},
        "camera": {"view": "anterior", "projection": "orthographic", "height_mm": 100,
                   "orbit": {"center": [0, 0, 0]}},
        "image": {"width": 200, "height": 200, "samples": 1},
        "annotations": {"orientation": true, "font_px": 8}, )") +
                                   flat_shading + "}");
    ASSERT_EQ(r.scene.surfaces.size(), 2u);  // "ptv" matched case-insensitively, "Left*" as a glob
    EXPECT_EQ(r.scene.surfaces[0].label, "PTV");
    EXPECT_EQ(r.scene.surfaces[1].label, "LeftMarker");
    EXPECT_EQ(r.scene.surfaces[0].opacity, 1.0);  // a target: opaque by default
    EXPECT_EQ(r.scene.surfaces[1].opacity, 1.0);  // as the style says
    const Film& film = r.products.film;
    int n_ptv = 0, n_left = 0;
    const vec2 c_ptv = centroid(film, 0, &n_ptv), c_left = centroid(film, 1, &n_left);
    ASSERT_GT(n_ptv, 50);
    ASSERT_GT(n_left, 50);
    // The patient's left (+x) is on the image's right in an anterior view.
    // 2 px/mm: the organ's centre is 25 mm = 50 px right of the PTV's.
    EXPECT_NEAR(c_left.x - c_ptv.x, 50.0, 1.5);
    EXPECT_NEAR(c_ptv.x, 100.0, 1.5);
    EXPECT_NEAR(c_left.y, c_ptv.y, 1.0);
    // Flat shading: a pixel inside the organ is its display colour, sRGB 40/180/220 (to 8 bits).
    const fvec4 p = film.rgba(int(c_left.x), int(c_left.y));
    EXPECT_NEAR(srgb_of(p.r) * 255.0, 40.0, 0.6);
    EXPECT_NEAR(srgb_of(p.g) * 255.0, 180.0, 0.6);
    EXPECT_NEAR(srgb_of(p.b) * 255.0, 220.0, 0.6);
    // The orientation marker's L label is on the marker's right, R on its left, S above.
    const AnnotationLayout& a = r.products.annotation_layout;
    std::map<std::string, vec2> labels;
    for (const auto& l : a.axis_labels) labels[l.text] = l.at;
    ASSERT_TRUE(labels.count("L") && labels.count("R") && labels.count("S") && labels.count("I"));
    EXPECT_FALSE(labels.count("A") || labels.count("P"));  // the y axis points at the viewer
    EXPECT_GT(labels["L"].x, a.marker_centre.x + 5.0);
    EXPECT_LT(labels["R"].x, a.marker_centre.x - 5.0);
    EXPECT_LT(labels["S"].y, a.marker_centre.y - 5.0);
    // The posterior view mirrors it.
    const Rendered back = render_json(std::string(R"({
        "volumes": {"dose": {"dicom_dose": "dose.dcm"}},
        "structures": {"file": "rs.dcm", "rois": ["PTV", "LeftMarker"], "outlines": false},
        "camera": {"view": "posterior", "projection": "orthographic", "height_mm": 100,
                   "orbit": {"center": [0, 0, 0]}},
        "image": {"width": 100, "height": 100, "samples": 1},
        "annotations": {"orientation": true}})"));
    EXPECT_LT(centroid(back.products.film, 1).x, 50.0 - 15.0);
    for (const auto& l : back.products.annotation_layout.axis_labels)
        if (l.text == "L") EXPECT_LT(l.at.x, back.products.annotation_layout.marker_centre.x);
}

TEST(FigureLayers, LegendSwatchesAreTheSurfacesColours) {
    const Rendered r = render_json(R"({
        "volumes": {"dose": {"dicom_dose": "dose.dcm", "plan": "plan.dcm"}},
        "isodoses": {"volume": "dose", "levels": [50, 100, 130]},
        "structures": {"file": "rs.dcm", "rois": ["PTV"], "outlines": false},
        "camera": {"view": "oblique"},
        "image": {"width": 240, "height": 240, "samples": 1},
        "annotations": {"legend": true}})");
    ASSERT_TRUE(r.products.annotations);
    const Annotations& a = *r.products.annotations;
    // Levels from the highest down (130 % = 65 Gy: no dose reaches it), then the structures.
    ASSERT_EQ(a.legend.size(), 4u);
    EXPECT_EQ(a.legend[0].text, "130 % · 65.0 Gy (not reached)");
    EXPECT_TRUE(a.legend[0].dimmed);
    EXPECT_EQ(a.legend[1].text, "100 % · 50.0 Gy");
    EXPECT_EQ(a.legend[2].text, "50 % · 25.0 Gy");
    EXPECT_EQ(a.legend[3].text, "PTV");
    // A level no dose reaches is a warning, not an error.
    ASSERT_TRUE(r.report.contains("warnings"));
    EXPECT_NE(r.report["warnings"].dump().find("130 % · 65.0 Gy"), std::string::npos);
    const std::vector<vec3> colours = {r.scene.surfaces[2].color, r.scene.surfaces[1].color,
                                       r.scene.surfaces[0].color, r.scene.surfaces[3].color};
    // The table's colours: 100 % yellow, 50 % dark blue; the PTV's display colour.
    EXPECT_NEAR(linear_to_srgb(colours[1].r), 1.0, 1e-9);
    EXPECT_NEAR(linear_to_srgb(colours[1].g), 1.0, 1e-9);
    EXPECT_NEAR(linear_to_srgb(colours[3].r) * 255, 255.0, 1e-9);
    EXPECT_NEAR(linear_to_srgb(colours[3].g) * 255, 40.0, 1e-9);
    const auto& swatches = r.products.annotation_layout.swatches;
    ASSERT_EQ(swatches.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
        SCOPED_TRACE(i);
        const int x = int(swatches[i].x + 0.5 * swatches[i].w);
        const int y = int(swatches[i].y + 0.5 * swatches[i].h);
        const fvec4 p = r.products.film.rgba(x, y);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(srgb_of(p[c]), linear_to_srgb(colours[i][c]), 1.0 / 255.0);
    }
}

TEST(FigureLayers, ScaleBarIsAsLongAsItSaysToAPixel) {
    const Rendered r = render_json(R"({
        "volumes": {"dose": {"dicom_dose": "dose.dcm"}},
        "structures": {"file": "rs.dcm", "rois": ["PTV"], "outlines": false},
        "camera": {"view": "anterior", "projection": "orthographic", "height_mm": 200},
        "image": {"width": 400, "height": 300, "samples": 1},
        "annotations": {"scale_bar": true}})");
    const AnnotationLayout& a = r.products.annotation_layout;
    // 300 px for 200 mm: 1.5 px/mm; the image is 266.7 mm wide, a fifth is 53 mm: a 50 mm bar.
    EXPECT_EQ(a.bar_mm, 50.0);
    EXPECT_EQ(a.bar_label, "50 mm");
    EXPECT_NEAR(a.bar_to.x - a.bar_from.x, 75.0, 1e-9);
    // The camera agrees: two points 50 mm apart across the view are 75 px apart.
    const Camera& cam = r.products.camera;
    const vec3 t = cam.spec().target;
    EXPECT_NEAR(glm::length(cam.project(t + 50.0 * cam.right()) - cam.project(t)), 75.0, 1e-9);
    // And the image: the dark run along the bar's middle row is 75 px long, to a pixel.
    const int y = int(a.bar_from.y);
    int run = 0, best = 0;
    for (int x = 0; x < r.products.film.width(); ++x) {
        run = r.products.film.rgba(x, y).g < 0.25f ? run + 1 : 0;
        best = std::max(best, run);
    }
    EXPECT_NEAR(best, 75, 1);
    // Perspective: the length holds at the target's depth, and says so.
    const Rendered p = render_json(R"({
        "volumes": {"dose": {"dicom_dose": "dose.dcm"}},
        "structures": {"file": "rs.dcm", "rois": ["PTV"], "outlines": false},
        "camera": {"view": "anterior"}, "image": {"width": 200, "height": 200, "samples": 1},
        "annotations": {"scale_bar": {"length_mm": 10, "position": "top-left"}}})");
    const AnnotationLayout& b = p.products.annotation_layout;
    EXPECT_EQ(b.bar_label, "10 mm at the target's depth");
    const Camera& pc = p.products.camera;
    const vec3 pt = pc.spec().target;
    EXPECT_NEAR(b.bar_to.x - b.bar_from.x,
                glm::length(pc.project(pt + 10.0 * pc.right()) - pc.project(pt)), 1e-6);
}

// Trilinear interpolation of the stored CT (integer HU) at a world point.
double trilinear_ct(const vec3& p) {
    const vec3 q = (p - grid.origin) / grid.spacing;
    const ivec3 i0 = glm::clamp(ivec3(glm::floor(q)), ivec3(0), grid.dims - 2);
    const vec3 f = q - vec3(i0);
    double v = 0.0;
    for (int c = 0; c < 8; ++c) {
        const ivec3 o(c & 1, (c >> 1) & 1, (c >> 2) & 1);
        const double w = (o.x ? f.x : 1 - f.x) * (o.y ? f.y : 1 - f.y) * (o.z ? f.z : 1 - f.z);
        v += w * double(std::lround(ct_hu(grid.origin + grid.spacing * vec3(i0 + o))));
    }
    return v;
}

TEST(FigureLayers, CtPlanePixelIsTheWindowedTrilinearValue) {
    for (double opacity : {1.0, 0.5}) {
        SCOPED_TRACE(opacity);
        const Rendered r = render_json(R"({
            "volumes": {"ct": {"dicom_ct": "CT"}, "dose": {"dicom_dose": "dose.dcm"}},
            "surfaces": [{"volume": "dose", "isovalue": 55, "opacity": 1}],
            "slices": [{"volume": "ct", "orientation": "axial", "through": [0, 0, 3.1],
                        "window": {"width": 800, "level": 0}, "opacity": )" +
                                       std::to_string(opacity) + R"(}],
            "camera": {"view": "superior", "projection": "orthographic", "height_mm": 130,
                       "orbit": {"center": [0, 0, 0]}},
            "image": {"width": 130, "height": 130, "samples": 1}})");
        const Film& film = r.products.film;
        const Camera& cam = r.products.camera;
        int plane_pixels = 0, outside = 0;
        double worst = 0.0;
        for (int y = 0; y < film.height(); ++y)
            for (int x = 0; x < film.width(); ++x) {
                const int id = int(film.surface_id(x, y));
                if (id == -1) {
                    ++outside;  // beyond the CT's extent: the background
                    EXPECT_EQ(film.rgba(x, y), fvec4(1.0f));
                }
                if (id != 1) continue;
                ++plane_pixels;
                const Ray ray = cam.ray(x + 0.5, y + 0.5);
                const double t = (3.1 - ray.origin.z) / ray.dir.z;
                // Through a transparent plane the 55 Gy surface (radius 6.2 mm) shows.
                if (opacity < 1.0 && glm::length(vec2(ray.origin)) < 8.0) continue;
                const double grey = window_value(trilinear_ct(ray.at(t)), 800.0, 0.0);
                // Over the white background: opacity × grey + (1 − opacity) × white, linear.
                const double expect = opacity * srgb_to_linear(grey) + (1.0 - opacity);
                worst = std::max(worst, std::abs(double(film.rgba(x, y).r) - expect));
            }
        EXPECT_GT(plane_pixels, 5000);
        EXPECT_GT(outside, 100);
        EXPECT_LT(worst, 1e-3);
    }
}

TEST(FigureLayers, SlicesPassThroughTheIsocentreElseTheTarget) {
    const auto through = [](const std::string& volumes) {
        const Rendered r = render_json(R"({"volumes": {"ct": {"dicom_ct": "CT"}, )" + volumes +
                                       R"(}, "structures": {"file": "rs.dcm", "rois": ["PTV"]},
            "slices": [{"volume": "ct", "orientation": "coronal"}],
            "image": {"width": 40, "height": 40, "samples": 1}})");
        return r.report["settings"]["slices"][0];
    };
    const json a = through(R"("dose": {"dicom_dose": "dose.dcm", "plan": "plan.dcm"})");
    EXPECT_EQ(a["through"], json({2.0, -4.0, 1.25}));
    EXPECT_NE(a["through_from"].get<std::string>().find("isocentre"), std::string::npos);
    const json b = through(R"("dose": {"dicom_dose": "dose.dcm"})");
    EXPECT_NE(b["through_from"].get<std::string>().find("PTV"), std::string::npos);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b["through"][k].get<double>(), 0.0, 1.5);
}

TEST(FigureLayers, StructureNamesAreCheckedAgainstTheFile) {
    const auto parse = [](const std::string& structures) {
        return parse_scene(parse_scene_text(R"({"volumes": {"dose": {"dicom_dose": "dose.dcm"}},
            "structures": )" + structures + "}",
                                            "test.json"),
                           "test.json", patient());
    };
    try {
        parse(R"({"file": "rs.dcm", "rois": ["PTV", "Bladder"]})");
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("structures.rois"), std::string::npos) << m;
        EXPECT_NE(m.find("'Bladder' matches none of: PTV, LeftMarker, Empty"), std::string::npos)
            << m;
    }
    // Named, a ROI declared without contours is an error; in "all" it is a warning.
    EXPECT_THROW(parse(R"({"file": "rs.dcm", "rois": ["Empty"]})"), InputError);
    const Scene all = parse(R"({"file": "rs.dcm"})");
    ASSERT_EQ(all.surfaces.size(), 2u);
    EXPECT_EQ(all.surfaces[1].opacity, 0.35);  // an organ at risk: transparent by default
    ASSERT_EQ(all.warnings.size(), 1u);
    EXPECT_NE(all.warnings[0].find("1 ROI is declared without contours and not drawn: 'Empty'"),
              std::string::npos)
        << all.warnings[0];
    // Outlines: each structure's contours are drawn, in a darker shade of its colour.
    EXPECT_TRUE(all.lines.enabled);
    EXPECT_EQ(all.lines.surfaces, std::vector<int>({0, 1}));
    EXPECT_THROW(parse(R"({"file": "rs.dcm", "style": {"Nope": {"opacity": 1}}})"), InputError);
}

// A cube ROI contoured on odd millimetres 2 mm apart with its sides on whole millimetres, sampled
// on the default 1 mm grid: its caps (half a gap beyond the first and last contour) and its
// sides fall on lattice planes, so whole faces of the field are exactly 0, the isovalue (the
// shared water phantom's cubes are such). Transparent at 0.5 and seen obliquely, every ray
// through the inside of its silhouette crosses exactly two faces, so its alpha is exactly
// 1 − 0.5² = 0.75: a ray that lost a crossing to rounding at a face of zeros (0.5) or found one
// twice (0.875) is a speck.
TEST(FigureLayers, FacesOnLatticePlanesRenderCleanly) {
    const std::string d = test::scratch_dir("cube_faces");
    test::TestRoi cube{"Cube", "ORGAN", {200, 120, 40}, true, {}};
    for (int z = 1; z <= 19; z += 2)
        cube.contours.push_back(
            {vec3(-10, -10, z), vec3(10, -10, z), vec3(10, 10, z), vec3(-10, 10, z)});
    test::write_structure_set(d + "/rs.dcm", {cube});
    for (const char* view : {"oblique", "superior", "anterior"}) {
        // Figure layers alone: a scene of structures needs no "volumes" of its own.
        const std::string text =
            R"({"structures": {"file": "rs.dcm", "style": {"Cube": {"opacity": 0.5}}},
            "camera": {"view": ")" +
            std::string(view) +
            R"("},
            "image": {"width": 160, "height": 160, "samples": 1, "background": [0, 0, 0, 0]}})";
        Scene scene = parse_scene(parse_scene_text(text, "test"), "test", d);
        scene.lines.enabled = false;  // the outlines would cover the film's alpha at the edges
        Report report;
        const RenderProducts r = render_products(scene, report);
        const Film& film = r.film;
        const auto covered = [&](int x, int y) {
            return x >= 0 && y >= 0 && x < film.width() && y < film.height() &&
                   film.rgba(x, y).a > 0.0f;
        };
        int inside = 0, specks = 0;
        for (int y = 0; y < film.height(); ++y)
            for (int x = 0; x < film.width(); ++x) {
                bool deep = true;  // three pixels or more inside the silhouette
                for (int dy = -3; dy <= 3 && deep; ++dy)
                    for (int dx = -3; dx <= 3 && deep; ++dx) deep = covered(x + dx, y + dy);
                if (!deep) continue;
                ++inside;
                specks += std::abs(film.rgba(x, y).a - 0.75f) > 1e-4f;
            }
        EXPECT_GT(inside, 2000) << view;
        EXPECT_EQ(specks, 0) << view << ": " << specks << " of " << inside
                             << " rays inside the silhouette crossed other than two faces";
    }
}

TEST(FigureLayers, NoPatientNameUnlessAsked) {
    const std::string base = R"({"volumes": {"ct": {"dicom_ct": "CT"},
        "dose": {"dicom_dose": "dose.dcm"}},
        "structures": {"file": "rs.dcm", "rois": ["PTV"], "outlines": false},
        "image": {"width": 64, "height": 64, "samples": 1}, )";
    const Rendered plain = render_json(base + R"("annotations": {"orientation": true}})");
    EXPECT_EQ(plain.products.annotations->orientation_note, "HFS");
    EXPECT_EQ(plain.products.annotations->caption, "");
    const Rendered asked = render_json(base + R"("annotations": {"patient": true}})");
    EXPECT_EQ(asked.products.annotations->caption, "Patient: Test^Phantom (T0001)");
}

}  // namespace
}  // namespace isoink
