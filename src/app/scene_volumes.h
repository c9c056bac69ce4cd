// Loading a scene's volumes: files, phantoms, DICOM RT doses, CT series and structure sets
// (sampled on another volume's grid), only those the surfaces use; and what the frame plans need
// of them (identity, prescription).
#pragma once

#include "app/frame_plan.h"
#include "app/scene.h"
#include "volume/volume.h"

#include <map>
#include <string>

namespace isoink {

// Volumes by name; a structure's grid volume is loaded first. Throws InputError naming the file.
std::map<std::string, Volume> load_scene_volumes(const Scene& scene, nlohmann::json* log = nullptr);

// What the frame plans need of each volume a surface uses, resolved once: its identity (for
// stage keys) and its prescription (given, or read from the RT Plan when a surface gives an
// isovalue in percent). Throws InputError naming an unreadable plan.
std::map<std::string, VolumeFacts> volume_facts(const Scene& scene);

}  // namespace isoink
