// The figure layers of a scene (docs/scene.md "Figure layers"): isodose sets and structure sets,
// each expanded into volumes and surfaces; CT slice planes; annotations; named views.
#include "core/color.h"
#include "core/error.h"
#include "dicom/dicom_rt.h"
#include "scene/scene_parse.h"

#include <fnmatch.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <set>

namespace isoink {
namespace {

// The planning-system convention for isodose colours, as display (sRGB) colours.
struct IsodoseColor {
    double percent;
    std::array<int, 3> srgb;
};
constexpr IsodoseColor isodose_table[] = {
    {107, {255, 0, 0}},    // red
    {100, {255, 255, 0}},  // yellow
    {95, {0, 200, 0}},     // green
    {90, {0, 255, 255}},   // cyan
    {80, {0, 64, 255}},    // blue
    {50, {0, 0, 140}},     // dark blue
};

vec3 linear_of(const std::array<int, 3>& srgb) {
    return vec3(srgb_to_linear(srgb[0] / 255.0), srgb_to_linear(srgb[1] / 255.0),
                srgb_to_linear(srgb[2] / 255.0));
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool is_glob(const std::string& p) { return p.find_first_of("*?[") != std::string::npos; }

enum class RoiClass { target, organ, external };

// Targets by RT ROI Interpreted Type or by name (PTV…, CTV…, GTV…, ITV…); the body outline by
// type EXTERNAL or name; every other ROI is an organ at risk.
RoiClass classify(const Roi& r) {
    const std::string type = lower(r.interpreted_type), name = lower(r.name);
    for (const char* t : {"ptv", "ctv", "gtv", "itv"})
        if (type == t || name.rfind(t, 0) == 0) return RoiClass::target;
    if (type == "external" || name == "body" || name == "external" || name == "skin" ||
        name.rfind("outer", 0) == 0)
        return RoiClass::external;
    return RoiClass::organ;
}

double default_opacity(RoiClass c) {
    switch (c) {
        case RoiClass::target:
            return 1.0;
        case RoiClass::organ:
            return 0.35;
        case RoiClass::external:
            return 0.1;
    }
    return 1.0;
}

// For ROIs the file gives no colour.
vec3 fallback_color(std::size_t i) {
    static const std::array<int, 3> palette[] = {{230, 120, 40}, {60, 160, 220}, {200, 80, 200},
                                                 {120, 200, 80}, {240, 200, 60}, {150, 110, 80}};
    return linear_of(palette[i % std::size(palette)]);
}

// The ROIs that `pattern` names: an exact name, else the case-insensitive one, else a glob
// (case-insensitive).
std::vector<std::size_t> match_rois(const StructureSet& set, const std::string& pattern) {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < set.rois.size(); ++i)
        if (set.rois[i].name == pattern) out.push_back(i);
    if (!out.empty()) return out;
    for (std::size_t i = 0; i < set.rois.size(); ++i)
        if (lower(set.rois[i].name) == lower(pattern)) out.push_back(i);
    if (!out.empty() || !is_glob(pattern)) return out;
    for (std::size_t i = 0; i < set.rois.size(); ++i)
        if (fnmatch(pattern.c_str(), set.rois[i].name.c_str(), FNM_CASEFOLD) == 0) out.push_back(i);
    return out;
}

std::vector<std::string> string_list(JsonObject& o, const std::string& key) {
    std::vector<std::string> out;
    for (const json& x : o.array(key)) {
        if (!x.is_string()) o.fail(key, "an array of ROI names or globs");
        out.push_back(x.get<std::string>());
    }
    return out;
}

Corner parse_corner(JsonObject& o, Corner fallback) {
    const std::string p = o.string("position", "");
    if (p.empty()) return fallback;
    if (p == "top-left") return Corner::top_left;
    if (p == "top-right") return Corner::top_right;
    if (p == "bottom-left") return Corner::bottom_left;
    if (p == "bottom-right") return Corner::bottom_right;
    o.fail("position", "\"top-left\", \"top-right\", \"bottom-left\" or \"bottom-right\"");
}

// `true`, `false`, or an object with `position` (and `length_mm` for the scale bar).
bool parse_mark(JsonObject& o, const std::string& key, Corner& at, std::optional<double>* length) {
    if (!o.has(key)) return false;
    const json& v = o.raw(key);
    if (v.is_boolean()) return v.get<bool>();
    if (!v.is_object()) o.fail(key, "true, false or an object with \"position\"");
    JsonObject m = o.object(key);
    at = parse_corner(m, at);
    if (length && m.has("length_mm")) *length = m.number_required("length_mm", 1e-3, 1e6);
    m.finish();
    return true;
}

}  // namespace

// A level's default colour: the table's, interpolated in display space between its entries
// for levels between them, the end colours beyond.
vec3 isodose_color(double percent) {
    const auto& t = isodose_table;
    const int n = int(std::size(t));
    if (percent >= t[0].percent) return linear_of(t[0].srgb);
    if (percent <= t[n - 1].percent) return linear_of(t[n - 1].srgb);
    for (int i = 0; i + 1 < n; ++i)
        if (percent <= t[i].percent && percent >= t[i + 1].percent) {
            const double f = (t[i].percent - percent) / (t[i].percent - t[i + 1].percent);
            std::array<int, 3> c{};
            for (int k = 0; k < 3; ++k)
                c[k] = int(std::lround((1 - f) * t[i].srgb[k] + f * t[i + 1].srgb[k]));
            return linear_of(c);
        }
    return linear_of(t[0].srgb);
}

std::vector<double> default_isodose_levels() {
    std::vector<double> out;
    for (const IsodoseColor& c : isodose_table) out.push_back(c.percent);
    return out;
}

int isodose_sets(const Scene& scene) {
    int n = 0;
    for (const SurfaceEntry& e : scene.surfaces) n = std::max(n, e.isodose_set + 1);
    return n;
}

void parse_isodoses(JsonObject o, Scene& s) {
    const std::string volume = o.string_required("volume");
    // How the levels are drawn: as surfaces, or by their outlines alone (solid or dashed), e.g.
    // a second plan's over the first's.
    const std::string draw = o.string("draw", "surface");
    if (draw != "surface" && draw != "outline" && draw != "dashed")
        o.fail("draw", "\"surface\", \"outline\" or \"dashed\"");
    const auto v = std::find_if(s.volumes.begin(), s.volumes.end(),
                                [&](const VolumeEntry& e) { return e.name == volume; });
    if (v == s.volumes.end()) o.fail("volume", "the name of a dose volume in \"volumes\"");
    const double opacity = o.number("opacity", 0.3, 0.0, 1.0);
    const bool first_only = o.boolean("first_crossing_only", true);
    const std::string set_label = o.string("label", "");
    const int set = isodose_sets(s);
    TextureEntry texture;
    if (o.has("texture")) texture = parse_texture(o.object("texture"));
    json levels = default_isodose_levels();
    if (o.has("levels")) levels = o.array("levels");
    if (levels.empty()) o.fail("levels", "at least one level");
    int gy_rank = 0;
    for (std::size_t i = 0; i < levels.size(); ++i) {
        const std::string path = o.where("levels") + "[" + std::to_string(i) + "]";
        SurfaceEntry e;
        e.volume = volume;
        e.role = SurfaceRole::isodose;
        e.isodose_set = set;
        e.set_label = set_label;
        e.opacity = opacity;
        e.first_crossing_only = first_only;
        e.texture = texture;
        std::string level_draw = draw;
        if (levels[i].is_number()) {
            const double p = levels[i].get<double>();
            if (!(p > 0.0 && p <= 1000.0))
                throw InputError(o.context() + ": " + path +
                                 ": expected a level in percent in (0, 1000], found " +
                                 describe_json(levels[i]));
            e.isovalue_percent = p;
            e.color = isodose_color(p);
        } else {
            JsonObject l(levels[i], o.context(), path);
            if (l.has("percent") == l.has("gy"))
                l.fail("percent", "exactly one of \"percent\" (of the prescription) or \"gy\"");
            if (l.has("percent")) {
                e.isovalue_percent = l.number_required("percent", 1e-6, 1000.0);
                e.color = isodose_color(*e.isovalue_percent);
            } else {
                e.isovalue = l.number_required("gy", 0.0, 1e6);
                // Without the prescription at hand, Gy levels take the table's colours in turn.
                e.color = linear_of(isodose_table[gy_rank++ % std::size(isodose_table)].srgb);
            }
            e.color = vec3(l.numbers("color", 3, vec4(e.color, 0.0), 0.0, 1.0));
            e.opacity = l.number("opacity", opacity, 0.0, 1.0);
            e.first_crossing_only = l.boolean("first_crossing_only", first_only);
            if (l.has("texture")) e.texture = parse_texture(l.object("texture"));
            e.label = l.string("label", "");
            level_draw = l.string("draw", draw);
            if (level_draw != "surface" && level_draw != "outline" && level_draw != "dashed")
                l.fail("draw", "\"surface\", \"outline\" or \"dashed\"");
            l.finish();
        }
        if (level_draw != "surface") {
            // The surface itself invisible; its contours in the level's colour.
            e.opacity = 0.0;
            e.outline = true;
            e.outline_color = e.color;
            if (level_draw == "dashed") e.outline_dash_px = {6.0, 4.0};
        }
        s.surfaces.push_back(e);
    }
    o.finish();
}

void parse_structures(JsonObject o, Scene& s, const std::string& base_dir) {
    const std::string file = resolve(base_dir, o.string_required("file"));
    StructureSet set;
    try {
        set = read_structure_set(file);
    } catch (const InputError& e) {
        throw InputError(o.context() + ": " + o.where("file") + ": " + e.what());
    }
    s.warnings.insert(s.warnings.end(), set.warnings.begin(), set.warnings.end());
    VolumeEntry proto;
    proto.source = VolumeSource::dicom_structure;
    proto.file = file;
    if (o.has("grid") && o.has("spacing_mm"))
        o.fail("spacing_mm", "either \"grid\" (a volume's grid) or \"spacing_mm\", not both");
    if (o.has("grid")) {
        proto.grid = o.string_required("grid");
        if (std::none_of(s.volumes.begin(), s.volumes.end(),
                         [&](const VolumeEntry& v) { return v.name == proto.grid; }))
            o.fail("grid",
                   "the name of a volume in \"volumes\" whose grid the ROIs are sampled on");
    } else {
        proto.grid_spacing_mm = o.number("spacing_mm", 1.0, 0.05, 100.0);
    }
    proto.supersample = o.integer("supersample", 1, 1, 8);
    parse_interpolation(o, proto.interpolation);
    const bool outlines = o.boolean("outlines", true);
    const double organ_opacity =
        o.number("organ_opacity", default_opacity(RoiClass::organ), 0.0, 1.0);
    const bool external = o.boolean("external", true);
    TextureEntry texture;
    if (o.has("texture")) texture = parse_texture(o.object("texture"));

    std::string names;
    for (const Roi& r : set.rois) names += (names.empty() ? "" : ", ") + r.name;
    std::vector<std::size_t> chosen;
    bool all = true;
    if (o.has("rois")) {
        const json& r = o.raw("rois");
        if (r.is_string() && r.get<std::string>() == "all") {
        } else if (r.is_array()) {
            all = false;
            for (const std::string& pattern : string_list(o, "rois")) {
                const std::vector<std::size_t> m = match_rois(set, pattern);
                if (m.empty())
                    o.fail("rois", "names of ROIs in " + file + "; '" + pattern +
                                       "' matches none of: " + names);
                chosen.insert(chosen.end(), m.begin(), m.end());
            }
        } else {
            o.fail("rois", "\"all\" or an array of ROI names or globs");
        }
    }
    if (all)
        for (std::size_t i = 0; i < set.rois.size(); ++i) chosen.push_back(i);
    if (o.has("exclude"))
        for (const std::string& pattern : string_list(o, "exclude")) {
            const std::vector<std::size_t> m = match_rois(set, pattern);
            if (m.empty())
                o.fail("exclude", "names of ROIs in " + file + "; '" + pattern +
                                      "' matches none of: " + names);
            chosen.erase(std::remove_if(chosen.begin(), chosen.end(),
                                        [&](std::size_t i) {
                                            return std::find(m.begin(), m.end(), i) != m.end();
                                        }),
                         chosen.end());
        }
    // In file order, each once.
    std::sort(chosen.begin(), chosen.end());
    chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());

    // Per-ROI overrides, by name (as `rois` matches them).
    std::map<std::size_t, std::string> override_key;
    if (o.has("style")) {
        JsonObject st = o.object("style");
        for (auto it = st.value().begin(); it != st.value().end(); ++it) {
            const std::vector<std::size_t> m = match_rois(set, it.key());
            if (m.empty())
                st.fail(it.key(), "the name of a ROI in " + file + " (there are: " + names + ")");
            for (std::size_t i : m) override_key[i] = it.key();
        }
    }
    std::vector<std::string> empty;  // ROIs declared without contours
    for (std::size_t i : chosen) {
        const Roi& roi = set.rois[i];
        if (roi.closed_planar_count() == 0) {
            if (!all)
                o.fail("rois", "ROIs with contours; '" + roi.name + "' in " + file +
                                   " is declared without closed planar contours");
            empty.push_back(roi.name);
            continue;
        }
        const RoiClass kind = classify(roi);
        if (kind == RoiClass::external && !external && all) continue;
        VolumeEntry v = proto;
        v.name = "structure:" + roi.name;
        v.roi = roi.name;
        if (std::any_of(s.volumes.begin(), s.volumes.end(),
                        [&](const VolumeEntry& e) { return e.name == v.name; }))
            o.fail("file",
                   "ROI names unique across the scene's structure sets ('" + roi.name + "' twice)");
        s.volumes.push_back(v);
        SurfaceEntry e;
        e.volume = v.name;
        e.role = SurfaceRole::structure;
        e.label = roi.name;
        e.isovalue = 0.0;
        e.color = roi.display_color ? vec3(srgb_to_linear(roi.display_color->r),
                                           srgb_to_linear(roi.display_color->g),
                                           srgb_to_linear(roi.display_color->b))
                                    : fallback_color(i);
        e.opacity = kind == RoiClass::organ ? organ_opacity : default_opacity(kind);
        e.outline = outlines && kind != RoiClass::external;
        e.target = kind == RoiClass::target;
        e.texture = texture;
        if (override_key.count(i)) {
            JsonObject st = o.object("style");
            JsonObject r = st.object(override_key[i]);
            e.color = vec3(r.numbers("color", 3, vec4(e.color, 0.0), 0.0, 1.0));
            e.opacity = r.number("opacity", e.opacity, 0.0, 1.0);
            e.outline = r.boolean("outline", e.outline);
            e.label = r.string("label", e.label);
            e.first_crossing_only = r.boolean("first_crossing_only", false);
            if (r.has("texture")) e.texture = parse_texture(r.object("texture"));
            r.finish();
        }
        s.surfaces.push_back(e);
    }
    if (!empty.empty()) {
        std::string list;
        for (const std::string& n : empty) list += (list.empty() ? "'" : ", '") + n + "'";
        s.warnings.push_back(file + ": " + std::to_string(empty.size()) +
                             (empty.size() == 1 ? " ROI is" : " ROIs are") +
                             " declared without contours and not drawn: " + list);
    }
    o.finish();
}

void parse_slices(const json& list, const std::string& context, Scene& s) {
    if (!list.is_array())
        throw InputError(context + ": slices: expected an array of slice planes, found " +
                         describe_json(list));
    for (std::size_t i = 0; i < list.size(); ++i) {
        JsonObject o(list[i], context, "slices[" + std::to_string(i) + "]");
        SliceEntry e;
        e.volume = o.string_required("volume");
        if (std::none_of(s.volumes.begin(), s.volumes.end(),
                         [&](const VolumeEntry& v) { return v.name == e.volume; }))
            o.fail("volume", "the name of a CT volume in \"volumes\"");
        const std::string orientation = o.string("orientation", "axial");
        if (orientation == "axial")
            e.orientation = SliceOrientation::axial;
        else if (orientation == "coronal")
            e.orientation = SliceOrientation::coronal;
        else if (orientation == "sagittal")
            e.orientation = SliceOrientation::sagittal;
        else if (orientation == "facing")
            e.orientation = SliceOrientation::facing;
        else
            o.fail("orientation", "\"axial\", \"coronal\", \"sagittal\" or \"facing\"");
        if (o.has("through")) e.through = vec3(o.numbers("through", 3, vec4(0.0)));
        if (o.has("window")) {
            const json& w = o.raw("window");
            if (w.is_string()) {
                const std::string name = w.get<std::string>();
                if (name == "soft_tissue") {
                    e.window_width = 400, e.window_level = 40;
                } else if (name == "bone") {
                    e.window_width = 1800, e.window_level = 400;
                } else if (name == "lung") {
                    e.window_width = 1500, e.window_level = -600;
                } else {
                    o.fail("window",
                           "\"soft_tissue\", \"bone\", \"lung\" or {\"width\": W, \"level\": L}");
                }
                e.window = name;
            } else {
                JsonObject wo = o.object("window");
                e.window = "";
                e.window_width = wo.number_required("width", 1e-6, 1e7);
                e.window_level = wo.number_required("level", -1e7, 1e7);
                wo.finish();
            }
        }
        e.opacity = o.number("opacity", 1.0, 0.0, 1.0);
        if (o.has("clip_margin_mm"))
            e.clip_margin_mm = o.number_required("clip_margin_mm", 0.0, 1e6);
        o.finish();
        s.slices.push_back(e);
    }
}

AnnotationsEntry parse_annotations(JsonObject o) {
    AnnotationsEntry a;
    a.legend = parse_mark(o, "legend", a.legend_at, nullptr);
    a.orientation = parse_mark(o, "orientation", a.orientation_at, nullptr);
    a.scale_bar = parse_mark(o, "scale_bar", a.scale_bar_at, &a.scale_bar_mm);
    a.title = o.string("title", "");
    a.caption = o.string("caption", "");
    a.patient = o.boolean("patient", false);
    if (o.has("font_px")) a.font_px = o.number_required("font_px", 4.0, 1000.0);
    o.finish();
    return a;
}

const char* named_view_names() {
    return "\"anterior\", \"posterior\", \"left\", \"right\", \"superior\", \"inferior\" or "
           "\"oblique\"";
}

bool apply_named_view(CameraEntry& c, const std::string& view) {
    // DESIGN.md "Figures": each view's eye is on the patient's side of its name (LPS).
    struct View {
        const char* name;
        double azimuth, elevation;
        vec3 up;
    };
    static const View views[] = {
        {"anterior", 0, 0, {0, 0, 1}},   {"posterior", 180, 0, {0, 0, 1}},
        {"left", 90, 0, {0, 0, 1}},      {"right", -90, 0, {0, 0, 1}},
        {"superior", 0, 90, {0, -1, 0}}, {"inferior", 0, -90, {0, -1, 0}},
        {"oblique", 30, 20, {0, 0, 1}},
    };
    for (const View& v : views)
        if (view == v.name) {
            c.view = view;
            c.orbit = true;
            c.azimuth_deg = v.azimuth;
            c.elevation_deg = v.elevation;
            c.up = v.up;
            return true;
        }
    return false;
}

SheetEntry parse_sheet(JsonObject o, const Scene& s) {
    SheetEntry sheet;
    const json& views = o.array("views");
    if (views.empty())
        o.fail("views", "at least one named view (" + std::string(named_view_names()) + ")");
    if (views.size() > 16) o.fail("views", "at most 16 views on one page");
    for (std::size_t i = 0; i < views.size(); ++i) {
        CameraEntry scratch;
        if (!views[i].is_string() || !apply_named_view(scratch, views[i].get<std::string>()))
            o.fail("views[" + std::to_string(i) + "]", named_view_names());
        sheet.views.push_back(views[i].get<std::string>());
    }
    sheet.columns = o.integer("columns", 0, 0, int(views.size()));
    const CameraEntry& c = s.camera;
    if (c.projection != Projection::orthographic)
        o.fail("views",
               "a camera with \"projection\": \"orthographic\" (the panels share one scale, "
               "which a perspective camera has only at one depth)");
    if (!c.orbit)
        o.fail("views", "a camera without \"eye\"/\"target\" (each panel is seen from its view)");
    if (s.animation.frames > 0) o.fail("views", "a still: a sheet is not an animation's frame");
    o.finish();
    return sheet;
}

void add_structure_outlines(Scene& s) {
    std::vector<int> outlined;
    for (std::size_t i = 0; i < s.surfaces.size(); ++i)
        if (s.surfaces[i].outline) outlined.push_back(int(i));
    if (outlined.empty()) return;
    LinesEntry& l = s.lines;
    if (!l.enabled) {
        l = LinesEntry{};
        l.enabled = true;
        l.style.visible.width_px = 1.5;
        // Outlines of doses and structures (smooth fields already) are drawn where the field
        // puts them, whole and opaque: no smoothing scale, no hysteresis, no fading.
        l.reconstruction.scale_mm = 0.0;
        l.hysteresis.length_px = 0.0;
        l.hysteresis.fade = false;
    }
    std::vector<StyleRule> rules;
    for (int i : outlined) {
        if (std::find(l.surfaces.begin(), l.surfaces.end(), i) == l.surfaces.end())
            l.surfaces.push_back(i);
        // Before the scene's rules, which may restyle them.
        const SurfaceEntry& e = s.surfaces[std::size_t(i)];
        StyleRule r;
        r.surface = i;
        r.color = e.outline_color.value_or(0.45 * e.color);
        // 1.5 px at 800 pixels high, as thick on the page at any size.
        const double scale = std::max(1.0, s.image.height / 800.0);
        r.width_px = 1.5 * scale;
        if (!e.outline_dash_px.empty()) {
            r.dash_px = e.outline_dash_px;
            for (double& d : *r.dash_px) d *= scale;
        }
        rules.push_back(r);
    }
    l.style.rules.insert(l.style.rules.begin(), rules.begin(), rules.end());
}

}  // namespace isoink
