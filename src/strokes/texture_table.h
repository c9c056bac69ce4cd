// Every surface texture described once: its name, what it needs built before the raycast (mesh,
// centres, curvature, slabs), the scene keys it reads (type, range, default, meaning), how it is
// built and what covers a point. The scene parser, its error messages, `isoink compare`, the
// frame plan, the report and the key table of docs/scene.md all read this table.
#pragma once

#include "core/math.h"
#include "strokes/contour_planes.h"
#include "strokes/slabs.h"
#include "surface/curvature.h"
#include "volume/kernels.h"
#include "volume/volume.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace isoink {

enum class TextureType { none, strokes, random_strokes, spots, contours, hatch };

// The parameters of every texture, and their defaults (the only place a default is written).
// A type reads the keys that concern it; the others are kept, so `compare` can switch types.
struct TextureParams {
    std::optional<vec3> color;  // default: the surface colour × 0.35
    double spacing_mm = 4.0;
    std::uint64_t seed = 1;
    double length_mm = 6.0;
    double width_mm = 0.6;
    // In pixels of the still at the camera's target, instead of spacing_mm and length_mm (0: the
    // millimetre keys apply); resolved for each frame by resolve_pixel_sizes.
    double spacing_px = 0.0;
    double length_px = 0.0;
    double width_px = 0.0;
    double height_margin_mm = 0.5;
    double kmax_percentile = 95.0;
    Kernel kernel = Kernel::bspline3;
    bool prefilter = false;
    double radius_mm = 1.5;
    double contour_spacing_mm = 5.0;
    double contour_width_mm = 0.6;
    std::string contour_axes = "xyz";
    double hatch_ratio = 0.5;

    StrokeStyle stroke_style() const;
    // With the still's scale: the pixel keys turned into millimetres, and a stroke width of at
    // least one pixel. Returns whether anything changed.
    bool resolve_pixel_sizes(double mm_per_pixel);
    ContourPlanes contour_planes() const;
};

// A key of a texture object in a scene. `member` says its JSON kind: a number in [lo, hi], an
// integer seed, a boolean, an [r, g, b] colour, a kernel name, or a string of axis letters.
struct TextureKey {
    using Member = std::variant<double TextureParams::*, std::uint64_t TextureParams::*,
                                bool TextureParams::*, std::optional<vec3> TextureParams::*,
                                Kernel TextureParams::*, std::string TextureParams::*>;
    const char* name;
    Member member;
    double lo, hi;                       // numbers: the allowed range
    unsigned used_by;                    // bit (1 << TextureType) for each type that reads it
    const char* meaning;                 // one line, for the docs
    const char* default_text = nullptr;  // when the default is not a value (e.g. colour)

    bool used_by_type(TextureType t) const { return (used_by >> int(t)) & 1u; }
    // The key's value in p as docs and reports write it (numbers in shortest form).
    std::string value_text(const TextureParams& p) const;
};

// What a texture needs built before the raycast. Each implies the ones before it as listed in
// the frame plan: slabs and curvature need centres, centres need the mesh.
struct TextureNeeds {
    bool mesh = false;       // marching cubes of the isosurface (triangle centres are candidates)
    bool centres = false;    // Poisson-spaced centres
    bool curvature = false;  // principal curvatures and directions at the centres
    bool slabs = false;      // oriented boxes in an Embree BVH
};

// What the builders receive: the texture's parameters, the field, and the products its needs
// name (empty when not needed).
struct TextureInputs {
    const TextureParams& params;
    const Volume& volume;
    const std::vector<vec3>& centres;
    const std::vector<Curvature>& curvature;
    // The centres' ids (an animation's carried centres keep theirs), or null: their indices.
    const std::vector<std::uint64_t>* ids = nullptr;
};

// Coverage of a surface point (world mm) in [0, 1], for textures answered without slabs.
class TextureCoverage {
public:
    virtual ~TextureCoverage() = default;
    virtual double at(const vec3& p_world) const = 0;
};

struct TextureKind {
    TextureType type;
    const char* name;     // scene value of "type"
    const char* label;    // `compare`'s panel label
    const char* built;    // how it is built, one line
    const char* covered;  // what covers a point at a crossing, one line
    TextureNeeds needs;
    // Exactly one of these for a texture that marks the surface (none for `none`).
    Slabs (*make_slabs)(const TextureInputs&, SlabStats*) = nullptr;
    std::unique_ptr<TextureCoverage> (*make_coverage)(const TextureInputs&) = nullptr;

    bool marks() const { return make_slabs || make_coverage; }
};

const std::vector<TextureKind>& texture_kinds();
const TextureKind& texture_kind(TextureType t);
// The kind named `name`, or null.
const TextureKind* find_texture_kind(std::string_view name);
// "none, strokes, …": the names in table order, for error messages and help.
std::string texture_type_names();

const std::vector<TextureKey>& texture_keys();
// The key table of docs/scene.md (Markdown), generated from texture_keys() and the defaults.
std::string texture_keys_markdown();
// The texture table of docs/scene.md: each type, what it needs, how it is built and covered.
std::string texture_kinds_markdown();

}  // namespace isoink
