// The texture stages of a frame, as its plan says: marching_cubes and centres (textures with
// centres), curvature (strokes, hatch), bvh (slab textures); the texture table says what each
// texture needs. Products are kept by their stage keys, so a later frame or view whose keys did
// not change takes them from the cache and the report lists the stage as reused.
#pragma once

#include "core/cancel.h"
#include "io/report.h"
#include "pipeline/frame_plan.h"
#include "render/render.h"
#include "strokes/carry_centres.h"
#include "strokes/texture.h"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace isoink {

// View-independent texture products by key (FramePlan's centres, curvature and texture keys).
struct TextureCache {
    std::map<std::uint64_t, std::shared_ptr<const std::vector<vec3>>> centres;
    // The ids of carried centres (an animation's), by the same key; absent: 0, 1, ….
    std::map<std::uint64_t, std::shared_ptr<const std::vector<std::uint64_t>>> centre_ids;
    std::map<std::uint64_t, std::shared_ptr<const std::vector<Curvature>>> curvature;
    std::map<std::uint64_t, std::shared_ptr<const SurfaceTexture>> textures;
    // Drops every entry the plan does not name: an animation holds one frame's products.
    void keep_only(const FramePlan& plan);
};

// An animation's stroke centres from frame to frame (strokes/carry_centres.h). With `carry`, a
// surface whose centres' inputs changed since the previous frame (its isovalue, its spacing)
// gets the previous centres moved onto it, then filled; the key of such centres names their
// history (the previous frame's key and this frame's still key), so they are never taken for a
// still's. Without, each frame's centres are the still's and are only measured against the
// previous frame's (a centre persists when one lies within a pixel).
struct StrokeCarry {
    bool carry = true;
    double mm_per_pixel = 1.0;  // this frame's at the camera's target (render_frame sets it)
    struct Surface {
        std::uint64_t still_key = 0, chain_key = 0;  // the centres held, and the still's key
        std::shared_ptr<const std::vector<vec3>> centres;
        std::shared_ptr<const std::vector<std::uint64_t>> ids;  // null: 0, 1, …
        std::uint64_t next_still_key = 0;                       // this frame's, set by rekey
        bool moves = false;  // this frame's centres change: carried from `centres`, or measured
                             // against them
    };
    std::vector<Surface> surfaces;  // per planned surface
    // This frame's measures for each surface with centres (empty where it has none).
    std::vector<std::optional<CentreCarry>> frame;

    // Before the textures are built: gives each carried surface its chain key (in place of the
    // still's) and notes which surfaces move.
    void rekey(FramePlan& plan, const std::map<std::string, VolumeFacts>& facts);
    // The frame's totals over surfaces: count, persisted, added, dropped, mean_shift_px, mode.
    nlohmann::json frame_json() const;
};

// One entry per planned surface (null where the texture marks nothing). layers[i] gives surface
// i's volume and macrocells. `carry` (an animation's, may be null) carries centres between
// frames, after rekey. `cancel` is checked between the stages and inside marching cubes, the
// centres and the curvature probes.
std::vector<std::shared_ptr<const SurfaceTexture>> build_textures(
    const FramePlan& plan, const std::vector<SurfaceLayer>& layers, TextureCache& cache,
    Report& report, StrokeCarry* carry = nullptr, const CancelToken* cancel = nullptr);

}  // namespace isoink
