// `--set key.path=value` overrides applied to a scene document before it is parsed.
// Paths use dots and [n] (or .n) for array elements: camera.fov_deg, surfaces[0].isovalue.
// The value is read as JSON when it parses (25, true, [1,0,0]), otherwise as a string; null
// removes the key (surfaces[0].texture.spacing_mm=null, to give spacing_px instead).
#pragma once

#include "scene/json_reader.h"
#include "scene/scene.h"

#include <string>

namespace isoink {

// Throws UsageError for a malformed assignment or an array index out of range.
void apply_override(json& doc, const std::string& assignment);
// The same with the value given as JSON (`assignment` names it in messages).
void set_override(json& doc, const std::string& path, const json& value,
                  const std::string& assignment);

// One surface as a panel of a texture comparison shows it: "opaque" (made opaque, untextured) or
// a texture of the table (strokes/texture_table.h). Throws UsageError naming `who` for another
// name.
void set_panel_texture(Scene& scene, std::size_t surface, const std::string& texture,
                       const std::string& who);

}  // namespace isoink
