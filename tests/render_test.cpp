// Known answers for the raycaster: a sphere's silhouette radius, the closed-form colour of nested
// transparent spheres, identical bits at any thread count, and the marcher approaching exact.
#include "render/render.h"

#include "core/random.h"
#include "core/simd.h"
#include "test_util.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

namespace isoink {
namespace {

struct SphereScene {
    Volume volume = make_phantom("sphere", {{"size", 96}, {"extent_mm", 64}, {"radius_mm", 20}});
    Macrocells blocks{volume};
    std::vector<SurfaceLayer> layers(const std::vector<std::pair<double, double>>& iso_opacity,
                                     const std::vector<vec3>& colors = {}) const {
        std::vector<SurfaceLayer> out;
        for (std::size_t i = 0; i < iso_opacity.size(); ++i) {
            SurfaceLayer l;
            l.volume = &volume;
            l.blocks = &blocks;
            // The field is radius − |p|: isovalue τ is the sphere of radius 20 − τ.
            l.isovalue = iso_opacity[i].first;
            l.opacity = iso_opacity[i].second;
            l.color = i < colors.size() ? colors[i] : vec3(0.8);
            out.push_back(l);
        }
        return out;
    }
};

double covered_area(const Film& film) {
    double a = 0.0;
    for (const fvec4& p : film.rgba_data()) a += p.a;
    return a;
}

TEST(Render, SphereSilhouetteMatchesTheAnalyticProjection) {
    const SphereScene scene;
    RenderSettings settings;
    settings.samples = 16;
    settings.background = fvec4(0.0f);
    for (Projection proj : {Projection::orthographic, Projection::perspective}) {
        CameraSpec spec;
        spec.projection = proj;
        spec.eye = vec3(0, -150, 0);
        spec.target = vec3(0);
        spec.fov_deg = 24;
        spec.height_mm = 50;
        const int size = 128;
        const Camera cam(spec, size, size);
        Film film(size, size);
        render(scene.layers({{0.0, 1.0}}), cam, ShadingParams{}, settings, film);
        const double r_px = std::sqrt(covered_area(film) / M_PI);
        // Orthographic: R over half the view height. Perspective: the cone tangent to the
        // sphere has half-angle asin(R/D).
        const double R = 20.0;
        const double expected =
            proj == Projection::orthographic
                ? R / 25.0 * size / 2
                : std::tan(std::asin(R / 150.0)) / std::tan(glm::radians(12.0)) * size / 2;
        // The trilinear surface lies inside the true sphere by ≲ h²/(8R) = 0.003 mm.
        EXPECT_NEAR(r_px, expected, 0.5) << (proj == Projection::orthographic ? "ortho" : "persp");
        EXPECT_TRUE(test::film_is_finite(film));
    }
}

TEST(Render, NestedTransparentSpheresGiveTheClosedFormColour) {
    const SphereScene scene;
    // Ambient-only shading: each surface contributes exactly its colour.
    ShadingParams flat;
    flat.ambient = 1.0;
    flat.diffuse = flat.specular = flat.headlight = 0.0;
    const double a1 = 0.3, a2 = 0.55;
    const vec3 c1(1, 0, 0), c2(0, 1, 0), c3(0, 0, 1), bg(0.2, 0.2, 0.2);
    RenderSettings settings;
    settings.background = fvec4(fvec3(bg), 1.0f);
    CameraSpec spec;
    spec.eye = vec3(0, -150, 0);
    spec.target = vec3(0);
    const Camera cam(spec, 33, 33);
    Film film(33, 33);
    // Radii 20, 14 (transparent) and 8 (opaque).
    render(scene.layers({{0.0, a1}, {6.0, a2}, {12.0, 1.0}}, {c1, c2, c3}), cam, flat, settings,
           film);
    // Centre ray: enters 20 (a1), enters 14 (a2), hits the opaque core.
    const vec3 centre = a1 * c1 + (1 - a1) * a2 * c2 + (1 - a1) * (1 - a2) * c3;
    const fvec4 p = film.rgba(16, 16);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], centre[c], 1e-6);
    EXPECT_NEAR(p.a, 1.0, 1e-6);
    EXPECT_EQ(film.surface_id(16, 16), 0.0f);
    // A corner ray misses everything: the background.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(film.rgba(0, 0)[c], bg[c], 1e-6);
    EXPECT_EQ(film.surface_id(0, 0), -1.0f);
}

// Two opaque surfaces in one place (two structures that share a face): the second is the first
// with each sample moved by ±1e-9, so which crossing is nearer is decided pixel by pixel by that
// noise. Within 1e-5 mm they are one place and the lower surface index is in front, everywhere.
TEST(Render, CoincidentSurfacesDrawInSurfaceOrder) {
    const SphereScene scene;
    Volume twin(scene.volume.grid(), SampleType::float64);
    std::uint64_t state = 12345;
    const ivec3 d = scene.volume.dims();
    for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
            for (int i = 0; i < d.x; ++i)
                twin.set_value(
                    i, j, k,
                    scene.volume.value(i, j, k) + 1e-9 * (unit_double(splitmix64(state)) - 0.5));
    const Macrocells twin_blocks(twin);
    std::vector<SurfaceLayer> layers = scene.layers({{0.0, 1.0}}, {vec3(1, 0, 0)});
    SurfaceLayer second = layers[0];
    second.volume = &twin;
    second.blocks = &twin_blocks;
    second.color = vec3(0, 1, 0);
    layers.push_back(second);
    CameraSpec spec;
    spec.eye = vec3(0, -150, 0);
    spec.target = vec3(0);
    const Camera cam(spec, 48, 48);
    Film film(48, 48);
    render(layers, cam, ShadingParams{}, RenderSettings{}, film);
    int hit = 0, second_in_front = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) {
            if (film.surface_id(x, y) < 0) continue;
            ++hit;
            second_in_front += film.surface_id(x, y) != 0.0f;
        }
    EXPECT_GT(hit, 300);
    EXPECT_EQ(second_in_front, 0) << "of " << hit << " pixels on the sphere";
}

TEST(Render, LayersOfOneOpacityCompositeToOneMinusPowerN) {
    const SphereScene scene;
    ShadingParams flat;
    flat.ambient = 1.0;
    flat.diffuse = flat.specular = flat.headlight = 0.0;
    RenderSettings settings;
    settings.background = fvec4(0.0f);
    const double a = 0.2;
    CameraSpec spec;
    spec.eye = vec3(0, -150, 0);
    spec.target = vec3(0);
    const Camera cam(spec, 9, 9);
    Film film(9, 9);
    // Four concentric spheres, all transparent: the centre ray crosses 8 surfaces.
    render(scene.layers({{0, a}, {3, a}, {6, a}, {9, a}}), cam, flat, settings, film);
    EXPECT_NEAR(film.rgba(4, 4).a, 1.0 - std::pow(1.0 - a, 8), 1e-6);
    // Only the first crossing of each: 4 layers.
    auto layers = scene.layers({{0, a}, {3, a}, {6, a}, {9, a}});
    for (auto& l : layers) l.first_crossing_only = true;
    render(layers, cam, flat, settings, film);
    EXPECT_NEAR(film.rgba(4, 4).a, 1.0 - std::pow(1.0 - a, 4), 1e-6);
}

// The dose phantom's 30 Gy level, transparent, over its opaque target.
struct DoseAndTarget {
    const Volume dose = make_phantom("dose", {{"size", 48}});
    const Volume target = make_phantom("dose_target", {{"size", 48}});
    const Macrocells bd{dose}, bt{target};
    const std::vector<SurfaceLayer> layers{
        SurfaceLayer{&dose, &bd, 30.0, vec3(0.5, 0.6, 1.0), 0.35, false},
        SurfaceLayer{&target, &bt, 0.0, vec3(0.9, 0.2, 0.2), 1.0, false}};
};

TEST(Render, OneAndTwoThreadsGiveIdenticalBits) {
    const DoseAndTarget plan;
    const std::vector<SurfaceLayer>& layers = plan.layers;
    CameraSpec spec;
    spec.eye = orbit_eye(vec3(0), 30, 20, 400);
    spec.target = vec3(0);
    const Camera cam(spec, 96, 80);
    RenderSettings settings;
    settings.samples = 5;
    settings.seed = 42;
    Film serial(96, 80), threaded(96, 80);
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        settings.serial = true;
        render(layers, cam, ShadingParams{}, settings, serial);
    }
    {
        tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
        settings.serial = false;
        render(layers, cam, ShadingParams{}, settings, threaded);
    }
    EXPECT_EQ(std::memcmp(serial.rgba_data().data(), threaded.rgba_data().data(),
                          serial.rgba_data().size() * sizeof(fvec4)),
              0);
    EXPECT_EQ(std::memcmp(serial.depth_data().data(), threaded.depth_data().data(),
                          serial.depth_data().size() * sizeof(float)),
              0);
    EXPECT_EQ(serial.id_data(), threaded.id_data());
    EXPECT_GT(covered_area(serial), 0.0);
}

// Rays traced in SIMD lanes (render.packets) give the one-ray path's image to the bit on every
// instruction set the CPU has, at one and two threads: a transparent dose level over an opaque
// target and a slice plane, 5 jittered samples per pixel, an odd image size (partial blocks).
TEST(Render, RayPacketsGiveTheOneRayImageBitsOnEveryInstructionSet) {
    const DoseAndTarget plan;
    const std::vector<SurfaceLayer>& layers = plan.layers;
    PlaneLayer plane;
    plane.volume = &plan.dose;
    plane.normal = vec3(0, 0, 1);
    plane.offset = -10.0;
    plane.opacity = 0.6;
    CameraSpec spec;
    spec.eye = orbit_eye(vec3(0), 30, 20, 400);
    spec.target = vec3(0);
    const Camera cam(spec, 97, 83);
    RenderSettings one;
    one.samples = 5;
    one.seed = 7;
    one.packets = false;
    Film want(97, 83);
    render(layers, {plane}, cam, ShadingParams{}, one, want);
    EXPECT_GT(covered_area(want), 0.0);
    RenderSettings lanes = one;
    lanes.packets = true;
    for (const std::string& isa : simd_targets_available())
        for (const int threads : {1, 2}) {
            SCOPED_TRACE(isa + ", " + std::to_string(threads) + " threads");
            limit_simd(isa);
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
            Film got(97, 83);
            const RenderCounters c = render(layers, {plane}, cam, ShadingParams{}, lanes, got);
            EXPECT_EQ(c.rays, std::uint64_t(97 * 83 * 5));
            EXPECT_EQ(std::memcmp(want.rgba_data().data(), got.rgba_data().data(),
                                  want.rgba_data().size() * sizeof(fvec4)),
                      0);
            EXPECT_EQ(std::memcmp(want.depth_data().data(), got.depth_data().data(),
                                  want.depth_data().size() * sizeof(float)),
                      0);
            EXPECT_EQ(want.id_data(), got.id_data());
        }
    limit_simd("best");
}

TEST(Render, MarcherImageErrorShrinksWithTheStep) {
    const Volume dose = make_phantom("dose", {{"size", 48}});
    const Macrocells bd(dose);
    std::vector<SurfaceLayer> layers{
        SurfaceLayer{&dose, &bd, 30.0, vec3(0.5, 0.6, 1.0), 0.35, false}};
    CameraSpec spec;
    spec.eye = orbit_eye(vec3(0), 30, 20, 400);
    spec.target = vec3(0);
    const Camera cam(spec, 64, 64);
    RenderSettings settings;
    Film exact(64, 64);
    render(layers, cam, ShadingParams{}, settings, exact);
    settings.method = IntersectMethod::march;
    std::vector<double> errors;
    for (double step : {16.0, 4.0, 0.5}) {
        settings.step_mm = step;
        Film marched(64, 64);
        render(layers, cam, ShadingParams{}, settings, marched);
        double se = 0;
        for (std::size_t i = 0; i < exact.rgba_data().size(); ++i)
            for (int c = 0; c < 3; ++c)
                se += std::pow(exact.rgba_data()[i][c] - marched.rgba_data()[i][c], 2);
        errors.push_back(std::sqrt(se / (3.0 * exact.rgba_data().size())));
    }
    EXPECT_GT(errors[0], 1e-3) << "a 16 mm step misses parts of the surface";
    EXPECT_LT(errors[1], errors[0]);
    EXPECT_LE(errors[2], errors[1]);
    EXPECT_LT(errors[2], 1e-4);
}

TEST(Render, PlateauAtTheIsovalueGivesNoNaN) {
    // Half the volume exactly at the isovalue: zero gradients and degenerate cells.
    Grid g;
    g.dims = ivec3(16);
    Volume v(g, SampleType::uint8);
    for (int k = 0; k < 16; ++k)
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 16; ++i) v.set_value(i, j, k, i < 8 ? 100 : (i < 12 ? 50 : 0));
    const Macrocells b(v);
    std::vector<SurfaceLayer> layers{SurfaceLayer{&v, &b, 50.0, vec3(0.8), 0.5, false}};
    CameraSpec spec;
    spec.eye = vec3(-30, 7.3, 7.1);
    spec.target = vec3(7.5, 7.5, 7.5);
    const Camera cam(spec, 32, 32);
    Film film(32, 32);
    RenderSettings settings;
    settings.samples = 4;
    render(layers, cam, ShadingParams{}, settings, film);
    EXPECT_TRUE(test::film_is_finite(film));
}

}  // namespace
}  // namespace isoink
