// The render report: each stage with its wall time, counters, and whether it was skipped; the
// settings used; peak memory. Written as JSON (shape in DESIGN.md).
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <string>
#include <vector>

namespace isoink {

class Report {
public:
    // Starts timing a stage; call end_stage() with its counters when done.
    void begin_stage(const std::string& name);
    nlohmann::json& end_stage();
    void skip_stage(const std::string& name, const std::string& reason);
    // A stage whose products were all taken from an earlier frame or view (key unchanged).
    void reuse_stage(const std::string& name, const std::string& reason);

    // A warning: printed to stderr ("isoink: warning: …") unless echo is off, and listed under
    // "warnings".
    void warn(const std::string& message);
    // Off: warnings are listed, not printed (a sheet's later panels repeat the first one's).
    void set_echo(bool echo) { echo_ = echo; }

    nlohmann::json& settings() { return settings_; }
    nlohmann::json& extra() { return extra_; }
    bool has_stage(const std::string& name, bool* skipped = nullptr) const;

    nlohmann::json to_json() const;
    // Atomic write; throws InputError on failure.
    void write(const std::string& path) const;

private:
    std::vector<nlohmann::json> stages_;
    std::string open_;
    bool echo_ = true;
    std::chrono::steady_clock::time_point start_;
    nlohmann::json settings_ = nlohmann::json::object();
    nlohmann::json extra_ = nlohmann::json::object();
};

}  // namespace isoink
