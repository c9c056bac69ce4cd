// Outputs are written to a temporary file and renamed: a render killed while it writes leaves the
// previous image (byte for byte) or, when there was none, no image, never a partial file.
#include "core/atomic_file.h"
#include "core/error.h"
#include "test_util.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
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

// Temporary names are unique without trusting PIDs (another PID namespace, another host), are
// created exclusively, and are held locked while their writer lives: the stale-file sweep
// removes a killed writer's file and leaves a live one's alone.
TEST(AtomicOutput, TemporariesAreUniqueExclusiveAndLockedWhileTheirWriterLives) {
    const std::string dir = test::scratch_dir("atomic_names");
    const std::string target = dir + "/a.png";
    std::set<std::string> names;
    {
        std::vector<std::unique_ptr<AtomicOutput>> outs;
        for (int i = 0; i < 200; ++i) {
            outs.push_back(std::make_unique<AtomicOutput>(target));
            names.insert(outs.back()->temp_path());
            EXPECT_TRUE(fs::is_regular_file(outs.back()->temp_path()));
        }
        EXPECT_EQ(names.size(), 200u);
        // A killed writer's file (nobody holds it locked), named as another host would name it,
        // or with PID 1 as a container's first process has: removed. The live 200: kept.
        test::write_text(dir + "/.a.tmp-otherhost-1-0123456789abcdef.png", "half");
        test::write_text(dir + "/.a.tmp-1-0.png", "half");
        EXPECT_EQ(remove_stale_temps(target), 2);
        for (const std::string& n : names) EXPECT_TRUE(fs::exists(n)) << n;
    }
    for (const std::string& n : names) EXPECT_FALSE(fs::exists(n)) << n;  // none committed
    EXPECT_FALSE(fs::exists(target));
}

// A temporary file replaced by a link (to a file the writer must not touch) is not moved into
// place, and what the link points at is left as it was.
TEST(AtomicOutput, ATemporaryReplacedByALinkIsNotCommitted) {
    const std::string dir = test::scratch_dir("atomic_link");
    const std::string victim = dir + "/victim.txt", target = dir + "/a.txt";
    test::write_text(victim, "keep me");
    AtomicOutput out(target);
    fs::remove(out.temp_path());
    fs::create_symlink(victim, out.temp_path());
    EXPECT_THROW(out.commit(), InputError);
    EXPECT_FALSE(fs::exists(target));
    EXPECT_EQ(read_all(victim), "keep me");
}

// A write that fails (here the file-size limit, as a full disk would) is an error, and the old
// file stays: the text is written through the descriptor, every write and the fsync checked,
// instead of leaving an ofstream's last buffer to its destructor.
TEST(AtomicOutput, AWriteThatFailsIsAnErrorAndKeepsTheOldFile) {
    const std::string dir = test::scratch_dir("atomic_full");
    const std::string path = dir + "/report.json";
    test::write_text(path, "old");
    const pid_t child = fork();
    if (child == 0) {
        signal(SIGXFSZ, SIG_IGN);  // writes past the limit fail with EFBIG instead
        struct rlimit limit {
            1000, 1000
        };
        setrlimit(RLIMIT_FSIZE, &limit);
        try {
            write_text_file(path, std::string(5000, 'x'));
        } catch (const InputError& e) {
            _exit(std::string(e.what()).find(path) != std::string::npos ? 42 : 43);
        }
        _exit(0);
    }
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 42) << "0: the failed write was committed as the report";
    EXPECT_EQ(read_all(path), "old");
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename(), "report.json") << "a temporary was left: " << e.path();
}

}  // namespace
}  // namespace isoink
