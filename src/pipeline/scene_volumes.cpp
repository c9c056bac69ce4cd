#include "pipeline/scene_volumes.h"

#include "core/error.h"
#include "core/memory.h"
#include "core/stage_key.h"
#include "dicom/dicom_file.h"
#include "dicom/dicom_rt.h"
#include "pipeline/frame_plan.h"
#include "render/film.h"
#include "volume/voxel_view.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>

namespace isoink {
namespace {

const VolumeEntry& entry(const Scene& scene, const std::string& name) {
    for (const VolumeEntry& v : scene.volumes)
        if (v.name == name) return v;
    throw InputError(scene.path + ": no volume named '" + name + "' in \"volumes\"");
}

// The caller's samples, shared; checked for NaN as a file's are (replacing them in a copy: the
// caller's array is never written).
Volume provided_volume(const VolumeEntry& e) {
    Volume v = e.provided->share();
    if (v.source.empty()) v.source = "volumes." + e.name + " (an array passed in)";
    NanPolicy refuse = e.load.nan;
    refuse.replace = false;
    try {
        apply_nan_policy(v, refuse);
        return v;
    } catch (const InputError&) {
        if (!e.load.nan.replace) throw;
    }
    Volume copy(v.grid(), v.type(), v.source + ", NaN replaced");
    std::memcpy(copy.data(), v.data(), v.byte_count());
    copy.source = v.source;
    apply_nan_policy(copy, e.load.nan);
    return copy;
}

Volume load_one(const VolumeEntry& e) {
    switch (e.source) {
        case VolumeSource::file:
            return load_volume(e.file, e.load);
        case VolumeSource::phantom:
            return make_phantom(e.phantom, e.phantom_params);
        case VolumeSource::dicom_dose:
            return read_rt_dose(e.file);
        case VolumeSource::dicom_ct:
            return read_ct_series(e.file, nullptr, e.series);
        case VolumeSource::provided:
            return provided_volume(e);
        case VolumeSource::dicom_structure:
        case VolumeSource::difference:
            break;  // load_structures, difference_of
    }
    throw InputError("unknown volume source");
}

// The grid a structure entry's ROI is sampled on (cropped to the ROI by structure_field).
Grid structure_base(const VolumeEntry& e, const std::map<std::string, Volume>& loaded) {
    if (!e.grid.empty()) return loaded.at(e.grid).grid();
    Grid g;
    g.spacing = vec3(e.grid_spacing_mm);
    g.dims = ivec3(1);
    return g;
}

// A − B on A's grid: B trilinear at each of A's samples, 0 outside B's lattice (no dose).
Volume difference_of(const Volume& a, const Volume& b, const std::string& name) {
    Volume out(a.grid(), SampleType::float32, "difference " + name);
    out.source = "difference " + name;
    float* d = out.samples<float>();
    const Grid& ga = a.grid();
    const Grid& gb = b.grid();
    const vec3 last = vec3(gb.dims - 1);
    dispatch_sample_type(a.type(), [&](auto ta) {
        using A = std::remove_const_t<std::remove_pointer_t<decltype(ta)>>;
        dispatch_sample_type(b.type(), [&](auto tb) {
            using B = std::remove_const_t<std::remove_pointer_t<decltype(tb)>>;
            const VoxelView<A> va(a);
            const VoxelView<B> vb(b);
            tbb::parallel_for(0, ga.dims.z, [&](int k) {
                for (int j = 0; j < ga.dims.y; ++j)
                    for (int i = 0; i < ga.dims.x; ++i) {
                        const vec3 q = gb.world_to_index(ga.index_to_world(vec3(i, j, k)));
                        const bool inside = glm::all(glm::greaterThanEqual(q, vec3(-1e-9))) &&
                                            glm::all(glm::lessThanEqual(q, last + 1e-9));
                        const double bv = inside ? vb.value(glm::clamp(q, vec3(0.0), last)) : 0.0;
                        d[(std::size_t(k) * ga.dims.y + j) * ga.dims.x + i] =
                            float(va.value(vec3(i, j, k)) - bv);
                    }
            });
            return 0;
        });
        return 0;
    });
    return out;
}

// Structure entries grouped by file, grid and refinement: each file is read once and its ROIs'
// fields computed in parallel.
void load_structures(const std::vector<const VolumeEntry*>& entries,
                     std::map<std::string, Volume>& out) {
    std::map<std::string, std::vector<const VolumeEntry*>> groups;
    for (const VolumeEntry* e : entries)
        groups[e->file + "\n" + e->grid + "\n" + std::to_string(e->grid_spacing_mm) + "\n" +
               std::to_string(e->supersample) + "\n" + contour_interpolation_name(e->interpolation)]
            .push_back(e);
    for (const auto& [key, group] : groups) {
        const StructureSet set = read_structure_set(group.front()->file);
        std::vector<const Roi*> rois;
        for (const VolumeEntry* e : group) rois.push_back(&set.find(e->roi));
        std::vector<Volume> fields =
            structure_fields(rois, structure_base(*group.front(), out), group.front()->supersample,
                             group.front()->file, group.front()->interpolation);
        for (std::size_t i = 0; i < group.size(); ++i)
            out.emplace(group[i]->name, std::move(fields[i]));
    }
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

json volume_entry_for_path(const std::string& path, const std::string& who) {
    if (std::filesystem::is_directory(path)) return {{"dicom_ct", path}};
    if (!is_dicom_file(path)) return {{"file", path}};
    const std::string modality = DicomFile(path, true).modality();
    if (modality != "RTDOSE")
        throw InputError(path + ": a " + modality + " file; " + who +
                         " takes an RT Dose file, a CT folder or a volume file");
    return {{"dicom_dose", path}};
}

std::set<std::string> needed_volumes(const Scene& scene) {
    std::set<std::string> needed;
    for (const SurfaceEntry& s : scene.surfaces) needed.insert(s.volume);
    for (const SliceEntry& s : scene.slices) needed.insert(s.volume);
    for (const VolumeEntry& v : scene.volumes)
        if (needed.count(v.name) && v.source == VolumeSource::difference) {
            needed.insert(v.minuend);
            needed.insert(v.subtrahend);
        }
    for (const VolumeEntry& v : scene.volumes)
        if (needed.count(v.name) && v.source == VolumeSource::dicom_structure && !v.grid.empty()) {
            const VolumeEntry& g = entry(scene, v.grid);
            if (g.source == VolumeSource::dicom_structure)
                throw InputError(
                    scene.path + ": volumes." + v.name +
                    ".grid names another structure; expected a dose, CT or file volume");
            needed.insert(v.grid);
        }
    return needed;
}

std::map<std::string, Volume> load_scene_volumes(const Scene& scene, nlohmann::json* log) {
    const std::set<std::string> needed = needed_volumes(scene);
    std::map<std::string, Volume> out;
    std::vector<const VolumeEntry*> structures;
    for (const VolumeEntry& e : scene.volumes) {
        if (!needed.count(e.name)) continue;
        if (e.source == VolumeSource::dicom_structure)
            structures.push_back(&e);
        else if (e.source != VolumeSource::difference)
            out.emplace(e.name, load_one(e));
    }
    load_structures(structures, out);
    for (const VolumeEntry& e : scene.volumes)
        if (needed.count(e.name) && e.source == VolumeSource::difference)
            out.emplace(e.name, difference_of(out.at(e.minuend), out.at(e.subtrahend),
                                              e.minuend + " − " + e.subtrahend));
    if (log)
        for (const VolumeEntry& e : scene.volumes) {
            if (!out.count(e.name)) continue;
            const Volume& v = out.at(e.name);
            log->push_back({{"name", e.name},
                            {"source", v.source},
                            {"dims", {v.dims().x, v.dims().y, v.dims().z}},
                            {"type", sample_type_name(v.type())},
                            {"bytes", v.byte_count()}});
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
        case VolumeSource::provided: {
            // The caller's array by address, shape and grid (products live within one call).
            const Volume& v = *e.provided;
            const Grid& g = v.grid();
            StageKey grid;
            for (int a = 0; a < 3; ++a) {
                grid.add(g.spacing[a]).add(g.origin[a]);
                for (int b = 0; b < 3; ++b) grid.add(g.direction[a][b]);
            }
            char id[160];
            std::snprintf(id, sizeof id, "provided %p %dx%dx%d type %d grid %016llx", v.data(),
                          v.dims().x, v.dims().y, v.dims().z, int(v.type()),
                          static_cast<unsigned long long>(grid.value()));
            return std::string(id) + " options=" + std::to_string(options.value());
        }
        case VolumeSource::phantom: {
            std::string id = "phantom " + e.phantom;
            for (const auto& [k, v] : e.phantom_params) id += " " + k + "=" + std::to_string(v);
            return id;
        }
        case VolumeSource::difference:
            return "difference of " + volume_identity(scene, entry(scene, e.minuend)) + " and " +
                   volume_identity(scene, entry(scene, e.subtrahend));
        case VolumeSource::dicom_structure:
            return "structure " + file_identity(e.file) + " roi=" + e.roi +
                   " supersample=" + std::to_string(e.supersample) +
                   " interpolation=" + contour_interpolation_name(e.interpolation) + " on " +
                   (e.grid.empty() ? "spacing " + std::to_string(e.grid_spacing_mm)
                                   : volume_identity(scene, entry(scene, e.grid)));
        default:
            return file_identity(e.file) + " options=" + std::to_string(options.value()) +
                   (e.series.empty() ? "" : " series=" + e.series);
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
        // The RT Plan is read once, and only when an isovalue is given in percent or an isodose
        // level's legend states its percent.
        const bool isodose =
            std::any_of(scene.surfaces.begin(), scene.surfaces.end(), [&](const SurfaceEntry& e) {
                return e.volume == v.name && e.role == SurfaceRole::isodose;
            });
        if (!f.prescription_gy && !v.plan.empty() && (isodose || uses_percent(scene, v.name)))
            f.prescription_gy = read_prescription_gy(v.plan);
        if (isodose && !v.plan.empty() && isodose_sets(scene) > 1)
            f.plan_label = read_plan_label(v.plan);
        out.emplace(s.volume, std::move(f));
    }
    return out;
}

std::string loaded_volumes_key(const Scene& scene) {
    std::string key;
    for (const std::string& name : needed_volumes(scene))
        key += name + ": " + volume_identity(scene, entry(scene, name)) + "\n";
    return key;
}

FigureFacts figure_facts(const Scene& scene, const std::map<std::string, Volume>& volumes,
                         const std::map<std::string, Macrocells>& blocks) {
    FigureFacts out;
    if (!scene.slices.empty() || scene.annotations.any()) {
        // The patient's position and name come from the CT, else the dose.
        for (VolumeSource src : {VolumeSource::dicom_ct, VolumeSource::dicom_dose}) {
            const auto v = std::find_if(scene.volumes.begin(), scene.volumes.end(),
                                        [&](const VolumeEntry& e) { return e.source == src; });
            if (v == scene.volumes.end()) continue;
            const PatientFacts p = read_patient_facts(v->file);
            out.patient_position = p.position;
            if (scene.annotations.patient)
                out.patient = p.name + (p.id.empty() ? "" : " (" + p.id + ")");
            break;
        }
    }
    if (scene.slices.empty()) return out;
    // The default point: the plan's isocentre, else the first target's centre, else the CT's.
    std::optional<vec3> isocentre;
    std::string plan;
    for (const VolumeEntry& v : scene.volumes)
        if (!v.plan.empty()) {
            isocentre = read_isocentre(v.plan);
            plan = v.plan;
            if (isocentre) break;
        }
    std::optional<vec3> target;
    std::string target_name;
    for (const SurfaceEntry& s : scene.surfaces) {
        Box b;
        if (!s.target || !blocks.at(s.volume).surface_bounds(volumes.at(s.volume), s.isovalue, b))
            continue;
        target = b.center();
        target_name = s.label;
        break;
    }
    for (const SliceEntry& s : scene.slices) {
        if (s.through) {
            out.slice_points.push_back(*s.through);
            out.slice_from.push_back("given");
        } else if (isocentre) {
            out.slice_points.push_back(*isocentre);
            out.slice_from.push_back("the isocentre of " + plan);
        } else if (target) {
            out.slice_points.push_back(*target);
            out.slice_from.push_back("the centre of " + target_name);
        } else {
            out.slice_points.push_back(volumes.at(s.volume).grid().world_bounds().center());
            out.slice_from.push_back("the centre of volume " + s.volume);
        }
    }
    return out;
}

void check_film_size(const Scene& scene) {
    check_allocation(film_bytes(scene.image.width, scene.image.height),
                     "image of " + std::to_string(scene.image.width) + "×" +
                         std::to_string(scene.image.height) + " pixels");
}

LoadedVolumes load_volumes(const Scene& scene, Report& report) {
    check_film_size(scene);
    // Only the volumes a surface uses are loaded (and the grids their structures are sampled on).
    LoadedVolumes out;
    report.begin_stage("load");
    json loaded = json::array();
    out.volumes = load_scene_volumes(scene, &loaded);
    out.facts = volume_facts(scene);
    report.end_stage()["volumes"] = loaded;

    report.begin_stage("macrocells");
    for (const SurfaceEntry& s : scene.surfaces)
        if (!out.blocks.count(s.volume))
            out.blocks.emplace(s.volume, Macrocells(out.volumes.at(s.volume)));
    report.end_stage()["block_cells"] = Macrocells::block_cells;
    out.figure = figure_facts(scene, out.volumes, out.blocks);
    return out;
}

}  // namespace isoink
