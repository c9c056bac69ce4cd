// `isoink gauge make`: a gauge-figure study kit from a scene (DESIGN.md "Gauge figures"). The
// scene is rendered once per texture and view (the same camera, light and size; the volumes
// loaded once, the stroke products shared); probes are chosen on the transparent surface (and,
// when asked, on the opaque target behind it) — the same pixels under every texture, so textures
// are compared on the same points; each probe under each texture is a trial, shown `repeats`
// times. The kit folder holds:
//   stimuli/VIEW_TEXTURE.png  the images
//   key.json                  the answer key: each trial's texture, view, image, pixel, the true
//                             normal in view space (x right, y up, z toward the eye), k1 and k2
//   index.html                the task, self-contained and offline (gauge_page_files.h); it
//                             names the trials' ids, images and pixels, never their normals
// It is written beside itself and renamed into place: a kit appears whole or not at all.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace isoink {

struct GaugeKitOptions {
    std::string scene;  // the scene file (or, with `scene_doc`, what the scene came from)
    // The scene itself when it is not a file (a plan folder's figure, built by the caller);
    // paths in it relative to `scene_dir`.
    std::optional<nlohmann::json> scene_doc;
    std::string scene_dir;
    std::string output;             // the kit's folder (replaced when it holds an earlier kit)
    std::vector<std::string> sets;  // --set overrides
    std::vector<std::string> textures = {"strokes", "spots", "contours", "none"};
    std::vector<std::string> views;  // named views; empty: the scene's own camera
    int probes = 12;                 // per view
    int practice = 3;                // practice trials (feedback shown; not scored, not in the key)
    int repeats = 2;                 // showings of each trial, for each observer's consistency
    int target_probes = 0;           // of `probes`, how many on the opaque target
    int surface = -1;        // the scene's surface to probe; −1: the first transparent one
    std::uint64_t seed = 1;  // probes and the page's orders
};

// Returns {"kit", "folder", "trials", "probes", "practice", "images", "warnings" (a view where
// fewer probes fit than were asked for), "load", "renders": [...reports]}. Throws UsageError for
// bad options, InputError for a scene that cannot be probed (no transparent surface, no room for
// a probe) or an output that is not a kit's folder.
nlohmann::json make_gauge_kit(const GaugeKitOptions& options);

}  // namespace isoink
