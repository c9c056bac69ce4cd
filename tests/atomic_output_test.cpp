// Outputs are written to a temporary file and renamed: a render killed at any moment leaves the
// previous image (byte for byte) or, when there was none, no image, never a partial file.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "test_util.h"

extern char** environ;

namespace isoink {
namespace {
namespace fs = std::filesystem;

std::string read_all(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

// Starts isoink with the arguments, kills it with SIGKILL after `delay`, and reaps it. True when
// it was still running when killed.
bool kill_after(const std::vector<std::string>& args, std::chrono::milliseconds delay) {
    std::vector<char*> argv;
    std::string bin = ISOINK_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    if (posix_spawn(&pid, bin.c_str(), &actions, nullptr, argv.data(), environ) != 0) return false;
    posix_spawn_file_actions_destroy(&actions);
    std::this_thread::sleep_for(delay);
    const bool running = kill(pid, SIGKILL) == 0;
    int status = 0;
    waitpid(pid, &status, 0);
    return running && WIFSIGNALED(status);
}

TEST(AtomicOutput, AKilledRenderLeavesTheOldImageOrNone) {
    const std::string dir = test::scratch_dir("atomic_kill");
    // Big enough that writing the PNG takes a good share of the run.
    test::write_text(dir + "/big.json", R"({"volumes": {"s": {"phantom": "sphere", "size": 16}},
        "surfaces": [{"volume": "s", "isovalue": 0}],
        "image": {"width": 2000, "height": 2000, "samples": 1}, "output": "out.png"})");
    const std::string out = dir + "/out.png";
    // A complete run first: its time spreads the kills over the whole run, and its image is the
    // "old" file the killed runs must leave intact.
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(test::run_isoink("render " + dir + "/big.json -q").exit_code, 0);
    const auto run_ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
    const std::string old = read_all(out);
    ASSERT_GT(old.size(), 1000u);
    int killed = 0, mid_write = 0;
    // Kills spread over the later part of the run, where the image is encoded and written.
    for (int i = 0; i < 8; ++i) {
        const auto delay = run_ms * (3 + i) / 11;
        for (const bool with_old : {true, false}) {
            if (with_old) std::ofstream(out, std::ios::binary) << old;
            else fs::remove(out);
            if (!kill_after({"render", dir + "/big.json", "-q", "-o", out}, std::chrono::milliseconds(delay))) continue;
            ++killed;
            if (with_old) {
                ASSERT_TRUE(fs::exists(out)) << "killed after " << delay.count() << " ms: the old image is gone";
                EXPECT_EQ(read_all(out), old) << "killed after " << delay.count() << " ms: the image changed";
            } else {
                EXPECT_FALSE(fs::exists(out)) << "killed after " << delay.count() << " ms: an image appeared";
            }
            // A temporary file left behind shows the kill landed while the image was being written.
            for (const auto& e : fs::directory_iterator(dir))
                if (e.path().filename().string().rfind(".out.tmp-", 0) == 0) {
                    ++mid_write;
                    fs::remove(e.path());
                }
        }
    }
    EXPECT_GT(killed, 8);
    EXPECT_GT(mid_write, 0) << "no kill landed while the output was being written; the test proved nothing";
    std::printf("killed %d runs, %d of them while writing\n", killed, mid_write);
}

}  // namespace
}  // namespace isoink
