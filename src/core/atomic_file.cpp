#include "core/atomic_file.h"

#include "core/error.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace isoink {
namespace fs = std::filesystem;

std::string file_extension(const std::string& path) {
    std::string name = fs::path(path).filename().string();
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    for (const char* compound : {".nii.gz", ".raw.gz", ".tar.gz"}) {
        const std::string c(compound);
        if (name.size() > c.size() && name.compare(name.size() - c.size(), c.size(), c) == 0)
            return c;
    }
    const auto dot = name.rfind('.');
    if (dot == std::string::npos || dot == 0) return "";
    return name.substr(dot);
}

namespace {

// A temporary file is ".STEM.tmp-PID-N.EXT" beside the target.
struct TempName {
    fs::path dir;
    std::string prefix, ext;  // ".STEM.tmp-" and ".EXT"
};
TempName temp_name(const std::string& final_path) {
    const fs::path p(final_path);
    const std::string ext = file_extension(final_path);
    std::string stem = p.filename().string();
    stem = stem.substr(0, stem.size() - ext.size());
    return {p.has_parent_path() ? p.parent_path() : fs::path("."), "." + stem + ".tmp-", ext};
}

}  // namespace

AtomicOutput::AtomicOutput(const std::string& final_path) : final_(final_path) {
    static std::atomic<int> counter{0};
    const TempName t = temp_name(final_path);
    if (!fs::is_directory(t.dir))
        throw InputError(final_path + ": the folder " + t.dir.string() + " does not exist");
    temp_ =
        (t.dir / (t.prefix + std::to_string(getpid()) + "-" + std::to_string(counter++) + t.ext))
            .string();
}

int remove_stale_temps(const std::string& final_path) {
    const TempName t = temp_name(final_path);
    std::error_code ec;
    int removed = 0;
    for (const fs::directory_entry& e : fs::directory_iterator(t.dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.compare(0, t.prefix.size(), t.prefix) != 0 || name.size() < t.ext.size() ||
            name.compare(name.size() - t.ext.size(), t.ext.size(), t.ext) != 0)
            continue;
        // PID-N between the prefix and the extension; the process must be gone.
        const std::string middle =
            name.substr(t.prefix.size(), name.size() - t.prefix.size() - t.ext.size());
        const auto dash = middle.find('-');
        if (dash == std::string::npos || dash == 0 ||
            middle.find_first_not_of("0123456789-") != std::string::npos)
            continue;
        const long pid = std::strtol(middle.substr(0, dash).c_str(), nullptr, 10);
        if (pid <= 0 || kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;
        if (fs::remove(e.path(), ec)) ++removed;
    }
    return removed;
}

AtomicOutput::~AtomicOutput() {
    if (!committed_) std::remove(temp_.c_str());
}

void write_text_file(const std::string& path, const std::string& text) {
    AtomicOutput out(path);
    {
        std::ofstream f(out.temp_path());
        f << text;
        if (!f) throw InputError(path + ": could not write");
    }
    out.commit();
}

void AtomicOutput::commit() {
    std::error_code ec;
    fs::rename(temp_, final_, ec);
    if (ec)
        throw InputError(final_ + ": could not move the finished file into place: " + ec.message());
    committed_ = true;
}

}  // namespace isoink
