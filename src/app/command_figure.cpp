// `isoink figure DIR`: the standard figure of a plan from its export folder. The folder's files
// are told apart by their headers and chosen by following their references
// (volume/dicom_catalog.h); the figure is an ordinary scene — isodose levels of the
// prescription, the structures in their colours, a CT plane through the isocentre, legend,
// orientation and scale — which `--write-scene` saves for `isoink render`.
#include "app/commands.h"
#include "app/scene.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "volume/dicom_catalog.h"
#include "volume/dicom_file.h"
#include "volume/dicom_rt.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace isoink {
namespace {

namespace fs = std::filesystem;

struct FigureArgs {
    std::string folder, output = "figure.png", view = "oblique", plane = "auto", write_scene,
                        report, dose;
    double prescription_gy = 0.0;
    std::vector<double> levels;
    int width = 1200, height = 900, samples = 4, threads = 0;
    bool quiet = false;
};

// The plane that faces the view: axial from above (oblique, superior, inferior), coronal from
// the front or back, sagittal from the sides.
std::string plane_for(const std::string& view, const std::string& asked) {
    if (asked != "auto") return asked;
    if (view == "anterior" || view == "posterior") return "coronal";
    if (view == "left" || view == "right") return "sagittal";
    return "axial";
}

std::string title_of(const PlanFiles& files, const DicomCatalog& catalog) {
    for (const DicomObject& o : catalog.objects)
        if (o.path == files.plan && !o.description.empty()) return "RT Plan " + o.description;
    return "Plan in " + fs::path(catalog.folder).filename().string();
}

void run_figure(const FigureArgs& a) {
    DicomCatalog catalog = read_dicom_catalog(a.folder);
    if (!a.dose.empty()) {
        // A dose from elsewhere (an RT Dose or a volume file) stands in for the folder's doses;
        // the folder gives the rest. (The catalogue outlives the choice: files.ct points into it.)
        DicomObject d;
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
            if (c.rfind("RT Dose ", 0) == 0) c = "dose " + a.dose + ": given with --dose";
    // Paths relative to the scene file when it is written, else absolute.
    const fs::path scene_dir =
        a.write_scene.empty() ? fs::path() : fs::absolute(a.write_scene).parent_path();
    const auto path = [&](const std::string& p) {
        const fs::path abs = fs::absolute(p).lexically_normal();
        return scene_dir.empty() ? abs.string() : abs.lexically_relative(scene_dir).string();
    };
    // Levels are percent of the prescription: without one there is no figure to draw.
    if (!(a.prescription_gy > 0.0)) {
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
    else if (!files.plan.empty())
        dose["plan"] = path(files.plan);
    json doc;
    doc["volumes"]["dose"] = dose;
    json levels = json::array();
    for (double l : a.levels) levels.push_back(l);
    doc["isodoses"] = {{"volume", "dose"}};
    if (!levels.empty()) doc["isodoses"]["levels"] = levels;
    if (!files.structures.empty())
        doc["structures"] = {{"file", path(files.structures)}, {"external", false}};
    const std::string plane = plane_for(a.view, a.plane);
    std::string caption = "isodoses in % of the prescription";
    if (files.ct && plane != "none") {
        doc["volumes"]["ct"] = {{"dicom_ct", path(files.ct->folder)}, {"series", files.ct->uid}};
        doc["slices"] = json::array({{{"volume", "ct"},
                                      {"orientation", plane},
                                      {"window", "soft_tissue"},
                                      {"opacity", 0.85}}});
        caption += " · " + plane + " CT through the isocentre, W400/L40";
    }
    doc["camera"] = {{"view", a.view}, {"projection", "orthographic"}};
    doc["image"] = {{"width", a.width}, {"height", a.height}, {"samples", a.samples}};
    const std::string ext = fs::path(a.output).extension().string();
    if (ext == ".svg" || ext == ".pdf") doc["image"]["vector_raster"] = true;  // the figure whole
    doc["annotations"] = {{"legend", true},
                          {"orientation", true},
                          {"scale_bar", true},
                          {"title", title_of(files, catalog)},
                          {"caption", caption}};
    doc["output"] = path(a.output);
    if (!a.write_scene.empty()) {
        AtomicOutput out(a.write_scene);
        std::ofstream f(out.temp_path());
        // How the files were chosen, as comments (scenes allow them).
        f << "// isoink figure " << a.folder << "\n";
        for (const std::string& c : files.choices) f << "// " << c << "\n";
        f << doc.dump(2) << "\n";
        f.close();
        if (!f) throw InputError(a.write_scene + ": cannot write the scene");
        out.commit();
    }
    if (!a.quiet)
        for (const std::string& c : files.choices) std::fprintf(stderr, "isoink: %s\n", c.c_str());
    RenderRequest request;
    request.output = fs::absolute(a.output).string();
    request.report = a.report;
    request.threads = a.threads;
    request.quiet = a.quiet;
    request.extra["figure"] = {{"folder", a.folder}, {"choices", files.choices}};
    render_document(doc, "figure " + a.folder, scene_dir.string(), request);
}

}  // namespace

void add_figure_command(CLI::App& root) {
    auto args = std::make_shared<FigureArgs>();
    CLI::App* cmd =
        root.add_subcommand("figure",
                            "The standard figure of a plan from its export folder (RT Dose, Plan, "
                            "Structure Set, CT)");
    cmd->add_option("folder", args->folder, "The plan's export folder (searched recursively)")
        ->required();
    cmd->add_option("-o,--output", args->output,
                    "Output: .png, .exr, .tif, or .svg/.pdf (vector text over the image)");
    cmd->add_option("--view", args->view,
                    "anterior, posterior, left, right, superior, inferior or oblique")
        ->check(CLI::IsMember(
            {"anterior", "posterior", "left", "right", "superior", "inferior", "oblique"}));
    cmd->add_option("--plane", args->plane,
                    "CT plane: auto (the one facing the view), axial, coronal, sagittal, none")
        ->check(CLI::IsMember({"auto", "axial", "coronal", "sagittal", "none"}));
    cmd->add_option("--levels", args->levels, "Isodose levels in % (default 107,100,95,90,80,50)")
        ->delimiter(',');
    cmd->add_option("--prescription-gy", args->prescription_gy,
                    "The prescription, when the folder's RT Plan states none (or there is none)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--dose", args->dose,
                    "The dose to draw, when the folder holds none or several");
    cmd->add_option("--width", args->width, "Pixels")->check(CLI::Range(16, 32768));
    cmd->add_option("--height", args->height, "Pixels")->check(CLI::Range(16, 32768));
    cmd->add_option("--samples", args->samples, "Rays per pixel")->check(CLI::Range(1, 4096));
    cmd->add_option("--write-scene", args->write_scene,
                    "Also write the scene used, to edit and render again with isoink render");
    cmd->add_option("--report", args->report, "Write a JSON report (with the files chosen)");
    cmd->add_option("--threads", args->threads, "Worker threads")->check(CLI::Range(1, 1024));
    cmd->add_flag("-q,--quiet", args->quiet, "No progress, no list of the files chosen");
    cmd->callback([args] { run_figure(*args); });
}

}  // namespace isoink
