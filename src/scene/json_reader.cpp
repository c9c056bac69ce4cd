#include "scene/json_reader.h"

#include "core/error.h"

#include <cmath>

namespace isoink {

json parse_json(const std::string& text, const std::string& context, bool comments) {
    // The callback sees each value's depth as the parser reaches it: refused there, before the
    // rest is built.
    const json::parser_callback_t limit = [&](int depth, json::parse_event_t, json&) {
        if (depth > max_json_depth)
            throw JsonDepthError(context + ": nests deeper than " + std::to_string(max_json_depth) +
                                 " levels of arrays and objects");
        return true;
    };
    try {
        return json::parse(text, limit, true, comments);
    } catch (const json::exception& e) {
        // parse_error, and out_of_range for numbers such as 4e22222222 (a fuzz finding).
        throw InputError(context + ": not valid JSON: " + e.what());
    }
}

std::string describe_json(const json& j) {
    switch (j.type()) {
        case json::value_t::null:
            return "null";
        case json::value_t::boolean:
            return std::string("a boolean ") + (j.get<bool>() ? "true" : "false");
        case json::value_t::string:
            return "a string " + j.dump();
        case json::value_t::array:
            return "an array of " + std::to_string(j.size());
        case json::value_t::object:
            return "an object";
        default:
            return "the number " + j.dump();
    }
}

JsonObject::JsonObject(const json& j, std::string context, std::string path)
    : j_(j), context_(std::move(context)), path_(std::move(path)) {
    if (!j.is_object())
        throw InputError(context_ + ": " + (path_.empty() ? "the top level" : path_) +
                         ": expected an object, found " + describe_json(j));
}

std::string JsonObject::where(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
}

void JsonObject::fail(const std::string& key, const std::string& expected) const {
    const std::string found = j_.contains(key) ? describe_json(j_.at(key)) : "nothing";
    throw InputError(context_ + ": " + where(key) + ": expected " + expected + ", found " + found);
}

// Every key asked about counts as known, present or not, so finish() can list them all.
bool JsonObject::has(const std::string& key) const {
    used_.insert(key);
    return j_.contains(key);
}

const json& JsonObject::raw(const std::string& key) {
    if (!j_.contains(key)) fail(key, "a value");
    used_.insert(key);
    return j_.at(key);
}

double JsonObject::number_required(const std::string& key, double lo, double hi) {
    const json& v = raw(key);
    if (!v.is_number()) fail(key, "a number");
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
        fail(key, "a number in [" + json(lo).dump() + ", " + json(hi).dump() + "]");
    return x;
}

double JsonObject::number(const std::string& key, double fallback, double lo, double hi) {
    return has(key) ? number_required(key, lo, hi) : fallback;
}

int JsonObject::integer(const std::string& key, int fallback, int lo, int hi) {
    if (!has(key)) return fallback;
    const json& v = raw(key);
    if (!v.is_number_integer() &&
        !(v.is_number() && v.get<double>() == std::floor(v.get<double>())))
        fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    const double x = v.get<double>();
    if (x < lo || x > hi)
        fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return int(x);
}

bool JsonObject::boolean(const std::string& key, bool fallback) {
    if (!has(key)) return fallback;
    const json& v = raw(key);
    if (!v.is_boolean()) fail(key, "true or false");
    return v.get<bool>();
}

std::string JsonObject::string_required(const std::string& key) {
    const json& v = raw(key);
    if (!v.is_string()) fail(key, "a string");
    return v.get<std::string>();
}

std::string JsonObject::string(const std::string& key, const std::string& fallback) {
    return has(key) ? string_required(key) : fallback;
}

vec4 JsonObject::numbers(const std::string& key, int n, const vec4& fallback, double lo,
                         double hi) {
    if (!has(key)) return fallback;
    const json& v = raw(key);
    const std::string expected = "an array of " + std::to_string(n) + " numbers in [" +
                                 json(lo).dump() + ", " + json(hi).dump() + "]";
    if (!v.is_array() || int(v.size()) != n) fail(key, expected);
    vec4 out(0.0);
    for (int i = 0; i < n; ++i) {
        if (!v[i].is_number()) fail(key, expected);
        out[i] = v[i].get<double>();
        if (!std::isfinite(out[i]) || out[i] < lo || out[i] > hi) fail(key, expected);
    }
    return out;
}

JsonObject JsonObject::object(const std::string& key) {
    const json& v = raw(key);
    if (!v.is_object()) fail(key, "an object");
    return JsonObject(v, context_, where(key));
}

const json& JsonObject::array(const std::string& key) {
    const json& v = raw(key);
    if (!v.is_array()) fail(key, "an array");
    return v;
}

void JsonObject::finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
        if (used_.count(it.key())) continue;
        std::string known;
        for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
        throw InputError(context_ + ": " + where(it.key()) + ": unknown key" +
                         (known.empty() ? std::string() : "; expected one of: " + known) +
                         " (docs/scene.md)");
    }
}

}  // namespace isoink
