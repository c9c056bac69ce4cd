// What the scene targets do with a scene that parsed: plan its frames (at most four) with every
// volume known and no prescription, so percent isovalues are refused, and resolve its camera
// over `bounds`. Anything but an InputError escapes as a finding.
#pragma once

#include "core/error.h"
#include "pipeline/frame_plan.h"
#include "scene/scene.h"

#include <algorithm>
#include <map>
#include <string>

namespace isoink::fuzz {

inline void plan_and_frame(const Scene& s, const Box& bounds) {
    std::map<std::string, VolumeFacts> facts;
    for (const VolumeEntry& v : s.volumes) facts[v.name] = VolumeFacts{v.name, std::nullopt};
    for (int f = 0; f < std::max(std::min(s.animation.frames, 4), 1); ++f)
        (void)plan_frame(s, facts, f);
    try {
        const CameraSpec spec =
            resolve_camera(s.camera, bounds, double(s.image.width) / s.image.height);
        (void)Camera(spec, s.image.width, s.image.height);
    } catch (const InputError&) {
    }
}

}  // namespace isoink::fuzz
