#include "lines/line_families.h"

#include "core/descriptor_table.h"

#include <algorithm>
#include <sstream>

namespace isoink {
namespace {

double contour_g(const LinePoint& x, const LineFunction&) { return glm::dot(x.n, x.v); }
double suggestive_g(const LinePoint& x, const LineFunction&) { return x.s; }
double terminator_g(const LinePoint& x, const LineFunction& f) { return glm::dot(x.n, f.normal); }
double plane_g(const LinePoint& x, const LineFunction& f) {
    return glm::dot(x.p, f.normal) - f.offset_mm;
}

// contour: `contours`, `contour_confirm`.
void read_contour(LineKeyReader& k, LineFamilyOptions& o) {
    o.contours = k.boolean("contours", o.contours);
    o.contour_confirm = k.number("contour_confirm", o.contour_confirm, 0.0, 1.0);
}
bool contour_drawn(const LineFamilyOptions& o) { return o.contours; }
void make_contour(const LineFamilyOptions& o, const LineFamilyContext& c,
                  std::vector<LineFunction>& out) {
    LineFunction f;
    f.camera = c.camera;
    f.radial = c.interior;
    f.confirm = o.contour_confirm;
    out.push_back(f);
}

// suggestive: `suggestive`, `suggestive_epsilon`, `suggestive_threshold`.
void read_suggestive(LineKeyReader& k, LineFamilyOptions& o) {
    o.suggestive = k.boolean("suggestive", o.suggestive);
    if (k.has("suggestive_epsilon"))
        o.suggestive_epsilon = k.number("suggestive_epsilon", 0.0, 0.0, 1e9);
    o.suggestive_threshold = k.number("suggestive_threshold", o.suggestive_threshold, 0.0, 1e9);
}
bool suggestive_drawn(const LineFamilyOptions& o) { return o.suggestive; }
void make_suggestive(const LineFamilyOptions& o, const LineFamilyContext& c,
                     std::vector<LineFunction>& out) {
    LineFunction f;
    f.kind = LineType::suggestive;
    f.camera = c.camera;
    f.epsilon = o.suggestive_epsilon ? *o.suggestive_epsilon / (c.diagonal_mm * c.diagonal_mm)
                                     : o.suggestive_threshold * c.curvedness * c.curvedness;
    out.push_back(f);
}

// plane: `planes`, at most six, each {"axis", "offset_mm"}.
void read_planes(LineKeyReader& k, LineFamilyOptions& o) {
    if (!k.has("planes")) return;
    const std::size_t n = k.array_size("planes");
    if (n > 6) k.fail("planes", "at most six cutting planes");
    for (std::size_t i = 0; i < n; ++i) {
        const std::unique_ptr<LineKeyReader> p = k.element("planes", i);
        const std::string axis = p->string_required("axis");
        if (axis != "x" && axis != "y" && axis != "z") p->fail("axis", "\"x\", \"y\" or \"z\"");
        vec3 normal(0.0);
        normal[axis[0] - 'x'] = 1.0;
        o.planes.emplace_back(normal, p->number_required("offset_mm"));
        p->finish();
    }
}
bool planes_drawn(const LineFamilyOptions& o) { return !o.planes.empty(); }
void make_planes(const LineFamilyOptions& o, const LineFamilyContext&,
                 std::vector<LineFunction>& out) {
    for (std::size_t k = 0; k < o.planes.size(); ++k) {
        LineFunction f;
        f.kind = LineType::plane;
        f.normal = o.planes[k].first;
        f.offset_mm = o.planes[k].second;
        f.plane = int(k);
        out.push_back(f);
    }
}

// terminator: `terminator`, a direction toward the light.
void read_terminator(LineKeyReader& k, LineFamilyOptions& o) {
    if (!k.has("terminator")) return;
    const vec3 t = k.vector3("terminator");
    if (!(glm::length(t) > 0.0)) k.fail("terminator", "a non-zero direction toward the light");
    o.terminator = glm::normalize(t);
}
bool terminator_drawn(const LineFamilyOptions& o) { return o.terminator.has_value(); }
void make_terminator(const LineFamilyOptions& o, const LineFamilyContext&,
                     std::vector<LineFunction>& out) {
    LineFunction f;
    f.kind = LineType::terminator;
    f.normal = *o.terminator;
    out.push_back(f);
}

std::vector<LineFamily> make_families() {
    return {
        {.type = LineType::contour,
         .name = "contour",
         .enabled = "contours",
         .g_text = "n̂·v",
         .needs_normal = true,
         .needs_camera = true,
         .needs_radial = false,
         .derivative_test = false,
         .seedable = true,
         .style = "the visible and hidden strokes of `style`; interior contours (s < 0) by rule",
         .g = contour_g,
         .keys = {{"contours", "boolean", "true", "draw contours"},
                  {"contour_confirm", "number in [0, 1]", "0.5",
                   "contours are drawn where the normal n̂_σ of the smoothed field confirms them, "
                   "|n̂_σ·v| ≤ this at both ends of a piece: silhouettes the surface still has at "
                   "the scale; the rims of bumps finer than it (the terraces of quantised "
                   "samples, voxel noise) go. Features thinner than the scale lose theirs too "
                   "(measured: the LIDC chest's ribs at 1.4 mm keep theirs, at 2.5 mm most go). "
                   "1: every contour"}},
         .read = read_contour,
         .drawn = contour_drawn,
         .relative = true,
         .make = make_contour},
        {.type = LineType::suggestive,
         .name = "suggestive",
         .enabled = "suggestive",
         .g_text = "s = κ_r |w|² (radial curvature)",
         .needs_normal = true,
         .needs_camera = true,
         .needs_radial = true,
         .derivative_test = true,
         .seedable = true,
         .style = "as contours",
         .g = suggestive_g,
         .keys = {{"suggestive", "boolean", "false", "draw suggestive contours"},
                  {"suggestive_threshold", "number ≥ 0", "0.1",
                   "DeCarlo's ε relative to the surface's scale: a zero of s = κ_r·|w|² is kept "
                   "where D_w s > threshold × κ² on front faces (< −threshold × κ² on back "
                   "faces), κ the median curvedness √((κ1² + κ2²)/2) of the surface at 4096 "
                   "sampled points (the `lines` stage's `surface_scale`; a flat surface falls "
                   "back to 2 / the diagonal of its box). Free of units and of the grid: one "
                   "default serves a phantom, a CT and an MR"},
                  {"suggestive_epsilon", "number ≥ 0", "unset",
                   "the earlier absolute form, when given (replaces `suggestive_threshold`): "
                   "kept where D_w s > ε / L², L the diagonal of the surface's volume in mm"}},
         .read = read_suggestive,
         .drawn = suggestive_drawn,
         .relative = true,
         .make = make_suggestive},
        {.type = LineType::plane,
         .name = "plane",
         .enabled = "planes",
         .g_text = "x·normal − offset",
         .needs_normal = false,
         .needs_camera = false,
         .needs_radial = false,
         .derivative_test = false,
         .seedable = false,
         .style = "as contours; `side` rules by the plane's side",
         .g = plane_g,
         .keys = {{"planes", "array", "none",
                   "up to six cutting planes, each `{\"axis\": \"x\"|\"y\"|\"z\", "
                   "\"offset_mm\": …}`: the surface's intersection with the plane (exact on the "
                   "marching-cubes mesh)"}},
         .read = read_planes,
         .drawn = planes_drawn,
         .relative = false,
         .make = make_planes},
        {.type = LineType::terminator,
         .name = "terminator",
         .enabled = "terminator",
         .g_text = "n̂·l (l toward the light)",
         .needs_normal = true,
         .needs_camera = false,
         .needs_radial = false,
         .derivative_test = false,
         .seedable = true,
         .style = "as contours",
         .g = terminator_g,
         .keys = {{"terminator", "[x, y, z]", "none",
                   "the terminator of a directional light toward this direction: where n̂·l = 0, "
                   "the line between the surface's lit and unlit sides"}},
         .read = read_terminator,
         .drawn = terminator_drawn,
         .relative = false,
         .make = make_terminator},
    };
}

// What a function reads of the smoothed field beyond the B-spline of the samples.
bool reads_smoothed(const LineFunction& f) {
    return line_family(f.kind).needs_radial || f.radial ||
           (f.kind == LineType::contour && f.confirm < 1.0);
}

}  // namespace

const std::vector<LineFamily>& line_families() {
    static const std::vector<LineFamily> families = checked_table(make_families);
    return families;
}

const LineFamily& line_family(LineType t) { return line_families()[std::size_t(t)]; }

const char* line_type_name(LineType t) { return line_family(t).name; }

const LineFamily* find_line_family(std::string_view name) {
    return find_by_name(line_families(), name);
}

std::string line_family_names() {
    std::string out;
    const auto& f = line_families();
    for (std::size_t i = 0; i < f.size(); ++i)
        out += std::string(i == 0              ? ""
                           : i + 1 == f.size() ? " or "
                                               : ", ") +
               "\"" + f[i].name + "\"";
    return out;
}

std::string line_families_markdown() {
    std::ostringstream md;
    md << "| family | drawn by | g | needs | seeded in animations | default style |\n"
          "|---|---|---|---|---|---|\n";
    for (const LineFamily& f : line_families()) {
        std::string needs;
        const std::pair<bool, const char*> parts[] = {{f.needs_normal, "normal"},
                                                      {f.needs_camera, "view"},
                                                      {f.needs_radial, "radial curvature"},
                                                      {f.derivative_test, "D_w s test"}};
        for (const auto& [on, name] : parts)
            if (on) needs += (needs.empty() ? "" : ", ") + std::string(name);
        md << "| `" << f.name << "` | `lines." << f.enabled << "` | " << markdown_cell(f.g_text)
           << " | " << (needs.empty() ? "position only" : needs) << " | "
           << (f.seedable ? "yes" : "no") << " | " << markdown_cell(f.style) << " |\n";
    }
    return md.str();
}

std::string line_family_keys_markdown() {
    std::ostringstream md;
    md << "| key | family | type | default | meaning |\n|---|---|---|---|---|\n";
    for (const LineFamily& f : line_families())
        for (const LineFamilyKey& k : f.keys)
            md << "| `" << k.name << "` | `" << f.name << "` | " << markdown_cell(k.type) << " | "
               << markdown_cell(k.fallback) << " | " << markdown_cell(k.meaning) << " |\n";
    return md.str();
}

void read_line_families(LineKeyReader& keys, LineFamilyOptions& out) {
    for (const LineFamily& f : line_families()) f.read(keys, out);
}

bool any_line_family_drawn(const LineFamilyOptions& o) {
    const auto& t = line_families();
    return std::any_of(t.begin(), t.end(), [&](const LineFamily& f) { return f.drawn(o); });
}

std::vector<LineFunction> line_functions(const LineFamilyOptions& o, const LineFamilyContext& c) {
    std::vector<LineFunction> out;
    for (const LineFamily& f : line_families())
        if (f.drawn(o)) f.make(o, c, out);
    return out;
}

bool line_families_need_scale(const LineFamilyOptions& o) {
    const auto& t = line_families();
    return std::any_of(t.begin(), t.end(),
                       [&](const LineFamily& f) { return f.relative && f.drawn(o); });
}

bool line_functions_read_smoothed(const LineFamilyOptions& o, bool interior) {
    LineFamilyContext c;
    c.interior = interior;
    const std::vector<LineFunction> fs = line_functions(o, c);
    return std::any_of(fs.begin(), fs.end(), reads_smoothed);
}

}  // namespace isoink
