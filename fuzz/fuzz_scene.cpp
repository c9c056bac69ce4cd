// The scene parser: any JSON document either parses into a scene or is refused with an
// InputError naming its path; a parsed scene's frames and camera resolve without trouble.
#include "core/error.h"
#include "fuzz_input.h"
#include "pipeline/frame_plan.h"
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
        const int frames = std::min(s.animation.frames, 4);
        // Plans with every volume known and no prescription: percent isovalues are refused.
        std::map<std::string, VolumeFacts> facts;
        for (const VolumeEntry& v : s.volumes) facts[v.name] = VolumeFacts{v.name, std::nullopt};
        for (int f = 0; f < std::max(frames, 1); ++f) (void)plan_frame(s, facts, f);
        Box b{vec3(-10.0), vec3(10.0)};
        try {
            const CameraSpec spec =
                resolve_camera(s.camera, b, double(s.image.width) / s.image.height);
            (void)Camera(spec, s.image.width, s.image.height);
        } catch (const InputError&) {
        }
    } catch (const InputError&) {
    }
    return 0;
}
