// `isoink info FILE`: what a volume holds and where it sits in the world.
#include "cli/commands.h"
#include "core/error.h"
#include "dicom/dicom_catalog.h"
#include "dicom/dicom_file.h"
#include "dicom/dicom_rt.h"
#include "scene/json_reader.h"
#include "volume/load_volume.h"
#include "volume/volume_stats.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace isoink {
namespace {

struct InfoArgs {
    std::string file;
    bool json_out = false;
    bool allow_nan = false;
    CommonFlags common;
};

void print_grid(const Volume& v) {
    const Grid& g = v.grid();
    const Box b = g.world_bounds();
    std::printf("dims       %d x %d x %d  (%s)\n", g.dims.x, g.dims.y, g.dims.z,
                sample_type_name(v.type()));
    std::printf("spacing    %g x %g x %g mm\n", g.spacing.x, g.spacing.y, g.spacing.z);
    std::printf("origin     (%g, %g, %g) mm (LPS)\n", g.origin.x, g.origin.y, g.origin.z);
    std::printf("bounds     (%g, %g, %g) .. (%g, %g, %g) mm\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x,
                b.hi.y, b.hi.z);
}

// A volume's grid and range, as `info --json` prints it for every kind of input.
json grid_json(const Volume& v, const VolumeStats& st) {
    const Grid& g = v.grid();
    const Box b = g.world_bounds();
    json j = {{"dims", {g.dims.x, g.dims.y, g.dims.z}},
              {"type", sample_type_name(v.type())},
              {"spacing_mm", {g.spacing.x, g.spacing.y, g.spacing.z}},
              {"origin_mm", {g.origin.x, g.origin.y, g.origin.z}},
              {"direction",
               {{g.direction[0].x, g.direction[0].y, g.direction[0].z},
                {g.direction[1].x, g.direction[1].y, g.direction[1].z},
                {g.direction[2].x, g.direction[2].y, g.direction[2].z}}},
              {"bounds_mm", {{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}}},
              {"min", st.min},
              {"max", st.max},
              {"mean", st.mean}};
    for (const auto& [p, val] : st.percentiles) j["percentiles"][std::to_string(int(p))] = val;
    return j;
}

const char* kind_name(DicomKind k) {
    switch (k) {
        case DicomKind::ct:
            return "CT";
        case DicomKind::rt_dose:
            return "RT Dose";
        case DicomKind::rt_structure_set:
            return "RT Structure Set";
        case DicomKind::rt_plan:
            return "RT Plan";
        case DicomKind::other:
            break;
    }
    return "other";
}

// `info --json` of DICOM: a folder as its catalogue (every RT object and CT series, what each
// references, how the figure would choose its files) and, for a file, what its modality holds.
json dicom_json(const std::string& path) {
    json j = {{"file", path}};
    if (std::filesystem::is_directory(path)) {
        const DicomCatalog c = read_dicom_catalog(path);
        json objects = json::array(), series = json::array();
        for (const DicomObject& o : c.objects)
            objects.push_back({{"kind", kind_name(o.kind)},
                               {"path", o.path},
                               {"modality", o.modality},
                               {"sop_instance_uid", o.sop_instance},
                               {"frame_of_reference_uid", o.frame_of_reference},
                               {"description", o.description},
                               {"references", o.references}});
        for (const CtSeries& s : c.series)
            series.push_back({{"series_instance_uid", s.uid},
                              {"frame_of_reference_uid", s.frame_of_reference},
                              {"description", s.description},
                              {"folder", s.folder},
                              {"slices", s.files.size()}});
        j["objects"] = objects;
        j["ct_series"] = series;
        j["unreadable_files"] = c.unreadable;
        j["duplicates"] = c.duplicates;
        j["warnings"] = c.warnings;
        try {
            const PlanFiles f = choose_plan_files(c);
            j["plan_files"] = {{"dose", f.dose},
                               {"plan", f.plan},
                               {"structures", f.structures},
                               {"ct_series", f.ct ? f.ct->uid : ""},
                               {"choices", f.choices}};
        } catch (const InputError& e) {
            j["plan_files"] = {{"error", e.what()}};
        }
        if (c.objects.empty() && c.series.size() == 1) {
            CtInfo ci;
            const Volume v = read_ct_series(path, &ci);
            j["ct"] = grid_json(v, compute_stats(v));
            j["ct"]["rescale"] = {{"slope", ci.slope}, {"intercept", ci.intercept}};
        }
        return j;
    }
    const std::string modality = DicomFile(path, true).modality();
    j["modality"] = modality;
    if (modality == "RTDOSE") {
        DoseInfo d;
        const Volume v = read_rt_dose(path, &d);
        j["grid"] = grid_json(v, compute_stats(v));
        j["dose"] = {{"units", d.units},
                     {"type", d.type},
                     {"summation", d.summation},
                     {"grid_scaling", d.scaling},
                     {"stored_min", d.raw_min},
                     {"stored_max", d.raw_max},
                     {"transfer_syntax", d.transfer_syntax}};
    } else if (modality == "RTSTRUCT") {
        const StructureSet s = read_structure_set(path);
        json rois = json::array();
        for (const Roi& r : s.rois) {
            std::size_t closed = 0;
            for (const Contour& c : r.contours) closed += c.type == "CLOSED_PLANAR";
            json roi = {{"number", r.number},
                        {"name", r.name},
                        {"interpreted_type", r.interpreted_type},
                        {"closed_planar_contours", closed},
                        {"other_contours", r.contours.size() - closed}};
            if (r.display_color)
                roi["display_color"] = {int(std::lround(255 * r.display_color->r)),
                                        int(std::lround(255 * r.display_color->g)),
                                        int(std::lround(255 * r.display_color->b))};
            rois.push_back(roi);
        }
        j["rois"] = rois;
        j["warnings"] = s.warnings;
    } else if (modality == "RTPLAN") {
        const auto rx = read_prescription_gy(path);
        j["prescription_gy"] = rx ? json(*rx) : json(nullptr);
        if (const auto iso = read_isocentre(path)) j["isocentre_mm"] = {iso->x, iso->y, iso->z};
    } else if (modality != "CT") {
        throw InputError(
            path + ": modality '" + modality +
            "' is not one isoink reads; expected RTDOSE, RTSTRUCT, RTPLAN or a CT folder");
    }
    return j;
}

// DICOM: a folder is a CT series; a file is described by its modality.
void run_dicom_info(const std::string& path) {
    if (std::filesystem::is_directory(path)) {
        CtInfo ci;
        const Volume v = read_ct_series(path, &ci);
        const VolumeStats st = compute_stats(v);
        std::printf("file       %s\nmodality   CT series, %zu slices sorted by position\n",
                    path.c_str(), ci.slices);
        print_grid(v);
        std::printf("rescale    slope %g, intercept %g\nrange      %g .. %g HU\n", ci.slope,
                    ci.intercept, st.min, st.max);
        return;
    }
    const std::string modality = DicomFile(path).modality();
    std::printf("file       %s\nmodality   %s\n", path.c_str(), modality.c_str());
    if (modality == "RTDOSE") {
        DoseInfo d;
        const Volume v = read_rt_dose(path, &d);
        const VolumeStats st = compute_stats(v);
        print_grid(v);
        std::printf("transfer   %s\n", d.transfer_syntax.c_str());
        std::printf("dose       units %s, type %s, summation %s, grid scaling %.10g\n",
                    d.units.c_str(), d.type.c_str(), d.summation.c_str(), d.scaling);
        std::printf("range      %.6g .. %.6g %s (stored %g .. %g × scaling)\n", st.min, st.max,
                    d.units == "GY" ? "Gy" : "(relative)", d.raw_min, d.raw_max);
        std::printf("mean       %.6g\n", st.mean);
    } else if (modality == "RTSTRUCT") {
        const StructureSet s = read_structure_set(path);
        for (const std::string& w : s.warnings)
            std::fprintf(stderr, "isoink: warning: %s\n", w.c_str());
        std::printf("ROIs       %zu\n", s.rois.size());
        for (const Roi& r : s.rois) {
            std::size_t closed = 0, other = 0;
            for (const Contour& c : r.contours) (c.type == "CLOSED_PLANAR" ? closed : other)++;
            const std::string rgb = roi_colour_text(r);
            const std::string colour = rgb.empty() ? "no colour" : "rgb " + rgb;
            std::printf("  %3d  %-24s %-10s %-15s %4zu closed planar contours%s\n", r.number,
                        r.name.c_str(), r.interpreted_type.c_str(), colour.c_str(), closed,
                        r.contours.empty() ? "  (declared without contours)"
                        : other ? ("  (+" + std::to_string(other) + " point/open, skipped)").c_str()
                                : "");
        }
    } else if (modality == "RTPLAN") {
        const auto rx = read_prescription_gy(path);
        if (const auto iso = read_isocentre(path))
            std::printf("isocentre  %g %g %g mm\n", iso->x, iso->y, iso->z);
        if (rx)
            std::printf("prescription %g Gy\n", *rx);
        else
            std::printf("prescription none stated\n");
    } else if (modality == "CT") {
        std::printf("a single CT slice: give its folder to read the series\n");
    } else {
        throw InputError(
            path + ": modality '" + modality +
            "' is not one isoink reads; expected RTDOSE, RTSTRUCT, RTPLAN or a CT folder");
    }
}

void run_info(const InfoArgs& a) {
    const ThreadLimit limit(a.common.threads);
    if (std::filesystem::is_directory(a.file) || is_dicom_file(a.file)) {
        if (a.json_out)
            std::cout << dicom_json(a.file).dump(2) << "\n";
        else
            run_dicom_info(a.file);
        return;
    }
    LoadOptions options;
    if (a.allow_nan) {
        options.nan.replace = true;
        options.nan.replacement = 0.0;
    }
    const Volume v = load_volume(a.file, options);
    const Grid& g = v.grid();
    const VolumeStats st = compute_stats(v);
    const Box b = g.world_bounds();
    if (a.json_out) {
        json j = {{"file", a.file}};
        j.update(grid_json(v, st));
        std::cout << j.dump(2) << "\n";
        return;
    }
    std::printf("file       %s\n", a.file.c_str());
    std::printf("dims       %d x %d x %d  (%s, %.1f MiB)\n", g.dims.x, g.dims.y, g.dims.z,
                sample_type_name(v.type()), double(v.byte_count()) / (1 << 20));
    std::printf("spacing    %g x %g x %g mm\n", g.spacing.x, g.spacing.y, g.spacing.z);
    std::printf("origin     (%g, %g, %g) mm\n", g.origin.x, g.origin.y, g.origin.z);
    for (int a2 = 0; a2 < 3; ++a2)
        std::printf("axis %c     (%+.6f, %+.6f, %+.6f)\n", "ijk"[a2], g.direction[a2].x,
                    g.direction[a2].y, g.direction[a2].z);
    std::printf("bounds     (%g, %g, %g) .. (%g, %g, %g) mm\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x,
                b.hi.y, b.hi.z);
    std::printf("range      %g .. %g   mean %g\n", st.min, st.max, st.mean);
    std::printf("percentile");
    for (const auto& [p, val] : st.percentiles) std::printf("  %g%%: %g", p, val);
    std::printf("\n");
}

}  // namespace

void add_info_command(CLI::App& root) {
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd =
        root.add_subcommand("info", "Describe a volume: grid, placement, type, range, percentiles");
    cmd->add_option("file", args->file,
                    "Volume file (.nrrd .nhdr .nii .nii.gz .mha .mhd), DICOM RT file, or CT folder")
        ->required();
    cmd->add_flag("--json", args->json_out, "Print JSON instead of text");
    cmd->add_flag("--allow-nan", args->allow_nan,
                  "Count NaN/Inf samples as 0 instead of refusing the file");
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_info(*args); });
}

}  // namespace isoink
