// What `isoink view` renders: the scenes its page sends — the scene it opened, edited (camera,
// layers, levels, the CT plane) — parsed as `isoink render` parses them and rendered through one
// SharedWork, so volumes, texture products and line setups are kept by key: orbiting runs only
// the view-dependent stages, and a surface whose keys did not change keeps its strokes. One frame
// renders at a time; a newer frame from the same page cancels its older one.
#pragma once

#include "core/cancel.h"
#include "pipeline/line_stages.h"
#include "pipeline/shared_work.h"
#include "scene/json_reader.h"

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace isoink {

struct FrameRequest {
    json doc;            // the scene as the page has it
    bool draft = false;  // a quarter of the size (at least 64 px wide), one sample per pixel
    std::string client;  // the page's id: its newer frame cancels this one
    std::string format;  // "png" or "jpeg"; "" : JPEG for a draft, PNG for a full frame
};

struct Frame {
    std::string bytes, mime;  // PNG (a full frame: the bits `isoink render` writes) or JPEG
    json info;                // camera (resolved), mm_per_pixel, slices, warnings, stages, seconds
};

class ViewSession {
public:
    // `doc`: the scene opened (its files, as resolved from `base_dir`, are the only ones read).
    ViewSession(json doc, std::string context, std::string base_dir);

    const json& scene() const { return base_; }
    // The layers of `doc` (as the page has edited it) the page lists: each surface's role, label,
    // colour, opacity and texture, the isodose set and level or the structure's name it came from.
    json layers(const json& doc) const;

    // Throws InputError for a scene the parser refuses (its message names the key) or that asks
    // for files the opened scene does not name, and Cancelled when a newer frame of the same
    // client came first.
    Frame render(const FrameRequest& request);

    // The scene as `isoink render` reads it (comments allowed, so it is kept as given).
    std::string scene_text(const json& doc) const;
    // An export at `width` × `height`: "png", "svg" or "pdf" bytes.
    std::string export_image(const json& doc, const std::string& format, int width, int height);

private:
    // The scene, its file keys checked against the opened scene's, parsed.
    Scene parse(const json& doc) const;

    json base_;
    std::string context_, base_dir_;
    std::mutex render_mutex_;  // one render at a time
    std::mutex clients_mutex_;
    std::map<std::string, std::shared_ptr<CancelToken>> in_flight_;  // by client
    // Each client's line seeds: its drafts search for lines from the last draft's cells (as an
    // animation's frames do); a full frame searches by brute force, as `isoink render` does.
    std::map<std::string, LineSeeds> seeds_;
    SharedWork shared_;
};

// The keys of a scene that name files: equal to the opened scene's, or the edit is refused (the
// server reads no file the opened scene does not name). Returns the first that differs, or "".
std::string changed_file_key(const json& opened, const json& edited);

}  // namespace isoink
