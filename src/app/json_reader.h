// Strict reading of JSON objects: every value is checked for type and range, every key must be
// known, and errors name the JSON path ("surfaces[1].opacity: expected a number in [0, 1]").
#pragma once

#include "core/math.h"

#include <nlohmann/json.hpp>

#include <set>
#include <string>

namespace isoink {

using nlohmann::json;

// Describes a JSON value's type for messages: "a string \"abc\"", "an array", ...
std::string describe_json(const json& j);

class JsonObject {
public:
    // `context` prefixes every message (the scene file); `path` is this object's JSON path.
    // Throws InputError when j is not an object.
    JsonObject(const json& j, std::string context, std::string path);

    bool has(const std::string& key) const;
    const json& raw(const std::string& key);  // marks the key used; throws when missing
    double number(const std::string& key, double fallback, double lo = -1e300, double hi = 1e300);
    double number_required(const std::string& key, double lo = -1e300, double hi = 1e300);
    int integer(const std::string& key, int fallback, int lo, int hi);
    bool boolean(const std::string& key, bool fallback);
    std::string string(const std::string& key, const std::string& fallback);
    std::string string_required(const std::string& key);
    // Exactly `n` numbers in [lo, hi].
    vec4 numbers(const std::string& key, int n, const vec4& fallback, double lo = -1e300,
                 double hi = 1e300);
    JsonObject object(const std::string& key);
    const json& array(const std::string& key);  // throws when missing or not an array

    // Throws InputError naming the first key that was never read.
    void finish() const;

    std::string where(const std::string& key) const;  // "path.key"
    [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
    const std::string& context() const { return context_; }
    const std::string& path() const { return path_; }
    const json& value() const { return j_; }

private:
    const json& j_;
    std::string context_, path_;
    mutable std::set<std::string> used_;
};

}  // namespace isoink
