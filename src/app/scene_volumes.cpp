#include "app/scene_volumes.h"

#include "core/error.h"
#include "volume/dicom_rt.h"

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

void resolve_isovalues(Scene& scene) {
    for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
        SurfaceEntry& s = scene.surfaces[i];
        if (!s.isovalue_percent) continue;
        const VolumeEntry& v = entry(scene, s.volume);
        std::optional<double> rx = v.prescription_gy;
        if (!rx && !v.plan.empty()) rx = read_prescription_gy(v.plan);
        if (!rx)
            throw InputError(scene.path + ": surfaces[" + std::to_string(i) +
                             "].isovalue_percent: volume '" + v.name +
                             "' states no prescription; give \"prescription_gy\" or an RT \"plan\" "
                             "that has one");
        s.isovalue = *s.isovalue_percent / 100.0 * *rx;
    }
}

}  // namespace isoink
