// Parts of the scene parser that scene.cpp shares with the figure layers' parser
// (scene_figure.cpp): path resolution, textures, and the figure layers themselves.
#pragma once

#include "scene/json_reader.h"
#include "scene/scene.h"

#include <string>

namespace isoink {

// A scene path: "$ISOINK_DATA/..." in the shared data folder (the ISOINK_DATA environment
// variable, or ../shared/data), other relative paths from the scene file's folder.
std::string resolve(const std::string& base_dir, const std::string& p);

// A surface's `texture` object.
TextureEntry parse_texture(JsonObject t);
// A structure's "interpolation" key ("cubic" or "linear"), when given, into `out`.
void parse_interpolation(JsonObject& o, ContourInterpolation& out);

// `isodoses`: a dose volume's levels, appended to the scene's surfaces.
void parse_isodoses(JsonObject o, Scene& s);
// `structures`: an RT Structure Set's ROIs (read here, to list and match their names), each
// appended as a volume and a surface.
void parse_structures(JsonObject o, Scene& s, const std::string& base_dir);
// `slices`: CT slice planes.
void parse_slices(const json& list, const std::string& context, Scene& s);
// `annotations`.
AnnotationsEntry parse_annotations(JsonObject o);
// A camera's `view`: sets the orbit's angles and up. Returns false for an unknown name.
bool apply_named_view(CameraEntry& c, const std::string& view);
// The names apply_named_view knows, for messages.
const char* named_view_names();
// `sheet`: views laid out on one page; the scene's camera must be orthographic (one scale).
SheetEntry parse_sheet(JsonObject o, const Scene& s);
// Structures' outlines: their surfaces join the lines' surfaces (contours), each outline in a
// darker shade of its structure's colour unless a style rule says otherwise.
void add_structure_outlines(Scene& s);

}  // namespace isoink
