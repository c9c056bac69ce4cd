#include "view/view_session.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/memory.h"
#include "io/image_writer.h"
#include "io/jpeg_writer.h"
#include "io/line_drawing.h"
#include "pipeline/render_pipeline.h"
#include "scene/scene.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace isoink {
namespace {

namespace fs = std::filesystem;

const char* role_name(SurfaceRole r) {
    return r == SurfaceRole::isodose     ? "isodose"
           : r == SurfaceRole::structure ? "structure"
                                         : "surface";
}

json vec_json(const vec3& v) { return json::array({v.x, v.y, v.z}); }

}  // namespace

std::string changed_file_key(const json& opened, const json& edited) {
    const auto at = [](const json& j, const char* key) {
        return j.is_object() && j.contains(key) ? j.at(key) : json();
    };
    if (at(opened, "volumes") != at(edited, "volumes")) return "volumes";
    if (at(at(opened, "structures"), "file") != at(at(edited, "structures"), "file"))
        return "structures.file";
    return "";
}

ViewSession::ViewSession(json doc, std::string context, std::string base_dir)
    : base_(std::move(doc)),
      context_(std::move(context)),
      base_dir_(std::move(base_dir)),
      shared_(memory_limit_bytes() / 4) {
    parse(base_);  // a scene that does not parse is refused before the server starts
}

Scene ViewSession::parse(const json& doc) const {
    if (!doc.is_object()) throw InputError(context_ + ": the scene is not a JSON object");
    const std::string key = changed_file_key(base_, doc);
    if (!key.empty())
        throw InputError(context_ + ": " + key +
                         ": the viewer reads only the files the opened scene names; open another "
                         "scene to read others");
    json d = doc;
    d.erase("sheet");  // the viewer shows one view at a time
    return parse_scene(d, context_, base_dir_);
}

json ViewSession::layers(const json& doc) const {
    const Scene s = parse(doc);
    json out = json::array();
    for (std::size_t i = 0; i < s.surfaces.size(); ++i) {
        const SurfaceEntry& e = s.surfaces[i];
        json l = {{"index", i},
                  {"role", role_name(e.role)},
                  {"label", e.label},
                  {"volume", e.volume},
                  {"color", vec_json(e.color)},
                  {"opacity", e.opacity},
                  {"texture", texture_kind(e.texture.type).name},
                  {"outline", e.outline}};
        if (e.role == SurfaceRole::isodose) {
            // "95 %" (the legend's Gy needs the dose's prescription, known once it loads).
            l["set"] = e.isodose_set;
            char text[64];
            if (e.isovalue_percent) {
                l["percent"] = *e.isovalue_percent;
                std::snprintf(text, sizeof text, "%g %%", *e.isovalue_percent);
            } else {
                std::snprintf(text, sizeof text, "%g Gy", e.isovalue);
            }
            l["label"] = std::string(text) + (e.set_label.empty() ? "" : " · " + e.set_label);
        }
        if (e.role == SurfaceRole::structure && e.volume.rfind("structure:", 0) == 0) {
            l["name"] = e.volume.substr(10);
            if (e.label.empty()) l["label"] = e.volume.substr(10);
        }
        out.push_back(l);
    }
    return out;
}

Frame ViewSession::render(const FrameRequest& r) {
    const auto received = std::chrono::steady_clock::now();
    if (!r.format.empty() && r.format != "png" && r.format != "jpeg")
        throw InputError("frame: format '" + r.format + "': expected png or jpeg");
    Scene scene = parse(r.doc);
    // This client's older frame is stale: cancel it, and wait for the render lock.
    auto token = std::make_shared<CancelToken>();
    {
        std::lock_guard<std::mutex> lock(clients_mutex_);
        std::shared_ptr<CancelToken>& slot = in_flight_[r.client];
        if (slot) slot->cancel("a newer frame of this view came");
        slot = token;
        // Bounded: pages that come and go leave finished entries behind.
        if (in_flight_.size() > 64)
            for (auto it = in_flight_.begin(); it != in_flight_.end();)
                it = it->second->cancelled() && it->first != r.client ? in_flight_.erase(it)
                                                                      : std::next(it);
    }
    std::lock_guard<std::mutex> render_lock(render_mutex_);
    token->check();
    const auto start = std::chrono::steady_clock::now();
    PipelineOptions options;
    options.cancel = token.get();
    if (r.draft) {
        // A quarter of the size, one sample per pixel; pixel sizes as at full size (the same
        // strokes), the text at its full-size share of the height.
        const int w = scene.image.width, h = scene.image.height;
        const int dw = std::max(64, (w + 2) / 4);
        const int dh = std::max(1, int(std::lround(double(h) * dw / w)));
        options.pixel_size_scale = double(w) / dw;
        if (scene.annotations.font_px)
            scene.annotations.font_px = *scene.annotations.font_px * dw / w;
        scene.image.width = dw;
        scene.image.height = dh;
        scene.render.samples = 1;
        // Under the render lock; bounded (other pages' seeds go: their next draft searches
        // every cell).
        if (seeds_.size() > 64) {
            LineSeeds mine = std::move(seeds_[r.client]);
            seeds_.clear();
            seeds_[r.client] = std::move(mine);
        }
        options.seeds = &seeds_[r.client];
    }
    Report report;
    report.set_echo(false);
    const RenderProducts p = render_products(scene, report, options, &shared_);
    const double render_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    Frame f;
    const auto encode_start = std::chrono::steady_clock::now();
    const std::string format = r.format.empty() ? (r.draft ? "jpeg" : "png") : r.format;
    if (format == "jpeg") {
        f.bytes = encode_jpeg(p.film, 85);
        f.mime = "image/jpeg";
    } else {
        f.bytes = encode_png(p.film);
        f.mime = "image/png";
    }
    const double encode_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - encode_start).count();
    const json rj = report.to_json();
    const CameraSpec& c = p.camera.spec();
    f.info = {
        {"camera",
         {{"projection", c.projection == Projection::orthographic ? "orthographic" : "perspective"},
          {"eye", vec_json(c.eye)},
          {"target", vec_json(c.target)},
          {"up", vec_json(c.up)},
          {"fov_deg", c.fov_deg},
          {"height_mm", c.height_mm}}},
        {"mm_per_pixel", 1.0 / p.camera.pixels_per_mm()},
        {"width", p.film.width()},
        {"height", p.film.height()},
        {"draft", r.draft},
        {"render_seconds", render_s},
        {"encode_seconds", encode_s},
        {"server_seconds",
         std::chrono::duration<double>(std::chrono::steady_clock::now() - received).count()},
        {"warnings", rj.value("warnings", json::array())},
        {"slices", rj["settings"].value("slices", json::array())}};
    json stages = json::array();
    for (const json& st : rj["stages"])
        stages.push_back({{"name", st["name"]},
                          {"seconds", st.value("seconds", 0.0)},
                          {"skipped", st.value("skipped", false)},
                          {"reused", st.value("reused", false)}});
    f.info["stages"] = stages;
    return f;
}

std::string ViewSession::scene_text(const json& doc) const {
    parse(doc);  // only a scene that renders is saved
    return "// saved by isoink view from " + context_ + "\n" + doc.dump(2) + "\n";
}

std::string ViewSession::export_image(const json& doc, const std::string& format, int width,
                                      int height) {
    if (format != "png" && format != "svg" && format != "pdf")
        throw InputError("export: format '" + format + "': expected png, svg or pdf");
    if (width < 16 || height < 16 || width > 8192 || height > 8192)
        throw InputError("export: " + std::to_string(width) + "×" + std::to_string(height) +
                         ": expected 16 to 8192 pixels a side");
    Scene scene = parse(doc);
    scene.image.width = width;
    scene.image.height = height;
    std::lock_guard<std::mutex> render_lock(render_mutex_);
    Report report;
    report.set_echo(false);
    PipelineOptions options;
    const bool vector = format != "png";
    options.overlays_on_film = !vector;
    const RenderProducts p = render_products(scene, report, options, &shared_);
    if (!vector) return encode_png(p.film);
    // cairo writes vector pages to files: one in the temporary folder, read back and removed.
    static std::atomic<int> counter{0};
    const fs::path path =
        fs::temp_directory_path() / ("isoink-view-" + std::to_string(getpid()) + "-" +
                                     std::to_string(counter++) + "." + format);
    write_vector_lines(p.lines, scene.lines.style, p.camera, path.string(), &p.film,
                       p.annotations ? &*p.annotations : nullptr);
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::error_code ec;
    fs::remove(path, ec);
    return bytes;
}

}  // namespace isoink
