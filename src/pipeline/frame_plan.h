// The frame plan: built once per still and once per frame of an animation from the parsed scene
// (which it never modifies), the texture and line-family tables, and what loading resolved once
// (each volume's identity and prescription). It says which stages run and why the others do
// not — the report's stage list comes from it —, holds the frame's resolved values (isovalues,
// camera) and gives each view-independent stage the key of its inputs, so a stage whose key did
// not change since the previous frame is not rerun (DESIGN.md "Stage keys, caches and batches").
#pragma once

#include "scene/scene.h"
#include "strokes/texture_table.h"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace isoink {

// What loading a volume resolved once for every frame.
struct VolumeFacts {
    std::string identity;  // file path + size + mtime, or the phantom and its parameters, …
    std::optional<double> prescription_gy;  // given, or read once from the RT Plan
    std::string plan_label;  // the RT Plan's, read when several isodose sets share a legend
};

struct PlannedSurface {
    int index = 0;
    std::string volume;
    double isovalue = 0.0;  // this frame's, in stored units (percent resolved)
    vec3 color{0.8};
    double opacity = 1.0;
    bool first_crossing_only = false;
    const TextureKind* texture = nullptr;   // never null (`none` when untextured)
    const TextureParams* params = nullptr;  // the scene's
    vec3 texture_color{0.0};                // the marks' colour, resolved
    std::string legend;  // the legend's text ("95 % · 72.2 Gy", a ROI's name), or ""
    // Keys of the view-independent products; 0 where the texture does not need the stage.
    std::uint64_t centres_key = 0;    // marching cubes + centres
    std::uint64_t curvature_key = 0;  // curvature at the centres
    std::uint64_t texture_key = 0;    // slabs + BVH, or the coverage
    std::uint64_t lines_key = 0;      // the lines' reconstruction and scale (drawn surfaces)
};

struct PlannedStage {
    std::string name;
    bool runs = false;
    std::string reason;  // why it does not run
};

struct FramePlan {
    int frame = 0;  // 0 for a still
    bool lines_only = false;
    CameraEntry camera;  // with the frame's animated angles and distance
    std::vector<PlannedSurface> surfaces;
    std::vector<int> line_surfaces;  // surfaces whose lines are drawn
    // marching_cubes, centres, curvature, bvh, lines, lines_reference, visibility, raycast,
    // composite, annotate: every frame stage, in the order they run.
    std::vector<PlannedStage> stages;

    bool runs(std::string_view stage) const;
    // The stage's entry; ISOINK_CHECKs that it is one of the list.
    const PlannedStage& stage(std::string_view name) const;
};

// What a surface's line setup (pipeline/line_stages.cpp) makes whatever the view, and so what
// its key holds: the field smoothed at the scale, when a line function reads it; the surface's
// scale, when a drawn family's strengths are relative to it or coherence needs its chance points.
bool line_setup_smooths(const LinesEntry& lines);
bool line_setup_scales(const LinesEntry& lines);

// Throws InputError naming the surface when an isovalue in percent has no prescription.
// `facts` holds at least every volume a surface uses.
FramePlan plan_frame(const Scene& scene, const std::map<std::string, VolumeFacts>& facts,
                     int frame = 0, bool lines_only = false);

// Once the frame's camera is known: each surface's texture parameters with its pixel keys turned
// into millimetres at `mm_per_pixel` and a stroke width of at least a pixel (TextureParams::
// resolve_pixel_sizes); where that changes them, the surface points at its entry of `storage`
// (resized to one entry a surface; it must outlive the plan's use) and its keys are made again.
void resolve_pixel_sizes(FramePlan& plan, const std::map<std::string, VolumeFacts>& facts,
                         double mm_per_pixel, std::vector<TextureParams>& storage);

// Gives the surface other centres (an animation's carried ones, `centres_key` naming their
// history) and makes the keys that depend on them again.
void rekey_centres(PlannedSurface& s, const VolumeFacts& facts, std::uint64_t centres_key);

// Whether any surface (or the animation) gives an isovalue of `volume` in percent.
bool uses_percent(const Scene& scene, const std::string& volume);

}  // namespace isoink
