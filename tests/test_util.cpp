#include "test_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace isoink::test {
namespace fs = std::filesystem;

namespace {
// Removes every scratch folder when the test binary exits.
struct ScratchFolders {
    std::vector<fs::path> paths;
    ~ScratchFolders() {
        std::error_code ec;
        for (const fs::path& p : paths) fs::remove_all(p, ec);
    }
};
ScratchFolders scratch_folders;
}  // namespace

std::string scratch_dir(const std::string& name) {
    static std::atomic<int> counter{0};
    const fs::path p = fs::temp_directory_path() / ("isoink_test_" + std::to_string(getpid()) +
                                                    "_" + std::to_string(counter++) + "_" + name);
    fs::remove_all(p);
    fs::create_directories(p);
    scratch_folders.paths.push_back(p);
    return p.string();
}

std::string shared_data_dir() {
    const char* env = std::getenv("ISOINK_DATA");
    const fs::path p =
        env && *env ? fs::path(env) : fs::path(ISOINK_SOURCE_DIR) / ".." / "shared" / "data";
    return fs::is_directory(p) ? fs::canonical(p).string() : std::string();
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

CommandResult run_isoink(const std::string& args) {
    const std::string dir = scratch_dir("cmd");
    const std::string out = dir + "/out.txt", err = dir + "/err.txt";
    const std::string cmd =
        std::string(ISOINK_BINARY) + " " + args + " >" + out + " 2>" + err + " </dev/null";
    const int status = std::system(cmd.c_str());
    CommandResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_file(out);
    r.err = read_file(err);
    fs::remove_all(dir);
    return r;
}

bool film_is_finite(const Film& film) {
    for (const fvec4& p : film.rgba_data())
        for (int c = 0; c < 4; ++c)
            if (!std::isfinite(p[c])) return false;
    for (float d : film.depth_data())
        if (!std::isfinite(d)) return false;
    return true;
}

void write_text(const std::string& path, const std::string& text) {
    write_bytes(path, text.data(), text.size());
}

void write_bytes(const std::string& path, const void* data, std::size_t n) {
    std::ofstream f(path, std::ios::binary);
    f.write(static_cast<const char*>(data), std::streamsize(n));
}

Grid odd_grid() {
    Grid g;
    g.spacing = vec3(0.7, 2.5, 1.1);
    g.origin = vec3(-3, 4, 1);
    const vec3 axis = glm::normalize(vec3(1, 2, 3));
    const double c = std::cos(0.436), s = std::sin(0.436);
    for (int col = 0; col < 3; ++col) {
        vec3 e(0.0);
        e[col] = 1.0;
        g.direction[col] = e * c + glm::cross(axis, e) * s + axis * glm::dot(axis, e) * (1 - c);
    }
    return g;
}

}  // namespace isoink::test
