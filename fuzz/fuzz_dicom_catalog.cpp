// A plan's export folder as `isoink figure` reads it: the input is up to eight files (joined by
// fuzz::file_separator), written into a folder; the catalogue reads every header, the plan's
// files are chosen by following the references (RT Dose → RT Plan → RT Structure Set → CT
// series), the figure's scene is built from them and its volumes loaded — the dose, the CT
// series and each ROI sampled on the dose's grid, as `isoink figure` does before it renders.
// Mutated headers give references that loop, point at nothing or at the wrong kind, missing and
// duplicated UIDs, several doses or series: each is a choice or an InputError naming the file.
#include "core/error.h"
#include "dicom/dicom_catalog.h"
#include "figure/figure_scene.h"
#include "fuzz_input.h"
#include "io/report.h"
#include "pipeline/scene_volumes.h"
#include "scene/scene.h"

#include <cstdint>
#include <cstdlib>

using namespace isoink;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::limit_memory();
    const std::string folder = fuzz::write_folder(data, size, "_plan", 8);
    try {
        const DicomCatalog catalog = read_dicom_catalog(folder);
        (void)choose_plan_files(catalog);
        FigureOptions o;
        o.folder = folder;
        o.width = 64;
        o.height = 48;
        o.samples = 1;
        const FigureScene f = figure_scene(o);
        const Scene scene = parse_scene(f.doc, "figure " + folder, "");
        Report report;
        (void)load_volumes(scene, report);
    } catch (const InputError&) {
    }
    return 0;
}
