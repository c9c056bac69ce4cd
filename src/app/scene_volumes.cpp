#include "app/scene_volumes.h"

#include "app/frame_plan.h"
#include "core/error.h"
#include "core/stage_key.h"
#include "volume/dicom_rt.h"

#include <filesystem>
#include <set>

namespace isoink {
namespace {

const VolumeEntry& entry(const Scene& scene, const std::string& name) {
    for (const VolumeEntry& v : scene.volumes)
        if (v.name == name) return v;
    throw InputError(scene.path + ": no volume named '" + name + "' in \"volumes\"");
}

Volume load_one(const VolumeEntry& e, const std::map<std::string, Volume>& loaded) {
    switch (e.source) {
        case VolumeSource::file:
            return load_volume(e.file, e.load);
        case VolumeSource::phantom:
            return make_phantom(e.phantom, e.phantom_params);
        case VolumeSource::dicom_dose:
            return read_rt_dose(e.file);
        case VolumeSource::dicom_ct:
            return read_ct_series(e.file);
        case VolumeSource::dicom_structure: {
            const StructureSet s = read_structure_set(e.file);
            return structure_field(s.find(e.roi), loaded.at(e.grid).grid(), e.supersample, e.file);
        }
    }
    throw InputError("unknown volume source");
}

// A file's (or folder's) path, size and modification time: a changed file is another volume.
std::string file_identity(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const bool folder = fs::is_directory(path, ec);
    const std::uintmax_t size = folder ? 0 : fs::file_size(path, ec);
    const auto mtime = fs::last_write_time(path, ec);
    return path + " size=" + std::to_string(ec ? 0 : size) +
           " mtime=" + std::to_string(ec ? 0 : mtime.time_since_epoch().count());
}

}  // namespace

std::map<std::string, Volume> load_scene_volumes(const Scene& scene, nlohmann::json* log) {
    std::set<std::string> needed;
    for (const SurfaceEntry& s : scene.surfaces) needed.insert(s.volume);
    for (const VolumeEntry& v : scene.volumes)
        if (needed.count(v.name) && v.source == VolumeSource::dicom_structure) {
            const VolumeEntry& g = entry(scene, v.grid);
            if (g.source == VolumeSource::dicom_structure)
                throw InputError(
                    scene.path + ": volumes." + v.name +
                    ".grid names another structure; expected a dose, CT or file volume");
            needed.insert(v.grid);
        }
    std::map<std::string, Volume> out;
    for (int pass = 0; pass < 2; ++pass)
        for (const VolumeEntry& e : scene.volumes) {
            if (!needed.count(e.name) || (e.source == VolumeSource::dicom_structure) != (pass == 1))
                continue;
            Volume v = load_one(e, out);
            if (log)
                log->push_back({{"name", e.name},
                                {"source", v.source},
                                {"dims", {v.dims().x, v.dims().y, v.dims().z}},
                                {"type", sample_type_name(v.type())},
                                {"bytes", v.byte_count()}});
            out.emplace(e.name, std::move(v));
        }
    return out;
}

namespace {

std::string volume_identity(const Scene& scene, const VolumeEntry& e) {
    StageKey options;
    options.add(e.load.nan.replace).add(e.load.nan.replacement);
    if (e.load.raw) {
        const RawLayout& r = *e.load.raw;
        options.add(std::uint64_t(r.type)).add(r.big_endian).add(std::uint64_t(r.header_bytes));
        for (int a = 0; a < 3; ++a)
            options.add(std::uint64_t(r.dims[a])).add(r.spacing[a]).add(r.origin[a]);
    }
    switch (e.source) {
        case VolumeSource::phantom: {
            std::string id = "phantom " + e.phantom;
            for (const auto& [k, v] : e.phantom_params) id += " " + k + "=" + std::to_string(v);
            return id;
        }
        case VolumeSource::dicom_structure:
            return "structure " + file_identity(e.file) + " roi=" + e.roi +
                   " supersample=" + std::to_string(e.supersample) + " on " +
                   volume_identity(scene, entry(scene, e.grid));
        default:
            return file_identity(e.file) + " options=" + std::to_string(options.value());
    }
}

}  // namespace

std::map<std::string, VolumeFacts> volume_facts(const Scene& scene) {
    std::map<std::string, VolumeFacts> out;
    for (const SurfaceEntry& s : scene.surfaces) {
        if (out.count(s.volume)) continue;
        const VolumeEntry& v = entry(scene, s.volume);
        VolumeFacts f;
        f.identity = volume_identity(scene, v);
        f.prescription_gy = v.prescription_gy;
        // The RT Plan is read once, and only when an isovalue is given in percent.
        if (!f.prescription_gy && !v.plan.empty() && uses_percent(scene, v.name))
            f.prescription_gy = read_prescription_gy(v.plan);
        out.emplace(s.volume, std::move(f));
    }
    return out;
}

}  // namespace isoink
