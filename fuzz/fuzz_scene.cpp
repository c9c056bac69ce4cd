// The scene parser: any JSON document either parses into a scene or is refused with an
// InputError naming its path; a parsed scene's frames and camera resolve without trouble.
#include "core/error.h"
#include "fuzz_input.h"
#include "fuzz_scene_checks.h"
#include "scene/scene.h"

#include <cstdint>
#include <string>

using namespace isoink;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::limit_memory();
    try {
        const json doc =
            parse_scene_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
        const Scene s = parse_scene(doc, "fuzz.json", "/base");
        fuzz::plan_and_frame(s, Box{vec3(-10.0), vec3(10.0)});
    } catch (const InputError&) {
    }
    return 0;
}
