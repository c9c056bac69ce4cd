#include "strokes/texture_table.h"

#include "core/descriptor_table.h"
#include "strokes/hatch.h"
#include "strokes/spots.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace isoink {
namespace {

constexpr unsigned bit(TextureType t) { return 1u << int(t); }
constexpr unsigned slab_types =
    bit(TextureType::strokes) | bit(TextureType::random_strokes) | bit(TextureType::hatch);
constexpr unsigned curvature_types = bit(TextureType::strokes) | bit(TextureType::hatch);
constexpr unsigned centre_types = slab_types | bit(TextureType::spots);
constexpr unsigned marking_types = centre_types | bit(TextureType::contours);

// The shortest decimal that reads back as x (so reports are exact and docs short).
std::string number_text(double x) {
    char buf[32];
    for (int precision = 6; precision <= 17; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, x);
        if (std::strtod(buf, nullptr) == x) break;
    }
    std::string s = buf;
    // 1e+06 → 1e6
    const std::size_t e = s.find("e+");
    if (e != std::string::npos) {
        std::size_t d = e + 2;
        while (d + 1 < s.size() && s[d] == '0') ++d;
        s = s.substr(0, e + 1) + s.substr(d);
    }
    return s;
}

Slabs stroke_slabs(const TextureInputs& in, SlabStats* stats) {
    return curvature_slabs(in.centres, in.curvature, in.params.stroke_style(), stats);
}

Slabs hatch(const TextureInputs& in, SlabStats* stats) {
    return hatch_slabs(in.centres, in.curvature, in.params.stroke_style(), in.params.hatch_ratio,
                       stats);
}

// The control needs only the normal at each centre: the trilinear gradient serves.
Slabs random_stroke_slabs(const TextureInputs& in, SlabStats*) {
    const FieldProbe probe(in.volume, Kernel::trilinear);
    std::vector<vec3> normals(in.centres.size());
    for (std::size_t k = 0; k < in.centres.size(); ++k) {
        const vec3 g = probe.at_world(in.centres[k]).gradient;
        const double len = glm::length(g);
        normals[k] = len > 0.0 ? -g / len : vec3(0.0);
    }
    return random_slabs(in.centres, normals, in.params.stroke_style(), in.params.seed, in.ids);
}

class SpotCoverage final : public TextureCoverage {
public:
    SpotCoverage(const std::vector<vec3>& centres, double sigma_mm) : grid_(centres, sigma_mm) {}
    double at(const vec3& p) const override { return grid_.coverage(p); }

private:
    SpotGrid grid_;
};

std::unique_ptr<TextureCoverage> spots(const TextureInputs& in) {
    // σ = radius / 2: the opacity falls to e⁻² at the radius.
    return std::make_unique<SpotCoverage>(in.centres, 0.5 * in.params.radius_mm);
}

class PlaneCoverage final : public TextureCoverage {
public:
    explicit PlaneCoverage(const ContourPlanes& planes) : planes_(planes) {}
    double at(const vec3& p) const override { return planes_.coverage(p); }

private:
    ContourPlanes planes_;
};

std::unique_ptr<TextureCoverage> contour_planes(const TextureInputs& in) {
    return std::make_unique<PlaneCoverage>(in.params.contour_planes());
}

using P = TextureParams;

std::vector<TextureKey> make_keys() {
    const double seed_max = 9007199254740992.0;  // 2^53: every integer a JSON number holds exactly
    return {
        {"color", &P::color, 0.0, 1.0, marking_types, "linear RGB of the marks",
         "surface colour × 0.35"},
        {"spacing_mm", &P::spacing_mm, 1e-3, 1e6, centre_types,
         "minimum distance between centres (d_min)"},
        {"spacing_px", &P::spacing_px, 0.0, 1e5, centre_types,
         "spacing_mm in pixels of the still at the camera's target, resolved for each still "
         "from its camera and size (0: spacing_mm applies)"},
        {"seed", &P::seed, 0.0, seed_max, centre_types,
         "order in which triangle centres are tried; random directions"},
        {"length_mm", &P::length_mm, 0.0, 1e6, slab_types,
         "the longest stroke, 2 l0 (a stroke is l0·|k|/k_max long on each side, capped at "
         "l0); random strokes: constant length `length_mm / 2`"},
        {"length_px", &P::length_px, 0.0, 1e5, slab_types,
         "length_mm in pixels of the still at the camera's target (0: length_mm applies)"},
        {"width_mm", &P::width_mm, 1e-4, 1e6, slab_types,
         "full width of a stroke; never less than one pixel of the still at the camera's target"},
        {"width_px", &P::width_px, 0.0, 1e5, slab_types,
         "width_mm in pixels of the still at the camera's target (0: width_mm applies)"},
        {"height_margin_mm", &P::height_margin_mm, 0.0, 1e6, slab_types,
         "half-height = sagitta |k| l² / 2 + this margin (random: l/4 + margin)"},
        {"kmax_percentile", &P::kmax_percentile, 1.0, 100.0, curvature_types,
         "k_max is this percentile of |k1| over the centres, at least 1/(the centres' "
         "bounding-box diagonal) so a flat surface gets short strokes"},
        {"kernel", &P::kernel, 0.0, 0.0, curvature_types,
         "curvature kernel: `trilinear` (central differences), `catmull-rom`, `bspline3`, "
         "`bspline5` (quintic B-spline), `c4hexic` (Teem's C4 hexic); see docs/kernels.md"},
        {"prefilter", &P::prefilter, 0.0, 0.0, curvature_types,
         "bspline3, bspline5, c4hexic: prefilter the volume so the kernel interpolates "
         "(trilinear and catmull-rom already do; ignored for them)"},
        {"radius_mm", &P::radius_mm, 1e-3, 1e6, bit(TextureType::spots),
         "spot opacity falls to e⁻² ≈ 0.14 at this distance (σ = radius/2), cut off at 3σ"},
        {"contour_spacing_mm", &P::contour_spacing_mm, 1e-3, 1e6, bit(TextureType::contours),
         "distance between planes"},
        {"contour_width_mm", &P::contour_width_mm, 1e-4, 1e6, bit(TextureType::contours),
         "thickness of each plane"},
        {"contour_axes", &P::contour_axes, 0.0, 0.0, bit(TextureType::contours),
         "world axes the planes are normal to, e.g. \"z\" or \"xy\""},
        {"hatch_ratio", &P::hatch_ratio, 0.0, 1.0, bit(TextureType::hatch),
         "a second stroke along e2 where |k2| ≥ this × |k1| (umbilics always; 0: "
         "everywhere)"},
    };
}

std::vector<TextureKind> make_kinds() {
    std::vector<TextureKind> k;
    k.push_back({TextureType::none, "none", "plain transparent", "nothing", "nothing", {}});
    k.push_back({TextureType::strokes, "strokes", "principal-direction strokes",
                 "slabs along e1 at Poisson-spaced mesh centres, length l0·|k1|/k_max (Interrante "
                 "et al. 1997)",
                 "inside a slab (Embree point query)", TextureNeeds{true, true, true, true},
                 stroke_slabs});
    k.push_back({TextureType::random_strokes, "random_strokes", "random strokes",
                 "slabs of random tangent direction and constant length at the same centres "
                 "(the paper's control)",
                 "inside a slab (Embree point query)", TextureNeeds{true, true, false, true},
                 random_stroke_slabs});
    k.push_back({TextureType::spots, "spots", "spots",
                 "Gaussian spots at the same centres, in a hash grid",
                 "the largest spot opacity exp(−d²/2σ²) within 3σ",
                 TextureNeeds{true, true, false, false}, nullptr, spots});
    k.push_back({TextureType::contours, "contours", "contour lines",
                 "evenly spaced planes normal to chosen world axes (analytic: no mesh, no BVH)",
                 "within half a width of a plane", TextureNeeds{}, nullptr, contour_planes});
    k.push_back({TextureType::hatch, "hatch", "cross-hatching",
                 "strokes along e1, and along e2 where |k2| ≥ hatch_ratio·|k1|",
                 "inside a slab (Embree point query)", TextureNeeds{true, true, true, true},
                 hatch});
    return k;
}

// open + body + close, appended rather than "…" + string: GCC 12 warns falsely (-Wrestrict) on
// const char* + std::string&&.
std::string enclosed(const char* open, const std::string& body, const char* close) {
    std::string text(open);
    text += body;
    text += close;
    return text;
}

// A key's JSON kind and allowed values, for the docs, by the type of the member it sets.
struct KeyDocs {
    const TextureKey& k;
    std::pair<std::string, std::string> operator()(double P::*) const {
        return {"number", enclosed("[", number_text(k.lo) + ", " + number_text(k.hi), "]")};
    }
    std::pair<std::string, std::string> operator()(std::uint64_t P::*) const {
        return {"integer", "[0, 2⁵³]"};
    }
    std::pair<std::string, std::string> operator()(bool P::*) const {
        return {"boolean", "true, false"};
    }
    std::pair<std::string, std::string> operator()(std::optional<vec3> P::*) const {
        return {"[r, g, b]", "each in [0, 1]"};
    }
    std::pair<std::string, std::string> operator()(Kernel P::*) const {
        std::string names;
        for (Kernel kernel : all_kernels())
            names += (names.empty() ? "`" : ", `") + std::string(kernel_name(kernel)) + "`";
        return {"string", names};
    }
    std::pair<std::string, std::string> operator()(std::string P::*) const {
        return {"string", "letters of `xyz`"};
    }
};

std::string used_by_text(const TextureKey& key) {
    std::string out;
    for (const TextureKind& k : texture_kinds())
        if (key.used_by_type(k.type)) out += (out.empty() ? "" : ", ") + std::string(k.name);
    return out;
}

}  // namespace

bool TextureParams::resolve_pixel_sizes(double mm_per_pixel) {
    const TextureParams before = *this;
    if (spacing_px > 0.0) spacing_mm = spacing_px * mm_per_pixel;
    if (length_px > 0.0) length_mm = length_px * mm_per_pixel;
    if (width_px > 0.0) width_mm = width_px * mm_per_pixel;
    width_mm = std::max(width_mm, mm_per_pixel);
    return spacing_mm != before.spacing_mm || length_mm != before.length_mm ||
           width_mm != before.width_mm;
}

StrokeStyle TextureParams::stroke_style() const {
    return StrokeStyle{length_mm, width_mm, height_margin_mm, kmax_percentile};
}

ContourPlanes TextureParams::contour_planes() const {
    ContourPlanes c;
    c.spacing_mm = contour_spacing_mm;
    c.width_mm = contour_width_mm;
    for (int a = 0; a < 3; ++a) c.axis[a] = contour_axes.find("xyz"[a]) != std::string::npos;
    return c;
}

std::string TextureKey::value_text(const TextureParams& p) const {
    struct Visitor {
        const TextureParams& p;
        const TextureKey& key;
        std::string operator()(double P::*m) const { return number_text(p.*m); }
        std::string operator()(std::uint64_t P::*m) const { return std::to_string(p.*m); }
        std::string operator()(bool P::*m) const { return p.*m ? "true" : "false"; }
        std::string operator()(std::optional<vec3> P::*m) const {
            if (!(p.*m)) return key.default_text ? key.default_text : "";
            const vec3 c = *(p.*m);
            return enclosed(
                "[", number_text(c.r) + ", " + number_text(c.g) + ", " + number_text(c.b), "]");
        }
        std::string operator()(Kernel P::*m) const {
            return enclosed("\"", kernel_name(p.*m), "\"");
        }
        std::string operator()(std::string P::*m) const { return enclosed("\"", p.*m, "\""); }
    };
    return std::visit(Visitor{p, *this}, member);
}

const std::vector<TextureKind>& texture_kinds() {
    static const std::vector<TextureKind> kinds = checked_table(make_kinds);
    return kinds;
}

const TextureKind& texture_kind(TextureType t) { return texture_kinds()[std::size_t(t)]; }

const TextureKind* find_texture_kind(std::string_view name) {
    return find_by_name(texture_kinds(), name);
}

std::string texture_type_names() {
    std::string out;
    for (const TextureKind& k : texture_kinds())
        out += (out.empty() ? "" : ", ") + std::string(k.name);
    return out;
}

const std::vector<TextureKey>& texture_keys() {
    static const std::vector<TextureKey> keys = make_keys();
    return keys;
}

std::string texture_keys_markdown() {
    std::ostringstream md;
    const TextureParams defaults;
    md << "| key | type | range | used by | default | meaning |\n|---|---|---|---|---|---|\n";
    for (const TextureKey& k : texture_keys()) {
        const auto [kind, range] = std::visit(KeyDocs{k}, k.member);
        md << "| `" << k.name << "` | " << kind << " | " << range << " | " << used_by_text(k)
           << " | " << k.value_text(defaults) << " | " << markdown_cell(k.meaning) << " |\n";
    }
    return md.str();
}

std::string texture_kinds_markdown() {
    std::ostringstream md;
    md << "| type | needs | built | a point is covered when |\n|---|---|---|---|\n";
    for (const TextureKind& k : texture_kinds()) {
        std::string needs;
        const std::pair<bool, const char*> parts[] = {{k.needs.mesh, "mesh"},
                                                      {k.needs.centres, "centres"},
                                                      {k.needs.curvature, "curvature"},
                                                      {k.needs.slabs, "slabs (BVH)"}};
        for (const auto& [on, name] : parts)
            if (on) needs += (needs.empty() ? "" : ", ") + std::string(name);
        md << "| `" << k.name << "` | " << (needs.empty() ? "nothing" : needs) << " | "
           << markdown_cell(k.built) << " | " << markdown_cell(k.covered) << " |\n";
    }
    return md.str();
}

}  // namespace isoink
