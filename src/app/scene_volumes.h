// Loading a scene's volumes: files, phantoms, DICOM RT doses, CT series and structure sets
// (sampled on another volume's grid), only those the surfaces use; and isovalues given in
// percent of a prescription turned into stored units.
#pragma once

#include "app/scene.h"
#include "volume/volume.h"

#include <map>
#include <string>

namespace isoink {

// Volumes by name; a structure's grid volume is loaded first. Throws InputError naming the file.
std::map<std::string, Volume> load_scene_volumes(const Scene& scene, nlohmann::json* log = nullptr);

// Replaces each isovalue_percent by its value in Gy from the volume's prescription_gy or plan.
// Throws InputError naming the surface when the volume states no prescription.
void resolve_isovalues(Scene& scene);

}  // namespace isoink
