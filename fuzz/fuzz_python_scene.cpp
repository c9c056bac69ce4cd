// The Python module's scene path: its entry, parse_caller_scene, with two volumes the caller
// passed as arrays ("ct", int16, and "dose", float32, 6 × 5 × 4 each). Any text either parses —
// and then its frames plan and its camera resolves — or is refused with an InputError.
#include "core/error.h"
#include "fuzz_input.h"
#include "fuzz_scene_checks.h"
#include "scene/scene.h"

#include <cstdint>
#include <memory>
#include <string>

using namespace isoink;

namespace {

const ProvidedVolumes& provided() {
    static const ProvidedVolumes volumes = [] {
        Grid g;
        g.dims = ivec3(6, 5, 4);
        g.spacing = vec3(2.0, 2.0, 3.0);
        auto ct = std::make_shared<Volume>(g, SampleType::int16);
        auto dose = std::make_shared<Volume>(g, SampleType::float32);
        for (std::size_t i = 0; i < g.voxel_count(); ++i) {
            ct->samples<std::int16_t>()[i] = std::int16_t(int(i % 7) * 100 - 300);
            dose->samples<float>()[i] = float(i % 11);
        }
        ct->source = dose->source = "a numpy array";
        return ProvidedVolumes{{"ct", ct}, {"dose", dose}};
    }();
    return volumes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::limit_memory();
    try {
        const Scene s =
            parse_caller_scene(std::string(reinterpret_cast<const char*>(data), size), provided());
        fuzz::plan_and_frame(s, Box{vec3(0.0), vec3(10.0, 8.0, 9.0)});
    } catch (const InputError&) {
    }
    return 0;
}
