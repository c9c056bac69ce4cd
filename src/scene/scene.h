// A scene file (JSON, shaped as in DESIGN.md and documented key by key in docs/scene.md) turned
// into settings structs. Paths are resolved relative to the scene file.
#pragma once

#include "contours/contour_field.h"
#include "core/camera.h"
#include "io/annotations.h"
#include "io/line_drawing.h"
#include "lines/hysteresis.h"
#include "lines/line_family_options.h"
#include "lines/line_field.h"
#include "render/render.h"
#include "render/shading.h"
#include "scene/json_reader.h"
#include "strokes/slabs.h"
#include "strokes/texture.h"
#include "volume/kernels.h"
#include "volume/load_volume.h"
#include "volume/phantoms.h"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace isoink {

// `provided`: samples the caller passed in (the Python module's numpy arrays), never a file.
enum class VolumeSource {
    file,
    phantom,
    dicom_dose,
    dicom_ct,
    dicom_structure,
    difference,
    provided
};

struct VolumeEntry {
    std::string name;
    VolumeSource source = VolumeSource::file;
    std::string file;     // resolved path: volume file, RT Dose, CT folder, RT Structure Set
    std::string phantom;  // phantom name
    PhantomParams phantom_params;
    LoadOptions load;
    std::string roi;               // dicom_structure: the ROI by name
    std::string grid;              // dicom_structure: the volume whose grid it is sampled on, or
    double grid_spacing_mm = 0.0;  // > 0: an axis-aligned grid of this spacing instead
    int supersample = 1;           // dicom_structure: grid refinement per axis
    // dicom_structure: the reconstruction between and beyond the contour planes.
    ContourInterpolation interpolation = ContourInterpolation::cubic;
    std::optional<double> prescription_gy;   // for isovalue_percent: given, or read from `plan`
    std::string plan;                        // resolved path of an RT Plan
    std::string series;                      // dicom_ct: the Series Instance UID, when several
    std::string minuend, subtrahend;         // difference: A − B, B resampled onto A's grid
    std::shared_ptr<const Volume> provided;  // provided: the caller's samples
};

// A surface's texture as the scene gives it: a type from the texture table and the parameters
// of every type (strokes/texture_table.h; docs/scene.md's table is generated from it).
struct TextureEntry {
    TextureType type = TextureType::none;
    TextureParams params;
};

// What a surface stands for in a figure: its legend entry and its outline.
enum class SurfaceRole { plain, isodose, structure };

struct SurfaceEntry {
    std::string volume;
    SurfaceRole role = SurfaceRole::plain;
    // An isodose level's set (the `isodoses` entry it came from, counted from 0) and that set's
    // label, which names its plan in the legend when a scene has several.
    int isodose_set = -1;
    std::string set_label;
    std::string label;     // the legend's text (a structure: the ROI's name); "" = not listed
    bool outline = false;  // its contours are drawn (a structure's outline, an isodose drawn so)
    std::optional<vec3> outline_color;    // default 0.45 × color
    std::vector<double> outline_dash_px;  // empty: solid
    bool target = false;                  // a structure that is a target (PTV, CTV, GTV, ITV)
    double isovalue = 0.0;
    std::optional<double> isovalue_percent;  // of the volume's prescription, resolved at load
    vec3 color{0.8};
    double opacity = 1.0;
    bool first_crossing_only = false;
    TextureEntry texture;
};

struct CameraEntry {
    std::string view;  // a named view (anterior, …) that set the orbit's angles and up, or ""
    Projection projection = Projection::perspective;
    bool orbit = true;
    double azimuth_deg = 30.0, elevation_deg = 20.0;
    std::optional<double> distance_mm;  // default: fits the volumes' bounding sphere
    std::optional<vec3> center;         // default: the centre of the volumes' bounds
    vec3 eye{0.0}, target{0.0}, up{0.0, 0.0, 1.0};
    double fov_deg = 30.0;
    std::optional<double> height_mm;  // orthographic; default fits the bounding sphere
    // "fit": "content": an orthographic orbit camera frames what is drawn (the surfaces' boxes,
    // the clipped slice planes) beside the annotations (pipeline/figure_framing.h).
    bool fit_content = false;
};

// How lines are found: brute force over every candidate cell, or traced from seeds (previous
// frame's cells and probes). `automatic`: brute force for a still and an animation's first frame,
// seeded after it.
enum class LineSeeding { automatic, brute_force, seeded };

// Line drawings extracted from the volume: which surfaces, which families, visibility, style.
struct LinesEntry {
    bool enabled = false;
    std::vector<int> surfaces;  // indices into the scene's surfaces; default: all
    // Each family's keys (contours, suggestive, planes, terminator), read by its table row
    // (lines/line_families.h).
    LineFamilyOptions families;
    // The reconstruction n̂ and s are read from (lines/line_field.h).
    LineReconstruction reconstruction;
    Hysteresis hysteresis{{0.0, 0.3}, {0.1, 0.3}, 10.0, true};
    bool coherence = false;  // measure coherence against the camera turned by 1° (a stage)
    LineSeeding seeding = LineSeeding::automatic;
    std::optional<int> probes;  // default: the volume's largest dimension n
    bool recall = false;        // also run brute force and report recall per frame
    int visibility_stride = 1;
    double depth_offset_mm = -1.0;  // < 0: one voxel diagonal of the surface's volume
    LineStyle style;
};

// A linear animation of the orbit camera and the isovalues over `frames` frames (0: a still).
using Range = std::optional<std::pair<double, double>>;
struct AnimationEntry {
    int frames = 0;
    Range azimuth_deg, elevation_deg, distance_mm;
    std::vector<Range> isovalue, isovalue_percent;  // per surface (empty: not animated)
    // "strokes": "carry" (true) moves each frame's stroke centres onto the next frame's surface;
    // "reseed" (false) places them afresh, as a still at that frame would.
    bool carry_strokes = true;
};

struct ImageEntry {
    int width = 800, height = 800;
    bool vector_raster = false;  // .svg/.pdf: the raycast image beneath the vector lines
};

// A CT slice plane through a point, windowed to greys (DESIGN.md "Figures").
// `facing`: whichever of the three faces the camera most (its view direction's largest part).
enum class SliceOrientation { axial, coronal, sagittal, facing };
struct SliceEntry {
    std::string volume;  // a CT (any volume)
    SliceOrientation orientation = SliceOrientation::axial;
    std::optional<vec3> through;         // default: the plan's isocentre, else the target's centre
    std::string window = "soft_tissue";  // a preset's name, or "" for explicit values
    double window_width = 400.0, window_level = 40.0;
    double opacity = 1.0;
    // The plane drawn only within the surfaces' box grown by this margin (mm); none: where it
    // lies in its volume's lattice.
    std::optional<double> clip_margin_mm;
};

// Annotations drawn over the image (raster) or as vector text (SVG/PDF).
struct AnnotationsEntry {
    bool legend = false, orientation = false, scale_bar = false;
    Corner legend_at = Corner::top_right, orientation_at = Corner::bottom_left,
           scale_bar_at = Corner::bottom_right;
    std::optional<double> scale_bar_mm;  // default: a round length near a fifth of the width
    std::string title, caption;
    bool patient = false;           // print the patient's name and ID (off unless asked)
    std::optional<double> font_px;  // default: the image height / 40, at least 11
    bool any() const {
        return legend || orientation || scale_bar || !title.empty() || !caption.empty() || patient;
    }
};

// A sheet of views (docs/scene.md "Sheets"): the scene once per named view, laid out on one
// page of the image's size with one legend, an orientation marker per panel and one scale (every
// panel's camera fitted to its content at the same mm per pixel, one scale bar).
struct SheetEntry {
    std::vector<std::string> views;  // named views (anterior, …); empty: no sheet
    int columns = 0;                 // 0: the count that shows the content largest
};

struct Scene {
    std::string path;  // the scene file, for messages ("" for a flag-only scene)
    std::vector<VolumeEntry> volumes;
    std::vector<SurfaceEntry> surfaces;
    CameraEntry camera;
    ImageEntry image;
    RenderSettings render;
    ShadingParams shading;
    LinesEntry lines;
    std::vector<SliceEntry> slices;
    AnnotationsEntry annotations;
    AnimationEntry animation;
    SheetEntry sheet;
    std::vector<std::string> warnings;  // found while parsing (e.g. ROIs declared without contours)
    std::string output;  // resolved path; may be empty (an animation's holds a %d pattern)
};

// An animation's output name for frame f: the printf pattern (%d, %04d, …) filled in.
std::string frame_output(const std::string& pattern, int frame);

// Volumes a caller passes in by name (the Python module): each stands for the scene's volume
// entry of that name, which may then be left out or give only nan, prescription_gy and plan.
using ProvidedVolumes = std::map<std::string, std::shared_ptr<const Volume>>;

// Parses a scene document. `context` names it in messages; `base_dir` resolves relative paths.
// Throws InputError naming the JSON path of any unknown key, wrong type or value out of range.
Scene parse_scene(const json& doc, const std::string& context, const std::string& base_dir,
                  const ProvidedVolumes* provided = nullptr);

// Reads and parses a scene file; a syntax error names the file, line and column.
json read_scene_json(const std::string& path);
// Parses scene text (comments allowed); any JSON error becomes an InputError naming `context`.
json parse_scene_text(const std::string& text, const std::string& context);

// A caller's scene: the text the Python module is given (a string, or a dict as json.dumps
// writes it), named "scene" in messages, with the caller's volumes; relative paths are the
// working folder's. The one entry the module parses through (and fuzz_python_scene fuzzes).
Scene parse_caller_scene(const std::string& text, const ProvidedVolumes& provided);

// The camera of a scene, given the world bounds of what it shows.
CameraSpec resolve_camera(const CameraEntry& camera, const Box& bounds, double aspect);

// An isodose level's default colour (linear RGB): the planning-system table of docs/scene.md,
// interpolated in display space between its rows, its end colours beyond.
vec3 isodose_color(double percent);
// The levels (percent) an `isodoses` entry draws without `levels`: the table's rows, highest first.
std::vector<double> default_isodose_levels();
// How many `isodoses` entries the scene has: several share the legend, each level naming its
// plan.
int isodose_sets(const Scene& scene);

}  // namespace isoink
