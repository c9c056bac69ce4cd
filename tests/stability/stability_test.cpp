// The stiff and extreme cases of DESIGN.md, one test each, through the whole pipeline (strokes,
// contours and suggestive contours with visibility, over the raycast image). Each asserts its
// documented behaviour (docs/stability.md) and that the image and the lines hold no NaN or Inf.
#include "core/error.h"
#include "core/memory.h"
#include "pipeline/render_pipeline.h"
#include "test_util.h"
#include "volume/load_volume.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

namespace isoink {
namespace {

// A scene over volume "v": one stroked surface, with contours and suggestive contours, hidden
// lines dashed (so visibility runs).
json case_doc(double iso, double opacity = 0.6) {
    json doc = json::parse(R"({
      "volumes": { "v": { "phantom": "sphere", "size": 4 } },
      "surfaces": [ { "volume": "v", "color": [0.6, 0.7, 1.0],
                      "texture": { "type": "strokes", "spacing_mm": 1.0 } } ],
      "camera": { "orbit": { "azimuth_deg": 25, "elevation_deg": 15 } },
      "image": { "width": 48, "height": 40, "samples": 2 },
      "lines": { "suggestive": true, "style": { "hidden": { "omit": false, "dash_px": [2, 2] } } }
    })");
    doc["surfaces"][0]["isovalue"] = iso;
    doc["surfaces"][0]["opacity"] = opacity;
    return doc;
}
Scene case_scene(double iso, double opacity = 0.6) {
    return parse_scene(case_doc(iso, opacity), "stability", "");
}

struct Outcome {
    Film film{1, 1};
    std::vector<Polyline> lines;
    json report;
};

Outcome run_case(Volume v, const Scene& scene) {
    LoadedVolumes loaded;
    loaded.volumes.emplace("v", std::move(v));
    loaded.blocks.emplace("v", Macrocells(loaded.volumes.at("v")));
    loaded.facts["v"] = VolumeFacts{"stability case", std::nullopt};
    Report report;
    RenderProducts p = render_frame(scene, loaded, plan_frame(scene, loaded.facts), report);
    return Outcome{std::move(p.film), std::move(p.lines), report.to_json()};
}

json stage(const Outcome& o, const std::string& name) {
    for (const json& s : o.report.at("stages"))
        if (s.at("name") == name) return s;
    return json::object();
}
std::int64_t counter(const Outcome& o, const std::string& st, const std::string& key) {
    return stage(o, st).value(key, std::int64_t(-1));
}

// Every pixel and every line vertex finite.
void expect_finite(const Outcome& o) {
    EXPECT_TRUE(test::film_is_finite(o.film));
    for (const Polyline& l : o.lines)
        for (const vec3& p : l.points) ASSERT_TRUE(std::isfinite(p.x + p.y + p.z));
}

Volume field(const ivec3& dims, const vec3& spacing, SampleType type,
             const std::function<double(const vec3&)>& f) {
    Grid g;
    g.dims = dims;
    g.spacing = spacing;
    g.origin = -0.5 * spacing * vec3(dims - 1);
    Volume v(g, type);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i)
                v.set_value(i, j, k, f(g.index_to_world(vec3(i, j, k))));
    return v;
}

Volume sphere(int n, double radius, double scale = 1.0, SampleType type = SampleType::float32,
              const vec3& spacing = vec3(1.0)) {
    return field(ivec3(n), spacing, type,
                 [=](const vec3& p) { return scale * (radius - glm::length(p)); });
}

// Contours close into loops or end on the volume's boundary (suggestive contours may also end
// where their derivative test stops them).
void expect_contours_closed_or_on_boundary(const Outcome& o, const Box& bounds) {
    for (const Polyline& l : o.lines) {
        if (l.type != LineType::contour || l.closed) continue;
        for (const vec3& p : {l.points.front(), l.points.back()}) {
            const vec3 d = glm::min(glm::abs(p - bounds.lo), glm::abs(bounds.hi - p));
            EXPECT_LT(std::min({d.x, d.y, d.z}), 1e-6)
                << "an open contour ends inside the volume at " << p.x << ", " << p.y << ", "
                << p.z;
        }
    }
}

// Pixels where a ray met a surface.
int hit_pixels(const Film& f) {
    int n = 0;
    for (int y = 0; y < f.height(); ++y)
        for (int x = 0; x < f.width(); ++x) n += f.surface_id(x, y) >= 0;
    return n;
}

double rmse(const Film& a, const Film& b) {
    double s = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const fvec4 d = a.rgba(x, y) - b.rgba(x, y);
            s += double(glm::dot(d, d));
        }
    return std::sqrt(s / (4.0 * a.width() * a.height()));
}

TEST(Stability, PlateauAtTheIsovalueCountsAsInside) {
    // A slab of samples exactly at τ between 100 and 0: samples ≥ τ are inside, so the plateau
    // holds no crossing and the surface is its far face.
    const Outcome o =
        run_case(field(ivec3(16), vec3(1.0), SampleType::uint8,
                       [](const vec3& p) { return p.x < -3 ? 100 : (p.x < 3 ? 50 : 0); }),
                 case_scene(50.0));
    expect_finite(o);
    EXPECT_GT(counter(o, "raycast", "hits"), 0);
}

TEST(Stability, ZeroGradientOnTheSurfaceFacesTheViewer) {
    // φ = −x² touches τ = 0 along the plane x = 0 (a saturated ridge): the central-difference
    // gradient there is exactly 0. Documented: such crossings are shaded with the normal facing
    // the viewer and counted; strokes skip those centres; lines get no vertex from them.
    const Outcome o = run_case(
        field(ivec3(17), vec3(1.0), SampleType::float32, [](const vec3& p) { return -p.x * p.x; }),
        case_scene(0.0));
    expect_finite(o);
    EXPECT_GT(counter(o, "raycast", "zero_gradient_normals"), 0);
    EXPECT_GT(counter(o, "bvh", "skipped_zero_gradient"), 0);
}

TEST(Stability, IsovalueEqualToSampleValuesGivesACleanSurface) {
    // An integer field and τ equal to many of its samples: roots at corners counted once.
    const Outcome o = run_case(sphere(20, 6.0, 1.0, SampleType::int16), case_scene(3.0));
    expect_finite(o);
    EXPECT_GT(counter(o, "raycast", "hits"), 100);
    EXPECT_GT(counter(o, "lines", "segments"), 20);
}

TEST(Stability, UmbilicSphereStrokesEveryCentre) {
    // Every point of a sphere is an umbilic: e1 is undefined; the documented fallback picks a
    // fixed tangent direction, so every centre still gets a stroke; no suggestive contours.
    json doc = case_doc(0.0);
    doc["lines"]["contours"] = false;
    const Outcome o = run_case(sphere(24, 8.0), parse_scene(doc, "stability", ""));
    expect_finite(o);
    EXPECT_EQ(counter(o, "bvh", "strokes"), counter(o, "centres", "centres"));
    EXPECT_GT(counter(o, "bvh", "umbilics"), 0);
    EXPECT_EQ(counter(o, "lines", "segments"), 0);
}

TEST(Stability, OneVoxelTubeStaysFiniteAndVisible) {
    Volume tube = field(ivec3(20), vec3(1.0), SampleType::float32, [](const vec3& p) {
        return std::abs(p.x) < 0.6 && std::abs(p.y) < 0.6 ? 1.0 : 0.0;
    });
    const Box bounds = tube.grid().world_bounds();
    const Outcome o = run_case(std::move(tube), case_scene(0.5, 1.0));
    expect_finite(o);
    expect_contours_closed_or_on_boundary(o, bounds);
    EXPECT_GT(counter(o, "raycast", "hits"), 0);
    EXPECT_GT(counter(o, "lines", "segments"), 0);
}

TEST(Stability, HighFrequencyMarschnerLobbStaysFinite) {
    Volume ml = make_phantom("marschner_lobb", {{"size", 24}, {"f_m", 12}});
    const Box bounds = ml.grid().world_bounds();
    const Outcome o = run_case(std::move(ml), case_scene(0.5));
    expect_finite(o);
    expect_contours_closed_or_on_boundary(o, bounds);
    EXPECT_GT(counter(o, "lines", "segments"), 0);
    EXPECT_GT(counter(o, "raycast", "hits"), 0);
}

TEST(Stability, Uint8TerracesStayFiniteAndMatchTheirFloatCopy) {
    // A sphere quantised to 8 bits in steps of 16: flat terraces with cliffs between. Samples
    // are converted exactly, so the same values stored as float32 give the same bits.
    auto terraces = [](const vec3& p) {
        return 16.0 * std::floor(std::max(0.0, 10.0 - glm::length(p)));
    };
    const Outcome o =
        run_case(field(ivec3(24), vec3(1.0), SampleType::uint8, terraces), case_scene(40.0));
    expect_finite(o);
    EXPECT_GT(counter(o, "raycast", "hits"), 0);
    const Outcome f =
        run_case(field(ivec3(24), vec3(1.0), SampleType::float32, terraces), case_scene(40.0));
    EXPECT_TRUE(o.film.rgba_data() == f.film.rgba_data());
    EXPECT_EQ(counter(o, "lines", "segments"), counter(f, "lines", "segments"));
}

TEST(Stability, HugeAndTinyMagnitudesGiveTheSameImage) {
    // φ scaled by 1e30 or 1e-30 (with τ scaled alike) is the same surface: same image to 1e-4.
    const Outcome ref = run_case(sphere(20, 6.0), case_scene(0.0));
    for (double scale : {1e30, 1e-30}) {
        const Outcome o = run_case(sphere(20, 6.0, scale), case_scene(0.0));
        expect_finite(o);
        EXPECT_LT(rmse(o.film, ref.film), 1e-4) << scale;
        EXPECT_EQ(counter(o, "lines", "segments"), counter(ref, "lines", "segments")) << scale;
    }
}

TEST(Stability, NanAndInfSamplesAreRefusedOrReplaced) {
    const std::string dir = test::scratch_dir("stability_nan");
    Volume v = sphere(12, 4.0);
    v.samples<float>()[5] = std::numeric_limits<float>::quiet_NaN();
    v.samples<float>()[700] = std::numeric_limits<float>::infinity();
    write_nrrd(v, dir + "/nan.nrrd");
    try {
        load_volume(dir + "/nan.nrrd");
        ADD_FAILURE() << "a volume with NaN loaded without a policy";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("nan.nrrd"), std::string::npos) << e.what();
    }
    LoadOptions o;
    o.nan.replace = true;
    o.nan.replacement = -10.0;
    Outcome out = run_case(load_volume(dir + "/nan.nrrd", o), case_scene(0.0));
    expect_finite(out);
}

TEST(Stability, RaysAlongAxesFacesAndEdges) {
    // Orthographic views straight down an axis put rays exactly on lattice planes and edges.
    for (const char* eye : {"[0, -50, 0]", "[0, 0, 50]", "[50, 0, 0]"}) {
        json doc = case_doc(0.0);
        doc["camera"] =
            json::parse(std::string(R"({"projection": "orthographic", "eye": )") + eye +
                        R"(, "target": [0, 0, 0], "up": [0.0, 1.0, 1.0], "height_mm": 20})");
        const Outcome o = run_case(sphere(16, 5.0), parse_scene(doc, "stability", ""));
        expect_finite(o);
        // The silhouette is the circle of radius 5 mm = 10 px (0.5 mm pixels) about the centre:
        // pixels whose centre is a pixel inside it are hit, a pixel outside it are not.
        for (int y = 0; y < o.film.height(); ++y)
            for (int x = 0; x < o.film.width(); ++x) {
                const double r = std::hypot(x + 0.5 - 24.0, y + 0.5 - 20.0);
                if (r < 9.0) EXPECT_GE(o.film.surface_id(x, y), 0) << eye << " " << x << "," << y;
                if (r > 11.0) EXPECT_LT(o.film.surface_id(x, y), 0) << eye << " " << x << "," << y;
            }
    }
}

TEST(Stability, EyeInsideTheVolumeAndInsideTheSurface) {
    for (const char* eye :
         {"[0, 0, 0]", "[0, -7, 0]"}) {  // inside the sphere; inside the grid, outside it
        json doc = case_doc(0.0);
        doc["camera"] = json::parse(std::string(R"({"eye": )") + eye +
                                    R"(, "target": [0, 1, 0], "fov_deg": 90})");
        const Outcome o = run_case(sphere(20, 5.0), parse_scene(doc, "stability", ""));
        expect_finite(o);
        EXPECT_GT(counter(o, "raycast", "hits"), 0) << eye;
    }
}

TEST(Stability, GrazingRaysAlongAFlatSurface) {
    // A plane z = 0.3 seen exactly edge-on: every ray grazes it.
    json doc = case_doc(0.0);
    doc["camera"] = json::parse(R"({"eye": [0, -60, 0.3], "target": [0, 0, 0.3]})");
    const Outcome o = run_case(
        field(ivec3(16), vec3(1.0), SampleType::float32, [](const vec3& p) { return 0.3 - p.z; }),
        parse_scene(doc, "stability", ""));
    expect_finite(o);
    // Edge-on, the plane covers at most the two rows about the horizon (y = 19.5 of 40).
    for (int y = 0; y < o.film.height(); ++y)
        for (int x = 0; x < o.film.width(); ++x)
            if (o.film.surface_id(x, y) >= 0) EXPECT_TRUE(y == 19 || y == 20) << x << "," << y;
}

TEST(Stability, StronglyAnisotropicSpacing) {
    // The same sphere (radius 20 mm) on anisotropic grids covers the same pixels as on a fine
    // isotropic one, to 2 %, seen by one fixed camera.
    json doc = case_doc(0.0);
    doc["camera"]["orbit"]["distance_mm"] = 150.0;
    doc["camera"]["orbit"]["center"] = {0, 0, 0};
    const Scene scene = parse_scene(doc, "stability", "");
    const Outcome iso = run_case(sphere(48, 20.0, 1.0), scene);
    for (const vec3 spacing : {vec3(2.5, 2.5, 3.0), vec3(0.5, 0.5, 5.0)}) {
        const ivec3 dims = ivec3(glm::ceil(vec3(48.0) / spacing)) | 1;
        const Outcome o = run_case(field(dims, spacing, SampleType::float32,
                                         [](const vec3& p) { return 20.0 - glm::length(p); }),
                                   scene);
        expect_finite(o);
        EXPECT_NEAR(hit_pixels(o.film), hit_pixels(iso.film), 0.02 * hit_pixels(iso.film))
            << spacing.x << " × " << spacing.y << " × " << spacing.z;
        EXPECT_GT(counter(o, "raycast", "hits"), 0);
        EXPECT_GT(counter(o, "lines", "segments"), 0);
    }
}

TEST(Stability, TwoByTwoByTwoVolume) {
    const Outcome o =
        run_case(field(ivec3(2), vec3(1.0), SampleType::float32,
                       [](const vec3& p) { return 1.0 - glm::length(p + vec3(0.5)); }),
                 case_scene(0.2));  // a sphere cap of radius 0.8 about one corner
    expect_finite(o);
    EXPECT_GT(counter(o, "raycast", "hits"), 0);
}

TEST(Stability, SingleSliceHasNoSurfaceAndSaysSo) {
    // One slice holds no cells: documented, an image of the background and no lines.
    const Outcome o = run_case(
        field(ivec3(16, 16, 1), vec3(1.0), SampleType::float32, [](const vec3& p) { return p.x; }),
        case_scene(0.0));
    expect_finite(o);
    EXPECT_EQ(counter(o, "raycast", "hits"), 0);
    EXPECT_EQ(counter(o, "lines", "segments"), 0);
}

TEST(Stability, AbsurdHeaderSizesAreRefusedBeforeAllocating) {
    const std::string dir = test::scratch_dir("stability_huge");
    test::write_text(
        dir + "/huge.nrrd",
        "NRRD0004\ntype: float\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\n1234");
    const auto r =
        test::run_isoink("render --volume " + dir + "/huge.nrrd --iso 1 -o " + dir + "/x.png");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("huge.nrrd"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/x.png"));
}

}  // namespace
}  // namespace isoink
