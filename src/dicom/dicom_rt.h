// Treatment-planning input through DCMTK: RT Dose grids (scaled to Gy), CT series (sorted by
// position, rescaled to HU), RT Structure Sets (ROIs and their closed planar contours, turned
// into smooth fields whose 0-isosurface is the structure's surface), and an RT Plan's
// prescription. World space is DICOM's patient frame (LPS), millimetres.
#pragma once

#include "contours/contour_field.h"
#include "volume/volume.h"

#include <optional>
#include <string>
#include <vector>

namespace isoink {

struct DoseInfo {
    std::string units;      // GY or RELATIVE
    std::string type;       // PHYSICAL, EFFECTIVE, ...
    std::string summation;  // PLAN, BEAM, ...
    std::string transfer_syntax;
    double scaling = 1.0;  // Dose Grid Scaling
    double raw_min = 0, raw_max = 0;
    bool absolute_offsets = false;  // Grid Frame Offset Vector given as z, not from the first plane
};

// Reads an RT Dose as float32 (stored value × Dose Grid Scaling). Throws InputError for another
// modality, a missing scaling, unevenly spaced frames, or a truncated file.
Volume read_rt_dose(const std::string& path, DoseInfo* info = nullptr);

struct CtInfo {
    std::size_t slices = 0;
    double slope = 1.0, intercept = 0.0;
};
// Reads every CT slice in a folder (of one series: `series`, a Series Instance UID, when it
// holds several), sorted along the slice normal by Image Position (Patient), rescaled to HU
// (int16 when the rescale is integral, float32 otherwise). A folder of several series without
// `series` is an error that lists them.
Volume read_ct_series(const std::string& folder, CtInfo* info = nullptr,
                      const std::string& series = "");

struct Contour {
    std::string type;          // CLOSED_PLANAR, POINT, OPEN_PLANAR, ...
    std::vector<vec3> points;  // world mm
};

struct Roi {
    int number = 0;
    std::string name, interpreted_type;
    std::optional<vec3> display_color;  // ROI Display Color (3006,002A): sRGB in [0, 1]
    std::vector<Contour> contours;
    std::size_t closed_planar_count() const;
};

struct StructureSet {
    std::string path;
    std::vector<Roi> rois;
    std::vector<std::string> warnings;  // text that reading had to guess (DicomFile::warnings)
    const Roi& find(
        const std::string& name) const;  // throws InputError listing the names there are
};

StructureSet read_structure_set(const std::string& path);

// The grid a ROI's field is sampled on: `base`'s orientation and spacing (refined by
// `supersample` per axis), covering the ROI's contour points plus a margin of the field's band
// (and one sample) on every side. Its third axis must be normal to the contour planes.
Grid roi_grid(const Roi& roi, const Grid& base, int supersample);

// The signed distance (mm, positive inside) to the ROI's surface, sampled on roi_grid(roi, base,
// supersample): exact in each contour plane (distance to the polygons' edges, inside by the
// even–odd rule) up to a band of 4 base voxels (the largest spacing), ± the band beyond it, and
// reconstructed between and beyond the planes by `method` (contours/contour_field.h: a C1 cubic
// with rounded caps, or the earlier linear interpolation with flat lids). A ROI on one plane is
// given the base grid's slice spacing as its gap. A contour that does not lie in one of the
// grid's slice planes (to 0.01 mm) is an InputError.
Volume structure_field(const Roi& roi, const Grid& base, int supersample, const std::string& source,
                       ContourInterpolation method = ContourInterpolation::cubic);

// Several ROIs' fields at once, in parallel across ROIs (and within each).
std::vector<Volume> structure_fields(const std::vector<const Roi*>& rois, const Grid& base,
                                     int supersample, const std::string& source,
                                     ContourInterpolation method = ContourInterpolation::cubic);

// The prescription in Gy of an RT Plan: its first Dose Reference's Target Prescription Dose,
// else Delivery Maximum Dose; nullopt when it states none.
std::optional<double> read_prescription_gy(const std::string& path);

// An RT Plan's name for a legend: its RT Plan Label, else its RT Plan Name, else "".
std::string read_plan_label(const std::string& path);

// The isocentre (mm, patient frame) of an RT Plan's first beam: the Isocenter Position of its
// first control point (Beam Sequence or Ion Beam Sequence); nullopt when it states none.
std::optional<vec3> read_isocentre(const std::string& path);

// Who and how the patient lay, from a DICOM file (a CT folder: its first file); "" where absent.
struct PatientFacts {
    std::string position;  // Patient Position (0018,5100): HFS, FFS, HFP, FFP, …
    std::string name, id;  // Patient's Name, Patient ID
};
PatientFacts read_patient_facts(const std::string& path);

// A ROI's closed planar contours at a glance: how many planes (axial positions, to 1 µm) they
// lie on, and the volume they enclose as stacked slabs — each plane's even–odd area times its
// share of the gaps to its neighbours (the end planes' share of their one gap on both sides),
// as planning systems count it; 0 for a ROI on fewer than two planes.
struct RoiExtent {
    std::size_t planes = 0;
    double volume_mm3 = 0.0;
    std::size_t pixel_traced = 0;  // contours traced on pixel edges (contours/pixel_staircase.h)
};
RoiExtent roi_extent(const Roi& roi);
// The ROI Display Color as "R,G,B" (0–255), or "" when the file gives none.
std::string roi_colour_text(const Roi& roi);

// Even–odd area of the closed planar contours in the plane of `contours` (mm²), by the
// shoelace formula (a contour inside another subtracts).
double contours_area(const std::vector<const Contour*>& contours);

}  // namespace isoink
