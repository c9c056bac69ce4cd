#include "core/atomic_file.h"

#include "core/error.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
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

AtomicOutput::AtomicOutput(const std::string& final_path) : final_(final_path) {
    static std::atomic<int> counter{0};
    const fs::path p(final_path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (!fs::is_directory(dir))
        throw InputError(final_path + ": the folder " + dir.string() + " does not exist");
    const std::string ext = file_extension(final_path);
    std::string stem = p.filename().string();
    stem = stem.substr(0, stem.size() - ext.size());
    temp_ = (dir / ("." + stem + ".tmp-" + std::to_string(getpid()) + "-" +
                    std::to_string(counter++) + ext))
                .string();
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
