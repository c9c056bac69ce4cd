// Outputs are written to a temporary file and renamed: a render killed while it writes leaves the
// previous image (byte for byte) or, when there was none, no image, never a partial file.
#include "test_util.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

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

// Whether `dir` holds a temporary output file (".out.tmp-<pid>-<n>.png").
bool temp_file_in(const std::string& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().rfind(".out.tmp-", 0) == 0) return true;
    return false;
}

// Starts isoink with the arguments, waits until its temporary output appears (it is writing the
// image), waits `extra` more, kills it with SIGKILL and reaps it. True when it was killed while
// still running; `mid_write` tells whether the temporary file was there when it died.
bool kill_while_writing(const std::vector<std::string>& args, const std::string& dir,
                        std::chrono::milliseconds extra, bool& mid_write) {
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
    const int rc = posix_spawn(&pid, bin.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return false;
    int status = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
    while (!temp_file_in(dir)) {
        if (waitpid(pid, &status, WNOHANG) == pid) return false;  // finished before we saw it write
        if (std::chrono::steady_clock::now() > deadline) break;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    std::this_thread::sleep_for(extra);
    const bool running = kill(pid, SIGKILL) == 0;
    waitpid(pid, &status, 0);
    mid_write = temp_file_in(dir);
    return running && WIFSIGNALED(status);
}

TEST(AtomicOutput, AKilledRenderLeavesTheOldImageOrNone) {
    const std::string dir = test::scratch_dir("atomic_kill");
    // Big enough that writing the PNG takes a good share of the run.
    test::write_text(dir + "/big.json", R"({"volumes": {"s": {"phantom": "sphere", "size": 16}},
        "surfaces": [{"volume": "s", "isovalue": 0}],
        "image": {"width": 2000, "height": 2000, "samples": 1}, "output": "out.png"})");
    const std::string out = dir + "/out.png";
    // A complete run first: its image is the "old" file the killed runs must leave intact.
    ASSERT_EQ(test::run_isoink("render " + dir + "/big.json -q").exit_code, 0);
    const std::string old = read_all(out);
    ASSERT_GT(old.size(), 1000u);
    int killed = 0, mid_write = 0;
    // Each run is killed once its temporary file appears, at a few delays into the write.
    for (int i = 0; i < 4; ++i) {
        for (const bool with_old : {true, false}) {
            if (with_old)
                std::ofstream(out, std::ios::binary) << old;
            else
                fs::remove(out);
            bool writing = false;
            if (!kill_while_writing({"render", dir + "/big.json", "-q", "-o", out}, dir,
                                    std::chrono::milliseconds(5 * i), writing))
                continue;
            ++killed;
            mid_write += writing;
            if (with_old) {
                ASSERT_TRUE(fs::exists(out))
                    << "killed " << 5 * i << " ms into the write: the old image is gone";
                EXPECT_EQ(read_all(out), old)
                    << "killed " << 5 * i << " ms into the write: the image changed";
            } else {
                EXPECT_FALSE(fs::exists(out))
                    << "killed " << 5 * i << " ms into the write: an image appeared";
            }
            for (const auto& e : fs::directory_iterator(dir))
                if (e.path().filename().string().rfind(".out.tmp-", 0) == 0) fs::remove(e.path());
        }
    }
    EXPECT_GE(killed, 4);
    EXPECT_GT(mid_write, 0)
        << "no kill landed while the output was being written; the test proved nothing";
    std::printf("killed %d runs, %d of them while writing\n", killed, mid_write);
}

}  // namespace
}  // namespace isoink
