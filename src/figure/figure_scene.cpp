// The standard figure of a plan as a scene: the export folder's files told apart by their headers
// and chosen by following their references (dicom/dicom_catalog.h), then isodose levels of the
// prescription, the structures in their colours, a CT plane through the isocentre, legend,
// orientation and scale.
#include "figure/figure_scene.h"

#include "core/error.h"
#include "dicom/dicom_catalog.h"
#include "dicom/dicom_file.h"
#include "dicom/dicom_rt.h"
#include "scene/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace isoink {
namespace {

namespace fs = std::filesystem;

// "auto": the plane that faces the view as the scene is rendered — axial from above (oblique,
// superior, inferior), coronal from the front or back, sagittal from the sides — so a written
// scene's plane follows an edited view.
std::string plane_for(const std::string& asked) { return asked == "auto" ? "facing" : asked; }

std::string title_of(const PlanFiles& files, const DicomCatalog& catalog) {
    for (const DicomObject& o : catalog.objects)
        if (o.path == files.plan && !o.description.empty()) return "RT Plan " + o.description;
    return "Plan in " + fs::path(catalog.folder).filename().string();
}

}  // namespace

FigureScene figure_scene(const FigureOptions& a) {
    DicomCatalog catalog = read_dicom_catalog(a.folder);
    if (!a.dose.empty()) {
        // A dose from elsewhere (an RT Dose or a volume file) stands in for the folder's doses;
        // the folder gives the rest. (The catalogue outlives the choice: files.ct points into it.)
        // An RT Dose brings its Frame of Reference and plan reference, checked against the
        // folder's like a dose found in it; a volume file has neither.
        DicomObject d;
        if (is_dicom_file(a.dose)) {
            d = describe_dicom_file(a.dose, &catalog.warnings);
            if (d.kind != DicomKind::rt_dose)
                throw InputError(a.dose + ": --dose: is a " +
                                 (d.modality.empty() ? std::string("DICOM object") : d.modality) +
                                 " file; expected an RT Dose (or a volume file)");
        }
        d.kind = DicomKind::rt_dose;
        d.path = a.dose;
        d.summation = "PLAN";
        std::erase_if(catalog.objects,
                      [](const DicomObject& o) { return o.kind == DicomKind::rt_dose; });
        catalog.objects.push_back(d);
    }
    PlanFiles files = choose_plan_files(catalog);
    if (!a.dose.empty())
        for (std::string& c : files.choices)
            if (c.rfind("RT Dose ", 0) == 0)
                c = "dose " + a.dose + ": given with --dose" +
                    (is_dicom_file(a.dose)
                         ? std::string()
                         : std::string(" (a volume file: no Frame of Reference to check it by)"));
    // Paths relative to the scene file when it is written and they lie inside its folder (so
    // the scene moves with them), else absolute (so a scene moved elsewhere still finds them).
    const fs::path scene_dir =
        a.scene_dir.empty() ? fs::path() : fs::absolute(fs::path(a.scene_dir)).lexically_normal();
    const auto path = [&](const std::string& p) {
        const fs::path abs = fs::absolute(p).lexically_normal();
        if (scene_dir.empty()) return abs.string();
        const fs::path rel = abs.lexically_relative(scene_dir);
        return rel.empty() || *rel.begin() == ".." ? abs.string() : rel.string();
    };
    // Levels are percent of the prescription: without one there is no figure to draw.
    const bool prescribed = a.prescription_gy > 0.0 ||
                            (!files.plan.empty() && read_prescription_gy(files.plan).has_value());
    if (!prescribed && a.require_prescription) {
        if (files.plan.empty())
            throw InputError(a.folder +
                             ": no RT Plan gives the prescription that the isodose "
                             "levels are percent of; give it with --prescription-gy GY");
        if (!read_prescription_gy(files.plan))
            throw InputError(files.plan +
                             ": the RT Plan states no prescription (no Target "
                             "Prescription Dose or Delivery Maximum Dose); give it with "
                             "--prescription-gy GY");
    }
    json dose;
    // By its header, not its name: clinics' exports often have no extension.
    const bool dicom_dose = a.dose.empty() || is_dicom_file(a.dose);
    dose[dicom_dose ? "dicom_dose" : "file"] = path(files.dose);
    if (a.prescription_gy > 0.0)
        dose["prescription_gy"] = a.prescription_gy;
    else if (!files.plan.empty() && prescribed)
        dose["plan"] = path(files.plan);
    FigureScene out;
    json& doc = out.doc;
    doc["volumes"]["dose"] = dose;
    doc["isodoses"] = {{"volume", "dose"}};
    if (!prescribed) {
        // No percentages: one level in Gy names the dose (`isoink dvh` reads it in Gy).
        doc["isodoses"]["levels"] = json::array({{{"gy", 1.0}}});
        out.choices = files.choices;
        out.warnings = catalog.warnings;
        out.warnings.push_back("no prescription: doses in Gy only");
        if (!files.structures.empty())
            doc["structures"] = {{"file", path(files.structures)}, {"external", false}};
        return out;
    }
    std::vector<double> percents = a.levels;
    if (percents.empty()) percents = default_isodose_levels();
    if (a.stroke_level > 0.0) {
        // The stroked level (added when the list lacks it), transparent over the opaque targets;
        // the others by their outlines, so they frame it without burying it. Strokes sized for
        // the image: the same pattern per pixel at 800 px and at 2400 px.
        if (std::none_of(percents.begin(), percents.end(),
                         [&](double p) { return std::abs(p - a.stroke_level) < 1e-9; }))
            percents.push_back(a.stroke_level);
        std::sort(percents.begin(), percents.end(), std::greater<>());
        // A sheet's panels: about a row of the page each, in √n rows.
        const double rows =
            a.views.empty() ? 1.0 : std::max(1.0, std::round(std::sqrt(double(a.views.size()))));
        const double px = a.height / rows / 900.0;
        json levels = json::array();
        for (double p : percents) {
            if (std::abs(p - a.stroke_level) >= 1e-9) {
                levels.push_back({{"percent", p}, {"draw", "outline"}});
                continue;
            }
            const vec3 c = isodose_color(p);
            levels.push_back({{"percent", p},
                              {"opacity", 0.3},
                              {"texture",
                               {{"type", "strokes"},
                                {"spacing_px", 14.0 * px},
                                {"length_px", 40.0 * px},
                                {"width_px", 2.5 * px},
                                {"color", {0.15 * c.r, 0.15 * c.g, 0.15 * c.b}}}}});
        }
        doc["isodoses"]["levels"] = levels;
    } else if (!a.levels.empty()) {
        doc["isodoses"]["levels"] = a.levels;
    }
    if (!files.structures.empty())
        doc["structures"] = {{"file", path(files.structures)},
                             {"external", false},
                             {"organ_opacity", a.stroke_level > 0.0 ? 0.15 : 0.35}};
    const std::string plane = plane_for(a.plane);
    std::string caption = "isodoses in % of the prescription";
    if (a.stroke_level > 0.0) {
        char text[96];
        std::snprintf(text, sizeof text,
                      " · strokes on %g %% along its first principal curvature direction",
                      a.stroke_level);
        caption += text;
    }
    if (files.ct && plane != "none") {
        doc["volumes"]["ct"] = {{"dicom_ct", path(files.ct->folder)}, {"series", files.ct->uid}};
        doc["slices"] = json::array({{{"volume", "ct"},
                                      {"orientation", plane},
                                      {"window", "soft_tissue"},
                                      {"opacity", 0.85},
                                      {"clip_margin_mm", 15.0}}});
        caption += " · {slice} CT through the isocentre, W400/L40";
    }
    doc["camera"] = {{"view", a.view}, {"projection", "orthographic"}, {"fit", "content"}};
    if (!a.views.empty()) doc["sheet"] = {{"views", a.views}};
    doc["image"] = {{"width", a.width}, {"height", a.height}, {"samples", a.samples}};
    const std::string ext = fs::path(a.output).extension().string();
    if (ext == ".svg" || ext == ".pdf") doc["image"]["vector_raster"] = true;  // the figure whole
    doc["annotations"] = {{"legend", true},
                          {"orientation", true},
                          {"scale_bar", true},
                          {"title", title_of(files, catalog)},
                          {"caption", caption}};
    if (!a.output.empty()) doc["output"] = path(a.output);
    out.choices = files.choices;
    out.warnings = catalog.warnings;
    return out;
}

FigureScene dvh_scene(FigureOptions o, const std::vector<std::string>& rois, double spacing_mm) {
    o.require_prescription = false;
    FigureScene f = figure_scene(o);
    json& doc = f.doc;
    if (!doc.contains("structures"))
        throw InputError(o.folder + ": no RT Structure Set in the folder: no ROI to histogram");
    doc["structures"]["external"] = true;
    doc["structures"].erase("organ_opacity");
    // The plan's name, as the figure's title has it ("RT Plan X").
    const std::string title = doc.contains("annotations")
                                  ? doc["annotations"].value("title", std::string())
                                  : std::string();
    if (title.rfind("RT Plan ", 0) == 0) doc["isodoses"]["label"] = title.substr(8);
    strip_for_dvh(doc, rois, spacing_mm);
    return f;
}

void strip_for_dvh(json& doc, const std::vector<std::string>& rois, double spacing_mm) {
    for (const char* key : {"slices", "lines", "sheet", "animation"}) doc.erase(key);
    if (doc.contains("volumes") && doc["volumes"].is_object()) doc["volumes"].erase("ct");
    if (doc.contains("structures") && doc["structures"].is_object()) {
        if (!rois.empty()) doc["structures"]["rois"] = rois;
        if (spacing_mm > 0.0) doc["structures"]["spacing_mm"] = spacing_mm;
    }
}

}  // namespace isoink
