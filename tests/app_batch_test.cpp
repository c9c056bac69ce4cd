// `isoink batch`: every output the same bits as `isoink render` of its job, the manifest checked
// before anything renders, shards whose union is the whole batch (from --shard and from a Slurm
// array's environment), resume by input hash (also after SIGKILL), failures that do not stop
// the batch, and the summary.
#include "batch/batch_jobs.h"
#include "core/error.h"
#include "scene/scene.h"
#include "test_util.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace isoink {
namespace {
namespace fs = std::filesystem;

std::string slurp(const std::string& path) { return test::read_file(path); }

// A small scene (a sphere phantom, 40² pixels) and a manifest of n jobs over its azimuth.
struct Batch {
    std::string dir;
    int jobs = 0;
    explicit Batch(const std::string& name, int n) : dir(test::scratch_dir(name)), jobs(n) {
        test::write_text(dir + "/s.json", R"({"volumes": {"s": {"phantom": "sphere", "size": 24}},
            "surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.5}],
            "image": {"width": 40, "height": 40}})");
        fs::create_directories(dir + "/out");
        std::string m = "# azimuths\n\n";
        for (int i = 0; i < n; ++i)
            m += R"({"scene": "s.json", "set": {"camera.orbit.azimuth_deg": )" +
                 std::to_string(10 * i) + R"(}, "output": "out/)" + std::to_string(i) + ".png\"}\n";
        test::write_text(dir + "/m.jsonl", m);
    }
    std::string out(int i) const { return dir + "/out/" + std::to_string(i) + ".png"; }
    nlohmann::json summary(const std::string& name) const {
        return nlohmann::json::parse(slurp(dir + "/" + name));
    }
};

TEST(Batch, EachOutputIsTheBitsOfRenderingItsJob) {
    const Batch b("batch_bits", 3);
    const auto r = test::run_isoink("batch " + b.dir + "/m.jsonl --summary " + b.dir + "/s1.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int i = 0; i < b.jobs; ++i) {
        const std::string alone = b.dir + "/alone.png";
        ASSERT_EQ(test::run_isoink("render " + b.dir + "/s.json --set camera.orbit.azimuth_deg=" +
                                   std::to_string(10 * i) + " -o " + alone)
                      .exit_code,
                  0);
        EXPECT_EQ(slurp(alone), slurp(b.out(i))) << "job " << i;
        EXPECT_TRUE(fs::exists(b.out(i) + ".job"));  // its inputs' hash, beside it
    }
    const auto s = b.summary("s1.json");
    EXPECT_EQ(s["done"], 3);
    EXPECT_EQ(s["skipped"], 0);
    EXPECT_TRUE(s["failed"].empty());
    // The grid form makes the same jobs.
    const auto g =
        test::run_isoink("batch " + b.dir + "/s.json --grid camera.orbit.azimuth_deg=0,10,20 -o '" +
                         b.dir + "/out/g{index:02d}.png'");
    ASSERT_EQ(g.exit_code, 0) << g.err;
    for (int i = 0; i < 3; ++i)
        EXPECT_EQ(slurp(b.dir + "/out/g0" + std::to_string(i) + ".png"), slurp(b.out(i)));
}

// Shared work: a stroke-textured sphere with its silhouette drawn, at two isovalues × two
// azimuths. The volume loads once; the second view of each isovalue takes marching cubes,
// centres, curvature, the BVH and the lines' setup from the first; every output is still the bits
// of rendering its job alone, and every job's report says what it reused.
TEST(Batch, ViewsOfOneSurfaceShareItsVolumeAndTextureButNotTheirBits) {
    const std::string dir = test::scratch_dir("batch_shared");
    test::write_text(dir + "/s.json", R"({"volumes": {"s": {"phantom": "sphere", "size": 32}},
        "surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.5,
                      "texture": {"type": "strokes", "spacing_mm": 3, "length_mm": 5}}],
        "lines": {"surfaces": [0]},
        "image": {"width": 48, "height": 48}})");
    std::string m;
    const double isos[] = {0.0, -2.0}, azimuths[] = {0.0, 50.0};
    for (int i = 0; i < 4; ++i)
        m += R"({"scene": "s.json", "set": {"surfaces[0].isovalue": )" +
             std::to_string(isos[i % 2]) + R"(, "camera.orbit.azimuth_deg": )" +
             std::to_string(azimuths[i / 2]) + R"(}, "output": "out/)" + std::to_string(i) +
             R"(.png", "report": "out/)" + std::to_string(i) + ".json\"}\n";
    test::write_text(dir + "/m.jsonl", m);
    const auto r = test::run_isoink("batch " + dir + "/m.jsonl --summary " + dir + "/sum.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(slurp(dir + "/sum.json"))["volume_loads"], 1);
    for (int i = 0; i < 4; ++i) {
        const std::string alone = dir + "/alone.png";
        ASSERT_EQ(
            test::run_isoink("render " + dir +
                             "/s.json --set surfaces[0].isovalue=" + std::to_string(isos[i % 2]) +
                             " --set camera.orbit.azimuth_deg=" + std::to_string(azimuths[i / 2]) +
                             " -o " + alone)
                .exit_code,
            0);
        EXPECT_EQ(slurp(alone), slurp(dir + "/out/" + std::to_string(i) + ".png")) << "job " << i;
        const auto report =
            nlohmann::json::parse(slurp(dir + "/out/" + std::to_string(i) + ".json"));
        std::map<std::string, nlohmann::json> stages;
        for (const auto& st : report["stages"]) stages[st["name"]] = st;
        const bool later_view = i >= 2;
        for (const char* name : {"load", "macrocells"})
            EXPECT_EQ(stages.at(name).value("reused", false), i > 0) << name << ", job " << i;
        for (const char* name : {"marching_cubes", "centres", "curvature", "bvh"})
            EXPECT_EQ(stages.at(name).value("reused", false), later_view) << name << ", job " << i;
        for (const char* name : {"lines", "raycast"})
            EXPECT_FALSE(stages.at(name).value("reused", false)) << name << ", job " << i;
        // The lines are traced for each view, from the surface's smoothed field made once.
        EXPECT_EQ(stages.at("lines")["setups_reused"], later_view ? 1 : 0) << "job " << i;
    }
}

// The volume cache holds a quarter of the memory limit: jobs over volumes A, B, A load twice
// with room for both, three times when only one fits; the outputs are the same either way.
TEST(Batch, TheVolumeCacheEvictsWithinTheMemoryLimit) {
    const std::string dir = test::scratch_dir("batch_evict");
    for (const char* name : {"a", "b"})
        test::write_text(dir + "/" + name + ".json",
                         std::string(R"({"volumes": {"v": {"phantom": "sphere", "size": )") +
                             (name[0] == 'a' ? "48" : "44") + R"(}},
            "surfaces": [{"volume": "v", "isovalue": 0}], "image": {"width": 32, "height": 32}})");
    test::write_text(dir + "/m.jsonl", R"({"scene": "a.json", "output": "o/1.png"}
{"scene": "b.json", "output": "o/2.png"}
{"scene": "a.json", "set": {"camera.orbit.azimuth_deg": 90}, "output": "o/3.png"})");
    // 48³ float32 samples are 432 KiB: a 4 MiB limit holds both, 1 MiB (a quarter: 256 KiB) none.
    std::map<std::string, std::string> first;
    for (const auto& [limit, loads] : {std::pair{"4M", 2}, std::pair{"1M", 3}}) {
        const auto r = test::run_isoink(std::string("--max-memory ") + limit + " batch " + dir +
                                        "/m.jsonl -q --summary " + dir + "/sum.json");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(nlohmann::json::parse(slurp(dir + "/sum.json"))["volume_loads"], loads) << limit;
        for (const char* out : {"1", "2", "3"}) {
            const std::string bits = slurp(dir + "/o/" + out + ".png");
            if (first.count(out))
                EXPECT_EQ(bits, first[out]) << out;
            else
                first[out] = bits;
        }
    }
}

TEST(Batch, TheManifestIsCheckedBeforeAnythingRenders) {
    const Batch b("batch_check", 2);
    auto refused = [&](const std::string& extra_line, const std::string& expect) {
        test::write_text(b.dir + "/bad.jsonl", slurp(b.dir + "/m.jsonl") + extra_line + "\n");
        const auto r = test::run_isoink("batch " + b.dir + "/bad.jsonl");
        EXPECT_EQ(r.exit_code, 1) << extra_line;
        EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(b.out(0))) << "rendered before the check: " << extra_line;
    };
    // Lines 1–2 are comments and a blank; jobs are lines 3 and 4; the bad one is line 5.
    refused(R"({"scene": "s.json", "output": "out/x.png", "sett": {}})",
            "bad.jsonl:5: unknown key \"sett\"");
    refused(R"({"scene": "s.json", "output": "out/0.png"})", "bad.jsonl:5: writes");
    refused(R"({"scene": "s.json", "output": "out/x.png", "set": {"surfaces[3].isovalue": 1}})",
            "bad.jsonl:5");
    refused("{not json", "bad.jsonl:5: not valid JSON");
    // Deep nesting is refused while parsing (300 000 levels overflowed the stack before).
    const std::string deep(300000, '[');
    refused(R"({"scene": "s.json", "output": "out/x.png", "set": {"a": )" + deep + "}}",
            "bad.jsonl:5: nests deeper than 64 levels");
    // Outputs and reports stay inside the manifest's folder, also through a symbolic link.
    const std::string victim = test::scratch_dir("batch_victim") + "/notes.txt";
    test::write_text(victim, "keep me");
    refused(R"({"scene": "s.json", "output": "out/x.png", "report": ")" + victim + "\"}",
            "\"report\": " + victim + " lies outside the manifest's folder");
    refused(R"({"scene": "s.json", "output": "../batch_victim/x.png"})", "lies outside");
    fs::create_symlink(fs::path(victim).parent_path(), b.dir + "/link");
    refused(R"({"scene": "s.json", "output": "link/notes.png"})", "lies outside");
    EXPECT_EQ(slurp(victim), "keep me");
    // --output-root names the folder that outputs may be written in.
    const std::string elsewhere = fs::path(victim).parent_path().string();
    test::write_text(b.dir + "/up.jsonl",
                     R"({"scene": "s.json", "output": ")" + elsewhere + "/ok.png\"}");
    const auto allowed =
        test::run_isoink("batch " + b.dir + "/up.jsonl --output-root " + elsewhere);
    EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
    EXPECT_TRUE(fs::exists(fs::path(victim).parent_path() / "ok.png"));
    refused(R"({"output": "out/x.png"})", "bad.jsonl:5: expected \"scene\"");
}

TEST(Batch, GridsAndScenesOfAbsurdSizeAreRefused) {
    // Found while writing fuzz_batch: four grids of 20 values make 160 000 jobs, each held,
    // checked and hashed before anything renders; a width of 10⁹ digits allocated a gigabyte.
    std::string values;
    for (int i = 0; i < 20; ++i) values += (i ? "," : "") + std::to_string(i);
    const std::vector<std::string> grids(4, "camera.orbit.azimuth_deg=" + values);
    try {
        grid_jobs("s.json", grids, "out/{index}.png");
        ADD_FAILURE() << "160 000 jobs accepted";
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("more than 100000 jobs (20 × 20 × 20 × 20)"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_EQ(grid_jobs("s.json", {grids[0], grids[0], grids[0]}, "{index}.png").size(), 8000u);
    EXPECT_THROW(grid_jobs("s.json", {grids[0]}, "out/{index:0999999999d}.png"), UsageError);
    EXPECT_EQ(grid_jobs("s.json", {grids[0]}, "{index:012d}.png")[3].output, "000000000003.png");
    // A job's scene that is endless (or a volume named by mistake) is read only to 64 MiB.
    try {
        read_scene_json("/dev/zero");
        ADD_FAILURE() << "/dev/zero read as a scene";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/zero: more than 64 MiB"), std::string::npos)
            << e.what();
    }
}

TEST(Batch, ShardsFromTheFlagAndFromSlurmCoverTheBatchOnce) {
    const Batch b("batch_shards", 5);
    ASSERT_EQ(
        test::run_isoink("batch " + b.dir + "/m.jsonl --shard 0/2 --summary " + b.dir + "/a.json")
            .exit_code,
        0);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(fs::exists(b.out(i)), i % 2 == 0) << i;
    // Task 1 of sbatch --array=0-1, re-submitted alone as --array=1: MIN = MAX = 1, COUNT 1.
    // Its size cannot say N (it would make task 1 shard 0/1, all five jobs): refused until
    // --shard-count gives N, and then the task id is the shard index.
    const auto slurm = [&](const char* id, const char* min, const char* max, const char* count,
                           const char* step, const std::string& args) {
        setenv("SLURM_ARRAY_TASK_ID", id, 1);
        setenv("SLURM_ARRAY_TASK_MIN", min, 1);
        setenv("SLURM_ARRAY_TASK_MAX", max, 1);
        setenv("SLURM_ARRAY_TASK_COUNT", count, 1);
        if (step) setenv("SLURM_ARRAY_TASK_STEP", step, 1);
        const auto r = test::run_isoink("batch " + b.dir + "/m.jsonl " + args);
        for (const char* v : {"ID", "MIN", "MAX", "COUNT", "STEP"})
            unsetenv(("SLURM_ARRAY_TASK_" + std::string(v)).c_str());
        return r;
    };
    const auto partial = slurm("1", "1", "1", "1", nullptr, "");
    EXPECT_EQ(partial.exit_code, 2);
    EXPECT_NE(partial.err.find("--shard-count"), std::string::npos) << partial.err;
    for (int i = 0; i < 5; ++i) EXPECT_EQ(fs::exists(b.out(i)), i % 2 == 0) << i;
    // A stepped array (--array=0-4:2) is not the whole batch either.
    EXPECT_EQ(slurm("2", "0", "4", "3", "2", "").exit_code, 2);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(fs::exists(b.out(i)), i % 2 == 0) << i;
    const auto r =
        slurm("1", "1", "1", "1", nullptr, "--shard-count 2 --summary " + b.dir + "/b.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The whole array 0-1 needs no --shard-count: its task 1 is shard 1/2 again.
    const auto whole_array = slurm("1", "0", "1", "2", "1", "--summary " + b.dir + "/c.json");
    ASSERT_EQ(whole_array.exit_code, 0) << whole_array.err;
    EXPECT_EQ(b.summary("c.json")["shard"]["count"], 2);
    EXPECT_EQ(b.summary("c.json")["shard"]["index"], 1);
    for (int i = 0; i < 5; ++i) EXPECT_TRUE(fs::exists(b.out(i))) << i;
    EXPECT_EQ(b.summary("a.json")["done"], 3);
    EXPECT_EQ(b.summary("b.json")["done"], 2);
    EXPECT_EQ(b.summary("b.json")["shard"]["from"], "Slurm array");
    // The union equals one process's run, bit for bit.
    const Batch whole("batch_whole", 5);
    ASSERT_EQ(test::run_isoink("batch " + whole.dir + "/m.jsonl").exit_code, 0);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(slurp(b.out(i)), slurp(whole.out(i))) << i;
    EXPECT_EQ(test::run_isoink("batch " + b.dir + "/m.jsonl --shard 2/2").exit_code, 2);
}

TEST(Batch, ResumeSkipsFinishedJobsAndRendersChangedOnes) {
    Batch b("batch_resume", 3);
    ASSERT_EQ(test::run_isoink("batch " + b.dir + "/m.jsonl").exit_code, 0);
    ASSERT_EQ(
        test::run_isoink("batch " + b.dir + "/m.jsonl --resume --summary " + b.dir + "/r.json")
            .exit_code,
        0);
    EXPECT_EQ(b.summary("r.json")["skipped"], 3);
    // A changed scene changes every job's hash; a deleted output is rendered again.
    test::write_text(
        b.dir + "/s.json",
        slurp(b.dir + "/s.json").replace(slurp(b.dir + "/s.json").find("0.5"), 3, "0.6"));
    fs::remove(b.out(1));
    ASSERT_EQ(
        test::run_isoink("batch " + b.dir + "/m.jsonl --resume --summary " + b.dir + "/r2.json")
            .exit_code,
        0);
    EXPECT_EQ(b.summary("r2.json")["done"], 3);
    EXPECT_EQ(b.summary("r2.json")["skipped"], 0);
    // Another build of isoink (here a copy: another path and time) trusts none of them.
    const std::string other = b.dir + "/isoink_rebuilt";
    fs::copy_file(ISOINK_BINARY, other);
    const std::string cmd =
        other + " batch " + b.dir + "/m.jsonl --resume -q --summary " + b.dir + "/r3.json";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    EXPECT_EQ(b.summary("r3.json")["done"], 3);
    ASSERT_EQ(
        test::run_isoink("batch " + b.dir + "/m.jsonl --resume --summary " + b.dir + "/r4.json")
            .exit_code,
        0);
    EXPECT_EQ(b.summary("r4.json")["done"], 3);  // and back with the first build
}

// The issue's sequence: render, edit the scene, get killed somewhere in writing the outputs,
// revert the edit, resume. Wherever the kill lands (before the image's rename, between image and
// report, between report and hash, or not at all), the resumed batch ends with the first run's
// image, its report and its hash: a hash is never left beside outputs of other inputs.
TEST(Batch, ResumeAfterAKillAtEachPointOfTheOutputSequence) {
    const Batch b("batch_kill_points", 1);
    test::write_text(b.dir + "/m.jsonl",
                     R"({"scene": "s.json", "output": "out/0.png", "report": "out/0.json"})");
    ASSERT_EQ(test::run_isoink("batch " + b.dir + "/m.jsonl -q").exit_code, 0);
    const std::string image = slurp(b.out(0)), hash = slurp(b.out(0) + ".job");
    const std::string scene = slurp(b.dir + "/s.json");
    std::string edited = scene;
    edited.replace(edited.find("0.5"), 3, "0.9");
    // Commits in a job: 1 the image, 2 the report, 3 the hash; 4 is never reached.
    for (const char* point : {"1", "2", "3", "4"}) {
        test::write_text(b.dir + "/s.json", edited);
        setenv("ISOINK_TEST_KILL_BEFORE_COMMIT", point, 1);
        const auto killed = test::run_isoink("batch " + b.dir + "/m.jsonl -q");
        unsetenv("ISOINK_TEST_KILL_BEFORE_COMMIT");
        EXPECT_EQ(killed.exit_code == 0, std::string(point) == "4") << point;
        test::write_text(b.dir + "/s.json", scene);
        const auto resumed = test::run_isoink("batch " + b.dir + "/m.jsonl --resume -q --summary " +
                                              b.dir + "/r.json");
        ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
        EXPECT_EQ(b.summary("r.json")["done"], 1) << "killed before commit " << point;
        EXPECT_EQ(slurp(b.out(0)), image) << "killed before commit " << point;
        EXPECT_EQ(slurp(b.out(0) + ".job"), hash) << point;
        EXPECT_NE(slurp(b.dir + "/out/0.json").find("\"opacity\": 0.5,"), std::string::npos)
            << point;
    }
    // A deleted report is rendered again too (the hash names it).
    fs::remove(b.dir + "/out/0.json");
    ASSERT_EQ(
        test::run_isoink("batch " + b.dir + "/m.jsonl --resume -q --summary " + b.dir + "/r.json")
            .exit_code,
        0);
    EXPECT_EQ(b.summary("r.json")["done"], 1);
    EXPECT_TRUE(fs::exists(b.dir + "/out/0.json"));
}

TEST(Batch, AKilledBatchResumesToTheSameOutputs) {
    const Batch b("batch_kill", 8);
    const Batch clean("batch_kill_clean", 8);
    ASSERT_EQ(test::run_isoink("batch " + clean.dir + "/m.jsonl --threads 1").exit_code, 0);
    const std::string pid_file = b.dir + "/pid";
    const std::string cmd = "sh -c '" + std::string(ISOINK_BINARY) + " batch " + b.dir +
                            "/m.jsonl --threads 1 -q >/dev/null 2>&1 & echo $! > " + pid_file + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    // Kill it once the first job is finished (its hash file is written after its image).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!fs::exists(b.out(0) + ".job") && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const int pid = std::atoi(slurp(pid_file).c_str());
    ASSERT_GT(pid, 0);
    ::kill(pid, SIGKILL);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    int finished = 0;
    for (int i = 0; i < 8; ++i) finished += fs::exists(b.out(i) + ".job");
    ASSERT_GE(finished, 1);
    // What a killed writer leaves: a temporary that no live process holds locked is removed on
    // resume, whatever its name says (a PID of another namespace, PID 1 of a container, another
    // host); one that a live process holds locked (here this test) is left alone.
    const std::string dead = b.dir + "/out/.7.tmp-otherhost-1-00000000deadbeef.png";
    const std::string old_style = b.dir + "/out/.7.tmp-1-0.png";
    const std::string alive = b.dir + "/out/.7.tmp-thishost-1-00000000cafef00d.png";
    test::write_text(dead, "half");
    test::write_text(old_style, "half");
    test::write_text(alive, "half");
    const int held = ::open(alive.c_str(), O_RDONLY);
    ASSERT_GE(held, 0);
    ASSERT_EQ(flock(held, LOCK_EX | LOCK_NB), 0);
    ASSERT_EQ(
        test::run_isoink("batch " + b.dir + "/m.jsonl --resume --summary " + b.dir + "/s.json")
            .exit_code,
        0);
    const auto s = b.summary("s.json");
    EXPECT_GE(int(s["skipped"]), finished);  // the finished ones were not rendered again
    EXPECT_EQ(int(s["skipped"]) + int(s["done"]), 8);
    EXPECT_GE(int(s["done"]), 1) << "the batch had finished before it was killed";
    EXPECT_GE(int(s["stale_temps_removed"]), 2);
    EXPECT_FALSE(fs::exists(dead));
    EXPECT_FALSE(fs::exists(old_style));
    EXPECT_TRUE(fs::exists(alive));
    ::close(held);
    fs::remove(alive);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(slurp(b.out(i)), slurp(clean.out(i))) << i;
    // Nothing half-written: only outputs, hash files and the summary are left.
    for (const auto& e : fs::directory_iterator(b.dir + "/out"))
        EXPECT_TRUE(e.path().extension() == ".png" || e.path().extension() == ".job") << e.path();
}

TEST(Batch, AFailingJobIsReportedAndTheBatchGoesOn) {
    const Batch b("batch_fail", 2);
    test::write_text(
        b.dir + "/m.jsonl",
        slurp(b.dir + "/m.jsonl") + R"({"scene": "missing.json", "output": "out/m.png"})" + "\n" +
            R"({"scene": "s.json", "output": "out/z.png", "set": {"surfaces[0].opacty": 1}})" +
            "\n");
    const auto r = test::run_isoink("batch " + b.dir + "/m.jsonl --summary " + b.dir + "/s.json");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("m.jsonl:5"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("m.jsonl:6"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("opacty"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(b.out(0)));
    EXPECT_TRUE(fs::exists(b.out(1)));
    const auto s = b.summary("s.json");
    EXPECT_EQ(s["done"], 2);
    ASSERT_EQ(s["failed"].size(), 2u);
    EXPECT_EQ(s["failed"][0]["line"], 5);
    EXPECT_NE(s["failed"][1]["message"].get<std::string>().find("opacty"), std::string::npos);
}

// A job over --job-time-limit is stopped at its next check (here inside its raycast, which alone
// would take seconds), leaves no output, and is reported as failed; the small jobs around it
// still render.
TEST(Batch, AJobOverItsTimeLimitIsStoppedAndTheBatchGoesOn) {
    const Batch b("batch_time_limit", 2);
    test::write_text(b.dir + "/m.jsonl",
                     slurp(b.dir + "/m.jsonl") +
                         R"({"scene": "s.json", "output": "out/big.png", "set": )"
                         R"({"image.width": 3000, "image.height": 3000, "image.samples": 16}})" +
                         "\n");
    const auto start = std::chrono::steady_clock::now();
    const auto r = test::run_isoink("batch " + b.dir + "/m.jsonl --job-time-limit 0.5 --summary " +
                                    b.dir + "/s.json");
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("time limit"), std::string::npos) << r.err;
    EXPECT_LT(seconds, 20.0);
    EXPECT_TRUE(fs::exists(b.out(0)));
    EXPECT_TRUE(fs::exists(b.out(1)));
    EXPECT_FALSE(fs::exists(b.dir + "/out/big.png"));
    const auto s = b.summary("s.json");
    EXPECT_EQ(s["done"], 2);
    ASSERT_EQ(s["failed"].size(), 1u);
}

}  // namespace
}  // namespace isoink
