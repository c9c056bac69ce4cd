#include "io/report.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/memory.h"

#include <cstdio>
#include <fstream>

namespace isoink {

void Report::begin_stage(const std::string& name) {
    open_ = name;
    start_ = std::chrono::steady_clock::now();
}

nlohmann::json& Report::end_stage() {
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    stages_.push_back({{"name", open_}, {"seconds", s}, {"skipped", false}});
    open_.clear();
    return stages_.back();
}

void Report::skip_stage(const std::string& name, const std::string& reason) {
    stages_.push_back({{"name", name}, {"seconds", 0.0}, {"skipped", true}, {"reason", reason}});
}

void Report::reuse_stage(const std::string& name, const std::string& reason) {
    stages_.push_back({{"name", name},
                       {"seconds", 0.0},
                       {"skipped", false},
                       {"reused", true},
                       {"reason", reason}});
}

void Report::warn(const std::string& message) {
    if (echo_) std::fprintf(stderr, "isoink: warning: %s\n", message.c_str());
    extra_["warnings"].push_back(message);
}

bool Report::has_stage(const std::string& name, bool* skipped) const {
    for (const auto& s : stages_)
        if (s["name"] == name) {
            if (skipped) *skipped = s["skipped"].get<bool>();
            return true;
        }
    return false;
}

nlohmann::json Report::to_json() const {
    nlohmann::json j = extra_;
    j["stages"] = stages_;
    j["settings"] = settings_;
    j["peak_rss_mb"] = peak_rss_mb();
    return j;
}

void Report::write(const std::string& path) const {
    write_text_file(path, to_json().dump(2) + "\n");
}

}  // namespace isoink
