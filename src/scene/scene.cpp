#include "scene/scene.h"

#include "core/error.h"
#include "lines/line_families.h"
#include "scene/scene_parse.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace isoink {
namespace fs = std::filesystem;

// "$ISOINK_DATA/..." names the shared data folder: the ISOINK_DATA environment variable, or
// ../shared/data from the working directory. Other relative paths are the scene file's.
std::string resolve(const std::string& base_dir, const std::string& p) {
    const std::string key = "$ISOINK_DATA";
    if (p.rfind(key, 0) == 0) {
        const char* env = std::getenv("ISOINK_DATA");
        const std::string root = env && *env ? env : "../shared/data";
        if (!fs::is_directory(root))
            throw InputError(p + ": the shared data folder " + root +
                             " does not exist; set ISOINK_DATA to it");
        return (fs::path(root) / p.substr(std::min(p.size(), key.size() + 1)))
            .lexically_normal()
            .string();
    }
    if (p.empty() || fs::path(p).is_absolute() || base_dir.empty()) return p;
    return (fs::path(base_dir) / p).lexically_normal().string();
}

namespace {

RawLayout parse_raw(JsonObject o) {
    RawLayout r;
    const vec4 dims = o.numbers("dims", 3, vec4(0.0), 1, 1 << 30);
    for (int a = 0; a < 3; ++a) {
        if (dims[a] != std::floor(dims[a])) o.fail("dims", "three positive integers");
        r.dims[a] = int(dims[a]);
    }
    if (!o.has("dims")) o.fail("dims", "three positive integers");
    const std::string type = o.string_required("type");
    if (!parse_sample_type(type, r.type))
        o.fail("type", "one of uint8, int8, uint16, int16, uint32, int32, float32, float64");
    r.spacing = vec3(o.numbers("spacing", 3, vec4(1.0), 1e-9, 1e9));
    r.origin = vec3(o.numbers("origin", 3, vec4(0.0)));
    const std::string order = o.string("byte_order", "little");
    if (order != "little" && order != "big") o.fail("byte_order", "\"little\" or \"big\"");
    r.big_endian = order == "big";
    r.header_bytes = std::uint64_t(o.number("header_bytes", 0, 0, 1e15));
    o.finish();
    return r;
}

VolumeEntry parse_volume(JsonObject o, const std::string& name, const std::string& base_dir,
                         std::shared_ptr<const Volume> provided = nullptr) {
    VolumeEntry v;
    v.name = name;
    if (o.has("nan")) {
        const json& n = o.raw("nan");
        if (n.is_string() && n.get<std::string>() == "error") {
            v.load.nan.replace = false;
        } else if (n.is_number() && std::isfinite(n.get<double>())) {
            v.load.nan.replace = true;
            v.load.nan.replacement = n.get<double>();
        } else {
            o.fail("nan", "\"error\" or a finite replacement value");
        }
    }
    // Exactly one source key.
    const char* kinds[] = {"file",     "phantom",         "dicom_dose",
                           "dicom_ct", "dicom_structure", "difference"};
    int count = 0;
    for (const char* k : kinds) count += o.has(k);
    if (count != 1 && !(provided && count == 0))
        o.fail("file",
               "exactly one of \"file\", \"phantom\", \"dicom_dose\", \"dicom_ct\", "
               "\"dicom_structure\", \"difference\"");
    if (o.has("prescription_gy"))
        v.prescription_gy = o.number_required("prescription_gy", 1e-6, 1e6);
    if (o.has("plan")) v.plan = resolve(base_dir, o.string_required("plan"));
    if (provided && count == 0) {
        // The caller's samples stand for it; only nan, prescription_gy and plan apply.
    } else if (o.has("file")) {
        v.file = resolve(base_dir, o.string_required("file"));
        if (o.has("raw")) v.load.raw = parse_raw(o.object("raw"));
    } else if (o.has("dicom_dose")) {
        v.source = VolumeSource::dicom_dose;
        v.file = resolve(base_dir, o.string_required("dicom_dose"));
    } else if (o.has("dicom_ct")) {
        v.source = VolumeSource::dicom_ct;
        v.file = resolve(base_dir, o.string_required("dicom_ct"));
        v.series = o.string("series", "");
    } else if (o.has("difference")) {
        v.source = VolumeSource::difference;
        const json& ab = o.array("difference");
        if (ab.size() != 2 || !ab[0].is_string() || !ab[1].is_string())
            o.fail("difference", "[\"A\", \"B\"]: the names of two volumes (A − B)");
        v.minuend = ab[0].get<std::string>();
        v.subtrahend = ab[1].get<std::string>();
    } else if (o.has("dicom_structure")) {
        v.source = VolumeSource::dicom_structure;
        v.file = resolve(base_dir, o.string_required("dicom_structure"));
        v.roi = o.string_required("roi");
        if (o.has("grid") == o.has("spacing_mm"))
            o.fail("grid",
                   "exactly one of \"grid\" (a volume whose grid the ROI is sampled on) or "
                   "\"spacing_mm\" (an axis-aligned grid)");
        if (o.has("grid"))
            v.grid = o.string_required("grid");
        else
            v.grid_spacing_mm = o.number_required("spacing_mm", 0.05, 100.0);
        v.supersample = o.integer("supersample", 1, 1, 8);
        parse_interpolation(o, v.interpolation);
    } else {
        v.source = VolumeSource::phantom;
        v.phantom = o.string_required("phantom");
        // Every other key is a phantom parameter; make_phantom rejects unknown ones.
        for (auto it = o.value().begin(); it != o.value().end(); ++it) {
            if (it.key() == "phantom" || it.key() == "nan" || it.key() == "prescription_gy" ||
                it.key() == "plan")
                continue;
            v.phantom_params[it.key()] = o.number_required(it.key());
        }
    }
    o.finish();
    if (provided) {
        // Whatever source the entry names, the caller's samples stand for it.
        VolumeEntry p;
        p.name = name;
        p.source = VolumeSource::provided;
        p.load = v.load;
        p.prescription_gy = v.prescription_gy;
        p.plan = v.plan;
        p.provided = std::move(provided);
        v = std::move(p);
    }
    return v;
}

// One key of a texture object, read as its entry in the texture table says.
void read_texture_key(JsonObject& t, const TextureKey& key, TextureParams& p) {
    using P = TextureParams;
    struct Reader {
        JsonObject& t;
        const TextureKey& key;
        TextureParams& p;
        void operator()(double P::*m) const { p.*m = t.number(key.name, p.*m, key.lo, key.hi); }
        void operator()(std::uint64_t P::*m) const {
            const double x = t.number(key.name, double(p.*m), key.lo, key.hi);
            if (x != std::floor(x)) t.fail(key.name, "an integer in [0, 2^53]");
            p.*m = std::uint64_t(x);
        }
        void operator()(bool P::*m) const { p.*m = t.boolean(key.name, p.*m); }
        void operator()(std::optional<vec3> P::*m) const {
            p.*m = vec3(t.numbers(key.name, 3, vec4(0.0), key.lo, key.hi));
        }
        void operator()(Kernel P::*m) const {
            if (!parse_kernel(t.string_required(key.name), p.*m))
                t.fail(key.name, "one of " + kernel_names());
        }
        void operator()(std::string P::*m) const {
            const std::string axes = t.string_required(key.name);
            if (axes.empty() || axes.find_first_not_of("xyz") != std::string::npos)
                t.fail(key.name, "letters from xyz, e.g. \"xz\"");
            p.*m = axes;
        }
    };
    std::visit(Reader{t, key, p}, key.member);
}

}  // namespace

// Every texture key is accepted with every texture type, so `isoink compare` can switch the
// type of one scene and keep the parameters of each; a type uses the keys that concern it.
void parse_interpolation(JsonObject& o, ContourInterpolation& out) {
    if (o.has("interpolation") &&
        !parse_contour_interpolation(o.string("interpolation", "cubic"), out))
        o.fail("interpolation",
               "\"cubic\" (smooth across the contour planes, rounded caps) or \"linear\" (the "
               "earlier reconstruction: a kink at each plane, flat lids)");
}

TextureEntry parse_texture(JsonObject t) {
    TextureEntry e;
    const TextureKind* kind = find_texture_kind(t.string_required("type"));
    if (!kind) t.fail("type", "one of " + texture_type_names());
    e.type = kind->type;
    for (const TextureKey& key : texture_keys())
        if (t.has(key.name)) read_texture_key(t, key, e.params);
    for (const char* size : {"spacing", "length", "width"}) {
        const std::string px = std::string(size) + "_px", mm = std::string(size) + "_mm";
        if (t.has(px) && t.has(mm)) t.fail(px, "either \"" + px + "\" or \"" + mm + "\", not both");
    }
    t.finish();
    return e;
}

namespace {

SurfaceEntry parse_surface(JsonObject o, const std::vector<VolumeEntry>& volumes) {
    SurfaceEntry s;
    s.volume = o.string_required("volume");
    bool found = false;
    std::string names;
    for (const VolumeEntry& v : volumes) {
        found |= v.name == s.volume;
        names += (names.empty() ? "" : ", ") + v.name;
    }
    if (!found) o.fail("volume", "the name of a volume in \"volumes\" (" + names + ")");
    if (o.has("isovalue") == o.has("isovalue_percent"))
        o.fail("isovalue",
               "exactly one of \"isovalue\" (stored units) or \"isovalue_percent\" (of the "
               "prescription)");
    if (o.has("isovalue"))
        s.isovalue = o.number_required("isovalue");
    else
        s.isovalue_percent = o.number_required("isovalue_percent", 0.0, 1000.0);
    s.color = vec3(o.numbers("color", 3, vec4(0.8), 0.0, 1.0));
    s.opacity = o.number("opacity", 1.0, 0.0, 1.0);
    s.first_crossing_only = o.boolean("first_crossing_only", false);
    if (o.has("texture")) s.texture = parse_texture(o.object("texture"));
    s.label = o.string("label", "");
    o.finish();
    return s;
}

CameraEntry parse_camera(JsonObject o) {
    CameraEntry c;
    const std::string projection = o.string("projection", "perspective");
    if (projection == "orthographic")
        c.projection = Projection::orthographic;
    else if (projection != "perspective")
        o.fail("projection", "\"perspective\" or \"orthographic\"");
    c.fov_deg = o.number("fov_deg", 30.0, 0.1, 170.0);
    if (o.has("height_mm")) c.height_mm = o.number_required("height_mm", 1e-6, 1e9);
    const std::string fit = o.string("fit", "sphere");
    if (fit != "sphere" && fit != "content") o.fail("fit", "\"sphere\" or \"content\"");
    c.fit_content = fit == "content";
    const bool orbit = o.has("orbit"), explicit_eye = o.has("eye");
    if (o.has("view")) {
        if (explicit_eye) o.fail("view", "either \"view\" or \"eye\"/\"target\", not both");
        if (!apply_named_view(c, o.string_required("view"))) o.fail("view", named_view_names());
    }
    c.up = vec3(o.numbers("up", 3, vec4(c.up, 0.0)));
    if (!(glm::length(c.up) > 0.0)) o.fail("up", "a non-zero vector");
    if (orbit && explicit_eye) o.fail("eye", "either \"orbit\" or \"eye\"/\"target\", not both");
    if (explicit_eye) {
        c.orbit = false;
        c.eye = vec3(o.numbers("eye", 3, vec4(0.0)));
        c.target = vec3(o.numbers("target", 3, vec4(0.0)));
        if (!o.has("target")) o.fail("target", "the point the camera looks at, [x, y, z] in mm");
    } else if (orbit) {
        JsonObject b = o.object("orbit");
        if (!c.view.empty() && (b.has("azimuth_deg") || b.has("elevation_deg")))
            b.fail(b.has("azimuth_deg") ? "azimuth_deg" : "elevation_deg",
                   "no angle: camera.view \"" + c.view +
                       "\" sets them (orbit may give "
                       "distance_mm and center)");
        c.azimuth_deg = b.number("azimuth_deg", c.azimuth_deg, -1e6, 1e6);
        c.elevation_deg = b.number("elevation_deg", c.elevation_deg, -90.0, 90.0);
        if (b.has("distance_mm")) c.distance_mm = b.number_required("distance_mm", 1e-6, 1e9);
        if (b.has("center")) c.center = vec3(b.numbers("center", 3, vec4(0.0)));
        b.finish();
    }
    o.finish();
    return c;
}

void parse_image(JsonObject o, Scene& s) {
    s.image.width = o.integer("width", 800, 1, 32768);
    s.image.height = o.integer("height", s.image.width, 1, 32768);
    s.render.samples = o.integer("samples", 4, 1, 4096);
    s.render.seed = std::uint64_t(o.number("seed", 1, 0, 9007199254740992.0));
    s.render.background = fvec4(o.numbers("background", 4, vec4(1.0), 0.0, 1.0));
    s.image.vector_raster = o.boolean("vector_raster", false);
    o.finish();
}

void parse_render(JsonObject o, Scene& s) {
    const std::string method = o.string("method", "exact");
    if (method == "march")
        s.render.method = IntersectMethod::march;
    else if (method != "exact")
        o.fail("method", "\"exact\" or \"march\"");
    s.render.step_mm = o.number("step_mm", 0.5, 1e-4, 1e6);
    s.render.max_crossings = o.integer("max_crossings", 64, 1, 4096);
    s.render.termination_alpha = o.number("termination_alpha", 0.995, 0.5, 1.0);
    if (o.has("packets")) s.render.packets = o.boolean("packets", true);
    o.finish();
}

LineStroke parse_stroke(JsonObject o, LineStroke s) {
    s.omit = o.boolean("omit", s.omit);
    s.width_px = o.number("width_px", s.width_px, 0.01, 1000.0);
    s.color = vec3(o.numbers("color", 3, vec4(s.color, 0.0), 0.0, 1.0));
    if (o.has("dash_px")) {
        const json& d = o.array("dash_px");
        s.dash_px.clear();
        for (const json& x : d) {
            if (!x.is_number() || !(x.get<double>() > 0))
                o.fail("dash_px", "an array of positive lengths in pixels");
            s.dash_px.push_back(x.get<double>());
        }
    }
    o.finish();
    return s;
}

StyleRule parse_rule(JsonObject o, std::size_t surface_count, std::size_t plane_count) {
    StyleRule r;
    if (o.has("when")) {
        JsonObject w = o.object("when");
        if (w.has("type")) {
            const LineFamily* family = find_line_family(w.string_required("type"));
            if (!family) w.fail("type", line_family_names());
            r.type = family->type;
        }
        if (w.has("surface")) r.surface = w.integer("surface", 0, 0, int(surface_count) - 1);
        if (w.has("interior")) r.interior = w.boolean("interior", false);
        if (w.has("visible")) r.visible = w.boolean("visible", true);
        if (w.has("plane")) {
            if (plane_count == 0)
                w.fail("plane", "the index of one of lines.planes (there are none)");
            r.plane = w.integer("plane", 0, 0, int(plane_count) - 1);
        }
        if (w.has("side")) {
            JsonObject sd = w.object("side");
            if (plane_count == 0)
                sd.fail("plane", "the index of one of lines.planes (there are none)");
            r.side_plane = sd.integer("plane", 0, 0, int(plane_count) - 1);
            const std::string side = sd.string_required("side");
            if (side != "positive" && side != "negative")
                sd.fail("side", "\"positive\" or \"negative\"");
            r.side_positive = side == "positive";
            sd.finish();
        }
        if (w.has("shorter_than_px"))
            r.shorter_than_px = w.number_required("shorter_than_px", 0.0, 1e9);
        w.finish();
    }
    if (o.has("omit")) r.omit = o.boolean("omit", false);
    if (o.has("width_px")) r.width_px = o.number_required("width_px", 0.01, 1000.0);
    if (o.has("color")) r.color = vec3(o.numbers("color", 3, vec4(0.0), 0.0, 1.0));
    if (o.has("dash_px")) {
        LineStroke dashed = parse_stroke(
            JsonObject(json{{"dash_px", o.raw("dash_px")}}, o.context(), o.path()), LineStroke{});
        r.dash_px = dashed.dash_px;
    }
    o.finish();
    return r;
}

// The scene's `lines` object as the line families read it (lines/line_family_options.h).
// It reads through the scene's own JsonObject, so the keys it reads count as read there.
class JsonLineKeys final : public LineKeyReader {
public:
    explicit JsonLineKeys(JsonObject& o) : o_(o) {}
    // An element of an array: its own object.
    explicit JsonLineKeys(std::unique_ptr<JsonObject> owned)
        : owned_(std::move(owned)), o_(*owned_) {}
    bool has(const std::string& key) const override { return o_.has(key); }
    bool boolean(const std::string& key, bool fallback) override {
        return o_.boolean(key, fallback);
    }
    double number(const std::string& key, double fallback, double lo, double hi) override {
        return o_.number(key, fallback, lo, hi);
    }
    double number_required(const std::string& key) override { return o_.number_required(key); }
    std::string string_required(const std::string& key) override { return o_.string_required(key); }
    vec3 vector3(const std::string& key) override { return vec3(o_.numbers(key, 3, vec4(0.0))); }
    std::size_t array_size(const std::string& key) override { return o_.array(key).size(); }
    std::unique_ptr<LineKeyReader> element(const std::string& key, std::size_t i) override {
        return std::make_unique<JsonLineKeys>(std::make_unique<JsonObject>(
            o_.array(key)[i], o_.context(), o_.where(key) + "[" + std::to_string(i) + "]"));
    }
    void finish() const override { o_.finish(); }
    [[noreturn]] void fail(const std::string& key, const std::string& expected) const override {
        o_.fail(key, expected);
    }

private:
    std::unique_ptr<JsonObject> owned_;  // an element's (the top level is the scene's)
    JsonObject& o_;
};

LinesEntry parse_lines(JsonObject o, std::size_t surface_count) {
    LinesEntry l;
    l.enabled = true;
    if (o.has("surfaces")) {
        for (const json& s : o.array("surfaces")) {
            if (!s.is_number_integer() || s.get<int>() < 0 || s.get<std::size_t>() >= surface_count)
                o.fail("surfaces", "indices of the scene's surfaces (0 … " +
                                       std::to_string(surface_count - 1) + ")");
            l.surfaces.push_back(s.get<int>());
        }
    } else {
        for (std::size_t i = 0; i < surface_count; ++i) l.surfaces.push_back(int(i));
    }
    JsonLineKeys keys(o);
    read_line_families(keys, l.families);
    l.hysteresis.suggestive.low = l.families.suggestive_threshold;
    if (o.has("kernel")) {
        const std::string k = o.string("kernel", "bspline3");
        if (!parse_line_kernel(k, l.reconstruction.kernel))
            o.fail("kernel", "\"bspline3\" (smooth, the default) or \"central\" (the papers')");
    }
    if (o.has("scale_mm") && !(o.raw("scale_mm").is_string() && o.raw("scale_mm") == "auto")) {
        if (!o.raw("scale_mm").is_number())
            o.fail("scale_mm", "\"auto\" or a number of mm in [0, 10000]");
        l.reconstruction.scale_mm = o.number("scale_mm", 0.0, 0.0, 1e4);
        if (l.reconstruction.scale_mm > 0.0 && l.reconstruction.kernel == LineKernel::central)
            o.fail("scale_mm", "0 with kernel \"central\" (a scale needs the smooth kernel)");
    }
    if (o.has("strong")) {
        JsonObject st = o.object("strong");
        l.hysteresis.contour.high = st.number("contour", l.hysteresis.contour.high, 0.0, 1e9);
        l.hysteresis.suggestive.high =
            st.number("suggestive", l.hysteresis.suggestive.high, 0.0, 1e9);
        st.finish();
    }
    l.hysteresis.length_px = o.number("strong_length_px", l.hysteresis.length_px, 0.0, 1e6);
    l.hysteresis.fade = o.boolean("fade", true);
    l.coherence = o.boolean("coherence", false);
    const std::string seeding = o.string("seeding", "auto");
    if (seeding == "brute_force")
        l.seeding = LineSeeding::brute_force;
    else if (seeding == "seeded")
        l.seeding = LineSeeding::seeded;
    else if (seeding != "auto")
        o.fail("seeding", "\"auto\", \"brute_force\" or \"seeded\"");
    if (o.has("probes")) l.probes = o.integer("probes", 0, 0, 100000000);
    l.recall = o.boolean("recall", false);
    l.visibility_stride = o.integer("visibility_stride", 1, 1, 1024);
    l.depth_offset_mm = o.number("depth_offset_mm", -1.0, -1.0, 1e6);
    l.style.min_length_px = o.number("min_length_px", 0.0, 0.0, 1e6);
    if (o.has("style")) {
        JsonObject st = o.object("style");
        if (st.has("visible"))
            l.style.visible = parse_stroke(st.object("visible"), l.style.visible);
        if (st.has("hidden")) l.style.hidden = parse_stroke(st.object("hidden"), l.style.hidden);
        if (st.has("rules")) {
            const json& rules = st.array("rules");
            for (std::size_t i = 0; i < rules.size(); ++i)
                l.style.rules.push_back(
                    parse_rule(JsonObject(rules[i], o.context(),
                                          st.where("rules") + "[" + std::to_string(i) + "]"),
                               surface_count, l.families.planes.size()));
        }
        st.finish();
    }
    l.style.planes = l.families.planes;
    o.finish();
    return l;
}

Range parse_range(JsonObject& o, const std::string& key, double lo, double hi) {
    if (!o.has(key)) return std::nullopt;
    const json& a = o.array(key);
    if (a.size() != 2 || !a[0].is_number() || !a[1].is_number())
        o.fail(key, "[first, last]: two numbers in [" + std::to_string(lo) + ", " +
                        std::to_string(hi) + "]");
    const double x = a[0].get<double>(), y = a[1].get<double>();
    if (!(x >= lo && x <= hi && y >= lo && y <= hi))
        o.fail(key, "[first, last]: two numbers in [" + std::to_string(lo) + ", " +
                        std::to_string(hi) + "]");
    return std::make_pair(x, y);
}

AnimationEntry parse_animation(JsonObject o, const Scene& s) {
    AnimationEntry a;
    a.frames = o.integer("frames", 2, 1, 100000);
    const std::string strokes = o.string("strokes", "carry");
    if (strokes != "carry" && strokes != "reseed") o.fail("strokes", "\"carry\" or \"reseed\"");
    a.carry_strokes = strokes == "carry";
    if (o.has("camera")) {
        JsonObject c = o.object("camera");
        if (!s.camera.orbit)
            c.fail("azimuth_deg", "an orbit camera (the scene's camera gives eye/target)");
        a.azimuth_deg = parse_range(c, "azimuth_deg", -1e6, 1e6);
        a.elevation_deg = parse_range(c, "elevation_deg", -90.0, 90.0);
        a.distance_mm = parse_range(c, "distance_mm", 1e-6, 1e9);
        c.finish();
    }
    if (o.has("surfaces")) {
        const json& list = o.array("surfaces");
        if (list.size() > s.surfaces.size())
            o.fail("surfaces", "at most one entry per scene surface (" +
                                   std::to_string(s.surfaces.size()) + ")");
        for (std::size_t i = 0; i < list.size(); ++i) {
            JsonObject e(list[i], o.context(), o.where("surfaces") + "[" + std::to_string(i) + "]");
            a.isovalue.push_back(parse_range(e, "isovalue", -1e300, 1e300));
            a.isovalue_percent.push_back(parse_range(e, "isovalue_percent", 0.0, 1e6));
            if (a.isovalue.back() && a.isovalue_percent.back())
                e.fail("isovalue_percent", "either isovalue or isovalue_percent, not both");
            e.finish();
        }
    }
    o.finish();
    return a;
}

void parse_shading(JsonObject o, ShadingParams& p) {
    p.ambient = o.number("ambient", p.ambient, 0.0, 10.0);
    p.diffuse = o.number("diffuse", p.diffuse, 0.0, 10.0);
    p.specular = o.number("specular", p.specular, 0.0, 10.0);
    p.shininess = o.number("shininess", p.shininess, 1.0, 10000.0);
    p.headlight = o.number("headlight", p.headlight, 0.0, 10.0);
    o.finish();
}

}  // namespace

json parse_scene_text(const std::string& text, const std::string& context) {
    return parse_json(text, context, /*comments=*/true);
}

Scene parse_caller_scene(const std::string& text, const ProvidedVolumes& provided) {
    return parse_scene(parse_scene_text(text, "scene"), "scene", "", &provided);
}

json read_scene_json(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the scene file");
    // Read chunk by chunk, at most one chunk past the limit: a scene is a small JSON file, and a
    // path such as /dev/zero (or a volume named by mistake) must not be read to its end.
    constexpr std::size_t limit = std::size_t(64) << 20;
    std::string text;
    char chunk[1 << 16];
    while (text.size() <= limit) {
        in.read(chunk, sizeof chunk);
        text.append(chunk, std::size_t(in.gcount()));
        if (!in) break;
    }
    if (text.size() > limit)
        throw InputError(path + ": more than 64 MiB; expected a scene, a small JSON file");
    return parse_scene_text(text, path);
}

Scene parse_scene(const json& doc, const std::string& context, const std::string& base_dir,
                  const ProvidedVolumes* provided) {
    Scene s;
    s.path = context;
    JsonObject top(doc, context, "");
    {
        auto given = [&](const std::string& name) -> std::shared_ptr<const Volume> {
            if (!provided) return nullptr;
            const auto it = provided->find(name);
            return it == provided->end() ? nullptr : it->second;
        };
        const bool any_provided = provided && !provided->empty();
        // A structure set's ROIs are volumes of their own: a scene of structures needs no others.
        const bool structures = top.has("structures");
        const json no_volumes = json::object();
        JsonObject vols = (any_provided || structures) && !top.has("volumes")
                              ? JsonObject(no_volumes, context, "volumes")
                              : top.object("volumes");
        if (vols.value().empty() && !any_provided && !structures)
            top.fail("volumes", "at least one named volume");
        for (auto it = vols.value().begin(); it != vols.value().end(); ++it)
            s.volumes.push_back(
                parse_volume(vols.object(it.key()), it.key(), base_dir, given(it.key())));
        vols.finish();
        if (provided)
            for (const auto& [name, volume] : *provided)
                if (!vols.value().contains(name))
                    s.volumes.push_back(
                        parse_volume(JsonObject(no_volumes, context, "volumes." + name), name,
                                     base_dir, volume));
        for (const VolumeEntry& v : s.volumes) {
            if (v.source != VolumeSource::difference) continue;
            for (const std::string& n : {v.minuend, v.subtrahend}) {
                const auto w = std::find_if(s.volumes.begin(), s.volumes.end(),
                                            [&](const VolumeEntry& e) { return e.name == n; });
                if (w == s.volumes.end() || w->source == VolumeSource::difference)
                    JsonObject(vols.object(v.name))
                        .fail("difference", "the names of two volumes that are not differences ('" +
                                                n + "' is not one)");
            }
        }
    }
    // Surfaces first, then the isodose levels and structures appended in that order (their
    // indices follow the scene's surfaces).
    if (top.has("surfaces")) {
        const json& surfaces = top.array("surfaces");
        for (std::size_t i = 0; i < surfaces.size(); ++i)
            s.surfaces.push_back(parse_surface(
                JsonObject(surfaces[i], context, "surfaces[" + std::to_string(i) + "]"),
                s.volumes));
    }
    if (top.has("isodoses")) {
        // One set, or several (two plans: the second drawn as outlines, say).
        const json& sets = top.raw("isodoses");
        if (sets.is_array()) {
            for (std::size_t i = 0; i < sets.size(); ++i)
                parse_isodoses(JsonObject(sets[i], context, "isodoses[" + std::to_string(i) + "]"),
                               s);
        } else {
            parse_isodoses(top.object("isodoses"), s);
        }
    }
    if (top.has("structures")) parse_structures(top.object("structures"), s, base_dir);
    if (s.surfaces.empty())
        top.fail("surfaces",
                 "at least one surface (in \"surfaces\", \"isodoses\" or \"structures\")");
    if (top.has("camera")) s.camera = parse_camera(top.object("camera"));
    if (top.has("image"))
        parse_image(top.object("image"), s);
    else
        s.render.samples = 4;
    if (top.has("render")) parse_render(top.object("render"), s);
    if (top.has("shading")) parse_shading(top.object("shading"), s.shading);
    if (top.has("lights")) {
        const json& lights = top.array("lights");
        for (std::size_t i = 0; i < lights.size(); ++i) {
            JsonObject l(lights[i], context, "lights[" + std::to_string(i) + "]");
            DirectionalLight d;
            d.toward = vec3(l.numbers("direction", 3, vec4(0, -1, 1, 0)));
            if (!(glm::length(d.toward) > 0.0))
                l.fail("direction", "a non-zero vector toward the light");
            d.intensity = l.number("intensity", 0.5, 0.0, 10.0);
            l.finish();
            s.shading.lights.push_back(d);
        }
    }
    if (top.has("lines")) s.lines = parse_lines(top.object("lines"), s.surfaces.size());
    add_structure_outlines(s);
    if (top.has("slices")) parse_slices(top.raw("slices"), context, s);
    if (top.has("annotations")) s.annotations = parse_annotations(top.object("annotations"));
    if (top.has("animation")) s.animation = parse_animation(top.object("animation"), s);
    if (top.has("sheet")) s.sheet = parse_sheet(top.object("sheet"), s);
    s.output = resolve(base_dir, top.string("output", ""));
    if (s.animation.frames > 0 && !s.output.empty() && frame_output(s.output, 0) == s.output)
        top.fail(
            "output",
            "a name with the frame number's place, e.g. \"out/frame_%04d.png\", for an animation");
    top.finish();
    return s;
}

std::string frame_output(const std::string& pattern, int frame) {
    // One %d-style field (optionally 0-padded with a width); "%%" is a literal percent.
    std::string out;
    bool done = false;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') {
            out += pattern[i];
            continue;
        }
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            out += '%';
            ++i;
            continue;
        }
        std::size_t j = i + 1;
        const bool zero = j < pattern.size() && pattern[j] == '0';
        int width = 0;
        // Widths past 12 digits are not a frame field (and must not overflow: a fuzz finding).
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j]))) {
            if (width <= 12) width = width * 10 + (pattern[j] - '0');
            ++j;
        }
        if (done || j >= pattern.size() || pattern[j] != 'd' || width > 12) {
            out += pattern[i];
            continue;
        }
        std::string digits = std::to_string(frame);
        if (int(digits.size()) < width)
            digits.insert(0, std::size_t(width) - digits.size(), zero ? '0' : ' ');
        out += digits;
        i = j;
        done = true;
    }
    return out;
}

CameraSpec resolve_camera(const CameraEntry& c, const Box& bounds, double aspect) {
    CameraSpec spec;
    spec.projection = c.projection;
    spec.fov_deg = c.fov_deg;
    const double radius = 0.5 * glm::length(bounds.extent());
    // Fit the bounding sphere in the narrower of the two image directions.
    const double fit = aspect < 1.0 ? 1.0 / aspect : 1.0;
    spec.height_mm = c.height_mm.value_or(1.8 * radius * fit);
    if (c.orbit) {
        const vec3 center = c.center.value_or(bounds.center());
        double half = glm::radians(c.fov_deg) * 0.5;
        if (aspect < 1.0) half = std::atan(std::tan(half) * aspect);
        // The box's bounding sphere overstates most shapes: 0.9 of it still frames them.
        const double distance = c.distance_mm.value_or(0.9 * radius / std::sin(half));
        spec.eye = orbit_eye(center, c.azimuth_deg, c.elevation_deg, distance);
        spec.target = center;
        spec.up = c.up;
    } else {
        spec.eye = c.eye;
        spec.target = c.target;
        spec.up = c.up;
    }
    return spec;
}

}  // namespace isoink
