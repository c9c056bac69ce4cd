// Stroke centres carried through an isovalue sweep (strokes/carry_centres.h): Newton steps land
// on the new surface, the carried set obeys the Poisson rule and is maximal, most strokes persist
// through a 1 % step where re-seeding keeps almost none, the set is the same at any thread count,
// and an animation's frames do not depend on where a part of it starts.
#include "strokes/carry_centres.h"
#include "strokes/centres.h"
#include "strokes/slabs.h"
#include "surface/marching_cubes.h"
#include "test_util.h"
#include "volume/macrocells.h"
#include "volume/phantoms.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <filesystem>
#include <fstream>
#include <set>

namespace isoink {
namespace {

std::vector<vec3> candidates_of(const Volume& v, double isovalue) {
    const Macrocells blocks(v);
    return triangle_centres(marching_cubes(v, blocks, isovalue));
}

// The dose phantom's centres at 30 Gy (spacing d, seed) and the candidates at `to` Gy.
struct DoseStep {
    Volume dose;
    FieldProbe probe;
    std::vector<vec3> before, candidates;
    DoseStep(int size, double d, std::uint64_t seed, double to)
        : dose(make_phantom("dose", {{"size", double(size)}})),
          probe(dose, Kernel::trilinear),
          before(select_centres(candidates_of(dose, 30.0), d, seed)),
          candidates(candidates_of(dose, to)) {}
};

TEST(CarryCentres, NewtonStepsLandOnTheNewSphere) {
    // R − |p| with R = 24 mm: the isosurface at 0.5 is the sphere of radius 23.5 mm.
    const Volume v = make_phantom("sphere", {{"size", 64}, {"extent_mm", 64}, {"radius_mm", 24}});
    const FieldProbe probe(v, Kernel::trilinear);
    const std::vector<vec3> before = select_centres(candidates_of(v, 0.0), 4.0, 7);
    CentreCarry c;
    const std::vector<vec3> after =
        carry_centres(before, probe, 0.5, 1e-9, candidates_of(v, 0.5), 4.0, 7, &c);
    ASSERT_GT(c.persisted, 0u);
    double worst_value = 0.0, worst_radius = 0.0;
    for (std::size_t k = 0; k < c.persisted; ++k) {
        const Derivatives d = probe.at_world(after[k]);
        worst_value = std::max(worst_value, std::abs(d.value - 0.5) / glm::length(d.gradient));
        worst_radius = std::max(worst_radius, std::abs(glm::length(after[k]) - 23.5));
    }
    EXPECT_LT(worst_value, 0.01 * v.grid().spacing.x);  // the tolerance: 1 % of a voxel
    EXPECT_LT(worst_radius, 0.02);                      // trilinear's own error on the sphere
    // A 0.5 mm step moves each kept centre by about 0.5 mm (along the normal).
    EXPECT_NEAR(c.mean_shift_mm, 0.5, 0.02);
    EXPECT_EQ(c.count, after.size());
    EXPECT_EQ(c.persisted + c.added, c.count);
    EXPECT_EQ(c.persisted + c.dropped, before.size());
}

TEST(CarryCentres, NewtonRefusesPlateausFarMovesAndLeavingTheLattice) {
    Grid g;
    g.dims = ivec3(8);
    Volume flat(g, SampleType::float32);  // all zero
    vec3 p(3.5, 3.5, 3.5);
    EXPECT_FALSE(
        newton_onto_isosurface(FieldProbe(flat, Kernel::trilinear), 1.0, p, 10.0, 1e-9, 0.01));
    EXPECT_EQ(p, vec3(3.5, 3.5, 3.5)) << "left unchanged";
    const Volume s = make_phantom("sphere", {{"size", 32}, {"extent_mm", 64}, {"radius_mm", 24}});
    const FieldProbe probe(s, Kernel::trilinear);
    vec3 q(24, 0, 0);
    EXPECT_FALSE(newton_onto_isosurface(probe, 5.0, q, 2.0, 1e-9, 0.01)) << "5 mm > 2 mm allowed";
    EXPECT_TRUE(newton_onto_isosurface(probe, 5.0, q, 6.0, 1e-9, 0.01));
    EXPECT_NEAR(glm::length(q), 19.0, 0.1);
    vec3 out(24, 0, 0);
    EXPECT_FALSE(newton_onto_isosurface(probe, -20.0, out, 100.0, 1e-9, 0.01))
        << "the isovalue −20 lies outside the box";
}

TEST(CarryCentres, ThePoissonRuleHoldsAndTheSetIsMaximal) {
    const double d = 6.0;
    const DoseStep step(64, d, 3, 33.0);
    const std::vector<vec3>& cand = step.candidates;
    const std::vector<vec3> after = carry_centres(step.before, step.probe, 33.0, 1e-9, cand, d, 3);
    for (std::size_t i = 0; i < after.size(); ++i)
        for (std::size_t j = i + 1; j < after.size(); ++j)
            ASSERT_GE(glm::length(after[i] - after[j]), d) << i << " " << j;
    for (const vec3& c : cand) {
        double nearest = 1e300;
        for (const vec3& a : after) nearest = std::min(nearest, glm::length(a - c));
        ASSERT_LT(nearest, d) << "a gap the refill missed";
    }
}

TEST(CarryCentres, MostStrokesPersistThroughAOnePercentStepAndReseedingKeepsFew) {
    const double d = 3.5;
    const DoseStep step(96, d, 1, 30.3);
    const std::vector<vec3>& before = step.before;
    const std::vector<vec3>& cand = step.candidates;
    CentreCarry carried;
    carry_centres(before, step.probe, 30.3, 1e-9, cand, d, 1, &carried);
    EXPECT_GE(double(carried.persisted), 0.9 * double(before.size()))
        << carried.persisted << " of " << before.size();
    // The still at 30.3 Gy, against the centres at 30 Gy: centres within half a millimetre.
    const CentreCarry reseeded = match_centres(before, select_centres(cand, d, 1), 0.5);
    EXPECT_LT(double(reseeded.persisted), 0.2 * double(before.size()))
        << reseeded.persisted << " of " << before.size();
}

TEST(CarryCentres, CarriedCentresKeepTheirIdsAndRandomStrokesTheirDirections) {
    const DoseStep step(64, 5.0, 2, 30.6);
    std::vector<std::uint64_t> first_ids(step.before.size());
    for (std::size_t i = 0; i < first_ids.size(); ++i) first_ids[i] = 1000 + 3 * i;
    std::vector<std::uint64_t> ids;
    CentreCarry c;
    const std::vector<vec3> after = carry_centres(step.before, step.probe, 30.6, 1e-9,
                                                  step.candidates, 5.0, 2, &c, &first_ids, &ids);
    ASSERT_EQ(ids.size(), after.size());
    ASSERT_GT(c.persisted, 0u);
    ASSERT_GT(c.added, 0u);
    const std::uint64_t max_first = first_ids.back();
    std::set<std::uint64_t> seen;
    for (std::size_t k = 0; k < after.size(); ++k) {
        EXPECT_TRUE(seen.insert(ids[k]).second) << "ids are unique";
        if (k < c.persisted)
            EXPECT_TRUE(ids[k] >= 1000 && ids[k] <= max_first && (ids[k] - 1000) % 3 == 0);
        else
            EXPECT_GT(ids[k], max_first) << "a new centre gets an unused id";
    }
    // A random stroke's direction depends on its id, not on where it sits in the list; without
    // ids the indices are the ids (a still's strokes).
    const std::vector<vec3> centres = {vec3(0, 0, 0), vec3(10, 0, 0), vec3(20, 0, 0)};
    const std::vector<vec3> normals(3, vec3(0, 0, 1));
    StrokeStyle style;
    const Slabs all = random_slabs(centres, normals, style, 7);
    const std::vector<std::uint64_t> same = {0, 1, 2}, later = {2};
    const Slabs indexed = random_slabs(centres, normals, style, 7, &same);
    const Slabs one = random_slabs({centres[2]}, {normals[2]}, style, 7, &later);
    EXPECT_EQ(all.axis_l, indexed.axis_l);
    EXPECT_EQ(one.axis_l[0], all.axis_l[2]);
    EXPECT_NE(all.axis_l[0], all.axis_l[1]);
}

TEST(CarryCentres, AreTheSameAtAnyThreadCount) {
    const DoseStep step(96, 2.0, 5, 31.0);
    const std::vector<vec3>& before = step.before;
    const std::vector<vec3>& cand = step.candidates;
    const FieldProbe& probe = step.probe;
    std::vector<vec3> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = carry_centres(before, probe, 31.0, 1e-9, cand, 2.0, 5);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = carry_centres(before, probe, 31.0, 1e-9, cand, 2.0, 5);
    }
    EXPECT_EQ(one, two);
}

TEST(CarryCentres, AnimationFramesDoNotDependOnWhereThePartStarts) {
    namespace fs = std::filesystem;
    const std::string dir = test::scratch_dir("carry");
    // A dose isovalue sweep in 1 % steps with strokes; the frames as a whole, then 2:3 alone.
    const std::string scene = R"({"volumes": {"d": {"phantom": "dose", "size": 64}},
        "surfaces": [{"volume": "d", "isovalue": 30, "opacity": 0.5,
                      "texture": {"type": "strokes", "spacing_mm": 5, "length_mm": 9}}],
        "image": {"width": 96, "height": 96, "samples": 1},
        "camera": {"orbit": {"azimuth_deg": 30, "elevation_deg": 20, "distance_mm": 330}},
        "animation": {"frames": 4, "surfaces": [{"isovalue": [30, 30.9]}]STROKES},
        "output": "OUT_%d.png"})";
    auto write = [&](const std::string& name, const std::string& strokes) {
        std::string s = scene;
        s.replace(s.find("STROKES"), 7, strokes);
        s.replace(s.find("OUT"), 3, name);
        test::write_text(dir + "/" + name + ".json", s);
    };
    write("all", "");
    write("part", "");
    write("reseed", R"(, "strokes": "reseed")");
    auto r = test::run_isoink("render " + dir + "/all.json --report " + dir + "/all.report.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = test::run_isoink("render " + dir + "/part.json --frames 2:3 --report " + dir +
                         "/part.report.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = test::run_isoink("render " + dir + "/reseed.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int f : {2, 3})
        EXPECT_EQ(test::read_file(dir + "/all_" + std::to_string(f) + ".png"),
                  test::read_file(dir + "/part_" + std::to_string(f) + ".png"))
            << "frame " << f;
    // Frame 0 is the still either way; later carried frames are not the re-seeded ones.
    EXPECT_EQ(test::read_file(dir + "/all_0.png"), test::read_file(dir + "/reseed_0.png"));
    EXPECT_NE(test::read_file(dir + "/all_2.png"), test::read_file(dir + "/reseed_2.png"));
    // A re-seeded frame is the still at that frame's isovalue.
    std::string still = scene;
    still.replace(still.find("STROKES"), 7, "");
    still.replace(still.find("OUT_%d"), 6, "still");
    nlohmann::json doc = nlohmann::json::parse(still);
    doc.erase("animation");
    doc["surfaces"][0]["isovalue"] = 30.6;
    test::write_text(dir + "/still.json", doc.dump());
    r = test::run_isoink("render " + dir + "/still.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(test::read_file(dir + "/still.png"), test::read_file(dir + "/reseed_2.png"));
    // The report: per frame, how many strokes persisted; the part says what it replayed.
    std::ifstream in(dir + "/all.report.json");
    const nlohmann::json report = nlohmann::json::parse(in);
    const auto& frames = report.at("frames");
    ASSERT_EQ(frames.size(), 4u);
    for (std::size_t i = 1; i < frames.size(); ++i) {
        const auto& s = frames[i].at("strokes");
        EXPECT_EQ(s.at("mode"), "carry");
        EXPECT_GE(s.at("persisted").get<double>(),
                  0.9 * frames[i - 1]["strokes"]["count"].get<double>())
            << "frame " << i;
        EXPECT_EQ(s.at("persisted").get<int>() + s.at("added").get<int>(),
                  s.at("count").get<int>());
        EXPECT_GT(s.at("mean_shift_px").get<double>(), 0.0);
    }
    std::ifstream pin(dir + "/part.report.json");
    const nlohmann::json part = nlohmann::json::parse(pin);
    EXPECT_EQ(part.at("strokes_replayed").at("frames").get<int>(), 2);
}

}  // namespace
}  // namespace isoink
