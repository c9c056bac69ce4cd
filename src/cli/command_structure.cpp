// `isoink structure RS.dcm`: an RT Structure Set's ROIs listed (--list: colours, types, planes,
// volumes), or one ROI's signed-distance field (mm, positive inside) written as NRRD or NIfTI
// in the patient frame, reconstructed as figures draw it (contours/contour_field.h), so other
// tools can use the same surface.
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "dicom/dicom_rt.h"
#include "volume/load_volume.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

namespace isoink {
namespace {

struct StructureArgs {
    std::string file, roi, output, interpolation = "cubic";
    double spacing_mm = 1.0;
    int supersample = 1;
    bool list = false;
    CommonFlags common;
};

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

// The ROI of that name, else the only one of that name in any case (StructureSet::find's
// message, listing the names, when neither).
const Roi& find_roi(const StructureSet& s, const std::string& name) {
    const Roi* any_case = nullptr;
    int count = 0;
    for (const Roi& r : s.rois) {
        if (r.name == name) return r;
        if (lower(r.name) == lower(name)) any_case = &r, ++count;
    }
    if (count == 1) return *any_case;
    return s.find(name);
}

void list_rois(const StructureSet& s) {
    std::printf("%s: %zu ROIs\n", s.path.c_str(), s.rois.size());
    std::printf("  %3s  %-24s %-10s %-13s %6s %8s %7s %12s\n", "no", "name", "type", "colour",
                "planes", "contours", "on px", "volume cm³");
    std::size_t traced = 0;
    for (const Roi& r : s.rois) {
        const RoiExtent e = roi_extent(r);
        traced += e.pixel_traced;
        const std::string rgb = roi_colour_text(r);
        char volume[32] = "-";
        if (e.planes > 1) std::snprintf(volume, sizeof volume, "%.2f", e.volume_mm3 / 1000.0);
        std::printf("  %3d  %-24s %-10s %-13s %6zu %8zu %7zu %12s%s\n", r.number, r.name.c_str(),
                    r.interpreted_type.empty() ? "-" : r.interpreted_type.c_str(),
                    rgb.empty() ? "-" : rgb.c_str(), e.planes, r.closed_planar_count(),
                    e.pixel_traced, volume,
                    r.contours.empty() ? "  (declared without contours)"
                    : e.planes == 1    ? "  (one plane)"
                                       : "");
    }
    if (traced > 0)
        std::printf(
            "on px: contours traced on pixel edges; fields and figures run through the "
            "middles of their steps (docs/structures.md)\n");
}

void run_structure(const StructureArgs& a) {
    const ThreadLimit limit(a.common.threads);
    if (!a.list && a.output.empty())
        throw UsageError("structure: give --list, or --roi NAME -o FIELD.nrrd|.nii|.nii.gz");
    ContourInterpolation method;
    if (!parse_contour_interpolation(a.interpolation, method))
        throw UsageError("structure: --interpolation " + a.interpolation +
                         ": expected cubic or linear");
    if (!a.output.empty()) {
        if (a.roi.empty()) throw UsageError("structure: -o needs --roi NAME");
        prepare_output(a.output, "field", {".nrrd", ".nii", ".nii.gz"});
    }
    const StructureSet s = read_structure_set(a.file);
    if (!a.common.quiet)
        for (const std::string& w : s.warnings)
            std::fprintf(stderr, "isoink: warning: %s\n", w.c_str());
    if (a.list) list_rois(s);
    if (a.output.empty()) return;
    const Roi& roi = find_roi(s, a.roi);
    Grid base;
    base.spacing = vec3(a.spacing_mm);
    const Volume field = structure_field(roi, base, a.supersample, a.file, method);
    if (file_extension(a.output) == ".nrrd")
        write_nrrd(field, a.output);
    else
        write_nifti(field, a.output);
    if (!a.common.quiet) {
        const Grid& g = field.grid();
        std::fprintf(stderr,
                     "structure: %s: %d × %d × %d samples of %g mm from (%.2f, %.2f, %.2f) mm "
                     "(LPS), %s between the planes\n",
                     roi.name.c_str(), g.dims.x, g.dims.y, g.dims.z, g.spacing.x, g.origin.x,
                     g.origin.y, g.origin.z, contour_interpolation_name(method));
    }
    std::printf("%s\n", a.output.c_str());
}

}  // namespace

void add_structure_command(CLI::App& root) {
    auto args = std::make_shared<StructureArgs>();
    CLI::App* cmd = root.add_subcommand(
        "structure", "List an RT Structure Set's ROIs, or write one ROI's signed-distance field");
    cmd->add_option("file", args->file, "RT Structure Set (.dcm)")->required();
    cmd->add_flag("--list", args->list, "List the ROIs: colours, types, planes, volumes");
    cmd->add_option("--roi", args->roi, "The ROI whose field -o writes (its name, any case)");
    cmd->add_option("-o,--output", args->output,
                    "The field: .nrrd, .nii or .nii.gz (mm, positive inside, patient frame)");
    cmd->add_option("--spacing-mm", args->spacing_mm, "Sample spacing of the field (default 1)")
        ->check(CLI::Range(0.05, 100.0));
    cmd->add_option("--supersample", args->supersample, "Refine the spacing per axis (1-8)")
        ->check(CLI::Range(1, 8));
    cmd->add_option("--interpolation", args->interpolation,
                    "Between the contour planes: cubic (default) or linear (the earlier one)");
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_structure(*args); });
}

}  // namespace isoink
