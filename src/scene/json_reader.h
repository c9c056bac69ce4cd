// Strict reading of JSON objects: every value is checked for type and range, every key must be
// known, and errors name the JSON path ("surfaces[1].opacity: expected a number in [0, 1]").
#pragma once

#include "core/error.h"
#include "core/math.h"

#include <nlohmann/json.hpp>

#include <set>
#include <string>

namespace isoink {

using nlohmann::json;

// The deepest nesting any JSON that isoink reads may have (scenes, manifest lines, --set and
// --grid values, the Python module's dicts): far beyond a real scene (6 levels), and shallow
// enough that no recursive walk over the value (dump, merge, the parser's checks) can exhaust
// the stack.
constexpr int max_json_depth = 64;

// JSON nested deeper than max_json_depth: refused even where text that is not JSON is taken as a
// plain string (--set, --grid).
class JsonDepthError : public InputError {
public:
    using InputError::InputError;
};

// Parses `text` as JSON (with // and /* */ comments when `comments`); throws InputError
// "context: not valid JSON: …", or JsonDepthError "context: nests deeper than 64 levels" before
// building more.
json parse_json(const std::string& text, const std::string& context, bool comments = false);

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
