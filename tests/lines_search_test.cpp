// Suggestive contours against their analytic places, and the seeded search against brute force:
// the seeded search finds only real segments (precision 1), finds all of them on a static frame
// once probes or previous-frame cells reach every loop, and keeps most of them over an orbit.
#include "lines/brute_force.h"
#include "lines/seeded_search.h"
#include "metrics/line_agreement.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

namespace isoink {
namespace {

// z = A cos(kx) as the zero set of φ = A cos(kx) − z (φ > 0 below: the normal −∇φ points up).
Volume corrugated_plane(double amplitude, double wavelength) {
    Grid g;
    g.dims = ivec3(65, 24, 24);
    g.origin = vec3(0.0, 0.0, -11.5);
    Volume v(g, SampleType::float32);
    float* s = v.samples<float>();
    const double k = 2.0 * std::numbers::pi / wavelength;
    for (int z = 0; z < g.dims.z; ++z)
        for (int y = 0; y < g.dims.y; ++y)
            for (int x = 0; x < g.dims.x; ++x) {
                const vec3 p = g.index_to_world(vec3(x, y, z));
                s[v.linear_index(x, y, z)] = float(amplitude * std::cos(k * p.x) - p.z);
            }
    return v;
}

Camera orthographic_from(const vec3& eye, const vec3& target) {
    CameraSpec spec;
    spec.projection = Projection::orthographic;
    spec.eye = eye;
    spec.target = target;
    spec.height_mm = 80.0;
    return Camera(spec, 256, 256);
}

TEST(SuggestiveContours, ACorrugatedPlaneHasThemOnTheInflectionsThatFaceAway) {
    // κ_r ∝ cos(kx) along w (which points to +x here), so s = 0 on the inflection lines
    // x = 8 + 16n and D_w s ∝ −sin(kx) > 0 only on x = 24 and x = 56: the slopes facing away.
    const Volume v = corrugated_plane(3.0, 32.0);
    const Macrocells b(v);
    const Camera cam = orthographic_from(vec3(32 + 160, 12 + 40, 200), vec3(32, 12, 0));
    LineFunction fn;
    fn.kind = LineType::suggestive;
    fn.camera = &cam;
    fn.epsilon = 1e-4;
    LineCounters c;
    const std::vector<Polyline> lines = extract_lines(v, b, 0.0, fn, &c);
    ASSERT_GT(c.segments, 0u);
    std::set<int> near;
    double worst = 0;
    std::size_t points = 0;
    for (const Polyline& l : lines) {
        EXPECT_EQ(l.type, LineType::suggestive);
        for (const vec3& p : l.points) {
            const double line = 8.0 + 16.0 * std::round((p.x - 8.0) / 16.0);
            worst = std::max(worst, std::abs(p.x - line));
            near.insert(int(line));
            ++points;
        }
    }
    EXPECT_EQ(near, (std::set<int>{24, 56}));
    // Measured 0.0 (the sampled cosine's central differences keep its zeros); bound 0.05 mm.
    EXPECT_LT(worst, 0.05);
    // Each line runs the full 23 mm across y: about a point per cell edge crossed.
    EXPECT_GT(points, 2u * 23u);
}

TEST(SuggestiveContours, ASphereHasNone) {
    const Volume v = make_phantom("sphere", {{"size", 64}, {"extent_mm", 64}, {"radius_mm", 20}});
    const Macrocells b(v);
    for (const vec3 eye : {vec3(3, -200, 2), vec3(120, -90, 60)}) {
        const Camera cam = orthographic_from(eye, vec3(0.0));
        LineFunction fn;
        fn.kind = LineType::suggestive;
        fn.camera = &cam;
        fn.epsilon = 1e-4;
        LineCounters c;
        extract_lines(v, b, 0.0, fn, &c);
        EXPECT_EQ(c.segments, 0u) << "eye " << eye.x << " " << eye.y << " " << eye.z;
    }
}

TEST(SuggestiveContours, InteriorContoursOfATorusLieWhereItIsSaddleShaped) {
    // Where both principal curvatures are positive (the outer half of a torus, r > R) every
    // normal curvature is, so s > 0 on its contours there; s < 0 (an interior contour, never seen
    // from outside) can only happen on the saddle-shaped inner half, and does from an oblique view.
    const double R = 24.0;
    const Volume v =
        make_phantom("torus", {{"size", 96}, {"extent_mm", 96}, {"major_mm", R}, {"minor_mm", 9}});
    const Macrocells b(v);
    const Camera cam = orthographic_from(vec3(0.5, -190, 70), vec3(0.5, 0.3, 0));
    LineFunction fn;
    fn.camera = &cam;
    fn.radial = true;
    const std::vector<Polyline> lines = extract_lines(v, b, 0.0, fn);
    std::size_t interior = 0, outer = 0;
    for (const Polyline& l : lines) {
        ASSERT_EQ(l.radial.size(), l.points.size());
        for (std::size_t i = 0; i < l.points.size(); ++i) {
            const double r = std::hypot(l.points[i].x, l.points[i].y);
            if (l.radial[i] < 0) {
                ++interior;
                EXPECT_LT(r, R + 0.5);
            }
            if (r > R + 0.5) {
                ++outer;
                EXPECT_GT(l.radial[i], 0.0f);
            }
        }
    }
    EXPECT_GT(interior, 20u);
    EXPECT_GT(outer, 100u);
}

Camera perspective_orbit(double azimuth_deg, double elevation_deg) {
    CameraSpec spec;
    spec.eye = orbit_eye(vec3(0.0), azimuth_deg, elevation_deg, 220.0);
    spec.target = vec3(0.0);
    spec.fov_deg = 30.0;
    return Camera(spec, 256, 256);
}

TEST(SeededSearch, FindsWhatBruteForceFindsOnAStaticFrame) {
    const Volume v =
        make_phantom("torus", {{"size", 96}, {"extent_mm", 96}, {"major_mm", 24}, {"minor_mm", 9}});
    const Macrocells b(v);
    const Camera cam = perspective_orbit(30, 35);
    for (LineType type : {LineType::contour, LineType::suggestive}) {
        LineFunction fn;
        fn.kind = type;
        fn.camera = &cam;
        fn.epsilon = 1e-4;
        LineCounters bc;
        const std::vector<LineSegment> reference = find_segments_brute(v, b, 0.0, fn, &bc);
        ASSERT_GT(reference.size(), 50u) << line_type_name(type);
        // From the previous frame's cells alone (the same view): every segment, nothing else.
        const std::vector<std::uint64_t> cells = segment_cells(reference);
        SeedingOptions from_cells;
        from_cells.previous_cells = &cells;
        LineAgreement a = compare_lines(find_segments_seeded(v, b, 0.0, fn, from_cells), reference);
        EXPECT_EQ(a.matched, a.reference) << line_type_name(type);
        EXPECT_EQ(a.found, a.reference) << line_type_name(type);
        // From probes alone: enough of them reach every loop; the visited cells stay a small
        // share of what brute force examines.
        SeedingOptions probes;
        probes.probes = 400;
        LineCounters sc;
        a = compare_lines(find_segments_seeded(v, b, 0.0, fn, probes, &sc), reference);
        EXPECT_EQ(a.recall(), 1.0)
            << line_type_name(type) << ": " << a.matched << " of " << a.reference;
        EXPECT_EQ(a.precision(), 1.0) << line_type_name(type);
        EXPECT_LT(sc.cells_visited * 5, bc.cells_visited) << line_type_name(type);
    }
}

TEST(SeededSearch, PreviousFrameSeedsFollowAnOrbitAndAnIsovalueSweep) {
    const Volume v =
        make_phantom("torus", {{"size", 96}, {"extent_mm", 96}, {"major_mm", 24}, {"minor_mm", 9}});
    const Macrocells b(v);
    std::vector<std::uint64_t> cells;
    double worst = 1.0, total = 0.0;
    const int frames = 12;
    for (int f = 0; f < frames; ++f) {
        const Camera cam = perspective_orbit(30 + 6.0 * f, 35 - 2.0 * f);
        const double iso = -1.5 + 3.0 * f / (frames - 1);  // the minor radius sweeps 7.5 … 10.5 mm
        LineFunction fn;
        fn.camera = &cam;
        const std::vector<LineSegment> reference = find_segments_brute(v, b, iso, fn);
        std::vector<LineSegment> found = reference;  // frame 0 starts from brute force
        if (f > 0) {
            SeedingOptions o;
            o.previous_cells = &cells;
            o.seed = std::uint64_t(f);
            found = find_segments_seeded(v, b, iso, fn, o);
            const LineAgreement a = compare_lines(found, reference);
            EXPECT_EQ(a.precision(), 1.0);
            worst = std::min(worst, a.recall());
            total += a.recall();
        }
        cells = segment_cells(found);
    }
    // The loops move by about a cell per frame; seeds from the cells they left walk back to them.
    EXPECT_GE(worst, 0.95);
    EXPECT_GE(total / (frames - 1), 0.98);
    std::printf("previous-frame seeds: recall worst %.4f, mean %.4f\n", worst,
                total / (frames - 1));
}

TEST(SeededSearch, ShortStepsAndFlatFieldsEndProbesWithoutNaN) {
    // A plateau (zero gradient everywhere but one corner) gives probes nothing to follow: they
    // stop.
    Grid g;
    g.dims = ivec3(17);
    Volume v(g, SampleType::float32);
    float* s = v.samples<float>();
    for (std::size_t i = 0; i < v.grid().voxel_count(); ++i) s[i] = 1.0f;
    s[v.linear_index(8, 8, 8)] = 3.0f;
    const Macrocells b(v);
    const Camera cam = perspective_orbit(10, 10);
    LineFunction fn;
    fn.camera = &cam;
    SeedingOptions o;
    o.probes = 200;
    LineCounters c;
    const std::vector<LineSegment> found = find_segments_seeded(v, b, 2.0, fn, o, &c);
    for (const LineSegment& seg : found)
        for (const vec3& p : {seg.a, seg.b}) EXPECT_TRUE(std::isfinite(p.x + p.y + p.z));
    EXPECT_EQ(c.probes, 200u);
    EXPECT_LE(compare_lines(found, find_segments_brute(v, b, 2.0, fn)).matched, found.size());
}

// Every open polyline must end within a cell of the volume's boundary (or, for suggestive
// contours, where the derivative test stops it); every vertex is finite.
void expect_ends_on_boundary(const std::vector<Polyline>& lines, const Volume& v) {
    const Box b = v.grid().world_bounds();
    const double cell = glm::length(v.grid().spacing);
    for (const Polyline& l : lines) {
        for (const vec3& p : l.points) ASSERT_TRUE(std::isfinite(p.x + p.y + p.z));
        if (l.closed || l.type == LineType::suggestive) continue;
        for (const vec3& e : {l.points.front(), l.points.back()}) {
            const vec3 lo = e - b.lo, hi = b.hi - e;
            const double d = std::min({lo.x, lo.y, lo.z, hi.x, hi.y, hi.z});
            EXPECT_LT(d, cell) << "an open line ends inside the volume at " << e.x << " " << e.y
                               << " " << e.z;
        }
    }
}

TEST(LinesStiff, BothFunctionsVanishingAtLatticeNodesStillCloseTheLoop) {
    // A sphere of integer radius on an integer grid, seen exactly along y: the contour is the
    // circle y = 0, and nodes such as (10, 0, 0) have f = 0 and c = 0 at once.
    Grid g;
    g.dims = ivec3(25);
    g.origin = vec3(-12.0);
    Volume v(g, SampleType::float32);
    for (int k = 0; k < 25; ++k)
        for (int j = 0; j < 25; ++j)
            for (int i = 0; i < 25; ++i)
                v.set_value(i, j, k, 10.0 - glm::length(g.index_to_world(vec3(i, j, k))));
    const Macrocells b(v);
    const Camera cam = orthographic_from(vec3(0, -100, 0), vec3(0.0));
    LineFunction fn;
    fn.camera = &cam;
    LineCounters c;
    const std::vector<Polyline> lines = extract_lines(v, b, 0.0, fn, &c);
    expect_ends_on_boundary(lines, v);
    EXPECT_EQ(c.open_ends, 0u);
    EXPECT_GE(lines.size(), 1u);
    SeedingOptions o;
    o.probes = 100;
    const std::vector<LineSegment> ref = find_segments_brute(v, b, 0.0, fn);
    EXPECT_EQ(compare_lines(find_segments_seeded(v, b, 0.0, fn, o), ref).recall(), 1.0);
}

TEST(LinesStiff, ATangentCuttingPlaneAndSaddleCellsGiveFiniteLines) {
    // The plane z = R touches the sphere at one point (a tangential intersection); the
    // Marschner–Lobb signal at high frequency is full of saddle cells.
    const Volume s = make_phantom("sphere", {{"size", 33}, {"extent_mm", 32}, {"radius_mm", 10}});
    const Macrocells sb(s);
    LineFunction plane;
    plane.kind = LineType::plane;
    plane.offset_mm = 10.0;
    expect_ends_on_boundary(extract_lines(s, sb, 0.0, plane), s);
    const Volume ml = make_phantom("marschner_lobb", {{"size", 41}, {"f_m", 10}});
    const Macrocells mb(ml);
    const Camera cam = perspective_orbit(20, 30);
    for (LineType t : {LineType::contour, LineType::suggestive}) {
        LineFunction fn;
        fn.kind = t;
        fn.camera = &cam;
        LineCounters c;
        const std::vector<Polyline> lines = extract_lines(ml, mb, 0.5, fn, &c);
        EXPECT_GT(c.segments, 100u) << line_type_name(t);
        expect_ends_on_boundary(lines, ml);
        SeedingOptions o;
        o.probes = 2000;
        const LineAgreement a = compare_lines(find_segments_seeded(ml, mb, 0.5, fn, o),
                                              find_segments_brute(ml, mb, 0.5, fn));
        EXPECT_EQ(a.precision(), 1.0) << line_type_name(t);
    }
}

}  // namespace
}  // namespace isoink
