#include "scene/scene_overrides.h"

#include "core/error.h"
#include "strokes/texture_table.h"

#include <vector>

namespace isoink {
namespace {

struct Step {
    std::string key;
    long index = -1;  // ≥ 0: an array element
};

std::vector<Step> parse_path(const std::string& path, const std::string& assignment) {
    std::vector<Step> steps;
    std::string token;
    auto flush = [&] {
        if (token.empty()) return;
        const bool numeric = token.find_first_not_of("0123456789") == std::string::npos;
        steps.push_back(numeric ? Step{"", std::stol(token)} : Step{token, -1});
        token.clear();
    };
    for (std::size_t i = 0; i < path.size(); ++i) {
        const char c = path[i];
        if (c == '.') {
            flush();
        } else if (c == '[') {
            flush();
            const auto close = path.find(']', i);
            if (close == std::string::npos || close == i + 1)
                throw UsageError("--set " + assignment + ": unclosed '[' in the key path");
            const std::string n = path.substr(i + 1, close - i - 1);
            if (n.find_first_not_of("0123456789") != std::string::npos)
                throw UsageError("--set " + assignment + ": expected an array index, found '" + n +
                                 "'");
            steps.push_back(Step{"", std::stol(n)});
            i = close;
        } else {
            token += c;
        }
    }
    flush();
    if (steps.empty()) throw UsageError("--set " + assignment + ": empty key path");
    return steps;
}

}  // namespace

void set_override(json& doc, const std::string& path, const json& value,
                  const std::string& assignment) {
    json* node = &doc;
    const auto steps = parse_path(path, assignment);
    // null removes a key (so another key of a pair can take its place), where there is one.
    if (value.is_null() && steps.back().index < 0) {
        json* parent = &doc;
        for (std::size_t i = 0; i + 1 < steps.size() && parent; ++i) {
            const Step& s = steps[i];
            if (s.index >= 0)
                parent = parent->is_array() && s.index < long(parent->size())
                             ? &(*parent)[std::size_t(s.index)]
                             : nullptr;
            else
                parent =
                    parent->is_object() && parent->contains(s.key) ? &(*parent)[s.key] : nullptr;
        }
        if (parent && parent->is_object()) parent->erase(steps.back().key);
        return;
    }
    for (const Step& s : steps) {
        if (s.index >= 0) {
            if (!node->is_array() || s.index >= long(node->size()))
                throw UsageError("--set " + assignment + ": no array element [" +
                                 std::to_string(s.index) + "] in the scene");
            node = &(*node)[std::size_t(s.index)];
        } else {
            if (node->is_null()) *node = json::object();
            if (!node->is_object())
                throw UsageError("--set " + assignment + ": '" + s.key +
                                 "' is inside a non-object");
            node = &(*node)[s.key];
        }
    }
    *node = value;
}

void apply_override(json& doc, const std::string& assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        throw UsageError("--set " + assignment + ": expected key.path=value");
    const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
    json value;
    try {
        value = parse_json(text, "--set " + path);
    } catch (const JsonDepthError&) {
        throw;
    } catch (const InputError&) {  // not JSON (or a number out of range): the text itself
        value = text;
    }
    set_override(doc, path, value, assignment);
}

void set_panel_texture(Scene& scene, std::size_t surface, const std::string& texture,
                       const std::string& who) {
    SurfaceEntry& s = scene.surfaces.at(surface);
    if (texture == "opaque") {
        s.opacity = 1.0;
        s.texture.type = TextureType::none;
        return;
    }
    const TextureKind* kind = find_texture_kind(texture);
    if (!kind)
        throw UsageError(who + ": --textures: unknown '" + texture + "'; expected opaque or " +
                         texture_type_names());
    s.texture.type = kind->type;
}

}  // namespace isoink
