// The standard figure of a plan from its export folder, as an ordinary scene (`isoink figure`,
// and the Python module's isoink.figure).
#pragma once

#include "scene/json_reader.h"

#include <string>
#include <vector>

namespace isoink {

struct FigureOptions {
    std::string folder;  // the export folder (searched recursively)
    std::string view = "oblique", plane = "auto";
    std::string dose;              // a dose from elsewhere (RT Dose or volume file), or ""
    std::string output;            // the scene's output ("" = none); .svg/.pdf embed the raster
    std::string scene_dir;         // paths relative to this folder, "" = absolute
    double prescription_gy = 0.0;  // > 0: given (else the RT Plan's)
    std::vector<double> levels;    // isodose levels in %, empty = the default set
    // The level drawn as the paper draws it: a transparent shell with principal-direction
    // strokes (sized in pixels for the image), the other levels by their outlines. 0: every
    // level a plain transparent shell.
    double stroke_level = 100.0;
    // More than none: a sheet of these views on one page (the scene's "sheet"); width and
    // height are the page's, the strokes sized for its panels.
    std::vector<std::string> views;
    int width = 1200, height = 900, samples = 4;
    // false: a plan without a prescription is drawn in Gy (one level, the dose's name only; for
    // `isoink dvh`, whose numbers stand without percentages).
    bool require_prescription = true;
};

struct FigureScene {
    json doc;
    std::vector<std::string> choices;   // how each file was chosen, one line each
    std::vector<std::string> warnings;  // text the headers' reading had to guess
};

// Throws InputError naming the folder or file when no figure can be made (no dose, no
// prescription).
FigureScene figure_scene(const FigureOptions& options);

// The scene `isoink dvh` reads from a plan folder: the figure's, without a prescription if the
// plan states none, with the body outline and without the CT; `rois` (names or globs, empty:
// all) and `spacing_mm` (> 0) choose the ROIs and their fields' spacing. Throws InputError when
// the folder holds no structure set.
FigureScene dvh_scene(FigureOptions options, const std::vector<std::string>& rois = {},
                      double spacing_mm = 0.0);
// What `isoink dvh` leaves out of any scene: slices, the CT, lines, sheets and animation (nothing
// is drawn), and the ROIs and spacing as above.
void strip_for_dvh(json& doc, const std::vector<std::string>& rois, double spacing_mm);

}  // namespace isoink
