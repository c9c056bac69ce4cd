// Loading a scene's volumes: files, phantoms, DICOM RT doses, CT series and structure sets
// (sampled on another volume's grid), only those the surfaces use; and what the frame plans need
// of them (identity, prescription).
#pragma once

#include "io/report.h"
#include "pipeline/frame_plan.h"
#include "scene/scene.h"
#include "volume/macrocells.h"
#include "volume/volume.h"

#include <map>
#include <set>
#include <string>
#include <vector>

namespace isoink {

// Volumes by name; a structure's grid volume is loaded first. Throws InputError naming the file.
std::map<std::string, Volume> load_scene_volumes(const Scene& scene, nlohmann::json* log = nullptr);

// The scene entry that reads `path` as the command line does: a folder is a CT series, a DICOM
// file an RT Dose, anything else a volume file by its extension. Throws InputError naming the
// file for another DICOM object (`who` says who asked: "a quick look").
json volume_entry_for_path(const std::string& path, const std::string& who);

// The names of the volumes load_scene_volumes loads: those of the surfaces and slices, a
// difference's operands, a structure's grid.
std::set<std::string> needed_volumes(const Scene& scene);
// Their names and identities, one a line: two scenes with the same key load the same volumes.
std::string loaded_volumes_key(const Scene& scene);

// What the frame plans need of each volume a surface uses, resolved once: its identity (for
// stage keys) and its prescription (given, or read from the RT Plan when a surface gives an
// isovalue in percent). Throws InputError naming an unreadable plan.
std::map<std::string, VolumeFacts> volume_facts(const Scene& scene);

// What a figure needs of the files, read once.
struct FigureFacts {
    std::vector<vec3> slice_points;       // per slice: the point it passes through
    std::vector<std::string> slice_from;  // and where that point came from
    std::string patient_position;         // of the first CT, else the first dose ("" if none)
    std::string patient;                  // "NAME (ID)", only when annotations.patient asks
};

// `blocks` holds the macrocells of every surface's volume (for a target's centre).
FigureFacts figure_facts(const Scene& scene, const std::map<std::string, Volume>& volumes,
                         const std::map<std::string, Macrocells>& blocks);

// A scene's volumes, their macrocells and what loading resolved (identities, prescriptions),
// loaded once for all of an animation's frames or a comparison's panels.
struct LoadedVolumes {
    std::map<std::string, Volume> volumes;
    std::map<std::string, Macrocells> blocks;
    std::map<std::string, VolumeFacts> facts;
    FigureFacts figure;  // slice points, patient position
};

// The stages load and macrocells (checks the image size against the memory limit first).
LoadedVolumes load_volumes(const Scene& scene, Report& report);
// Throws InputError when the scene's film would exceed the memory limit.
void check_film_size(const Scene& scene);

}  // namespace isoink
