// DICOM files the tests write with DCMTK, so figure tests know every answer: a CT series, an RT
// Dose, an RT Structure Set (ROIs as stacks of polygons, with display colours) and an RT Plan.
#pragma once

#include "core/math.h"

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace isoink::test {

// The identities of a written object and what it references ("" = a default).
struct DicomRefs {
    std::string sop;                // SOP Instance UID (default: a new one)
    std::string series;             // Series Instance UID
    std::string frame;              // Frame of Reference UID
    std::string referenced_sop;     // dose → plan, plan → structure set
    std::string referenced_series;  // structure set → CT series
};

struct DicomGrid {
    ivec3 dims{16};
    vec3 spacing{2.0};
    vec3 origin{0.0};  // LPS, mm; axes along +x, +y, +z
};

// One CT slice file per z (CT_<k>.dcm, named in reverse so names do not give the order), int16
// stored, Rescale Intercept −1024; `hu` is rounded to integers.
// `name(k)` names slice k's file (default CT_<n − k>.dcm).
void write_ct_series(const std::string& folder, const DicomGrid& g,
                     const std::function<double(const vec3&)>& hu,
                     const std::string& patient_position = "HFS", const DicomRefs& refs = {},
                     const std::function<std::string(int)>& name = {});

// A multi-frame RT Dose, uint16 × `scaling`.
void write_rt_dose(const std::string& path, const DicomGrid& g,
                   const std::function<double(const vec3&)>& gy, double scaling,
                   const DicomRefs& refs = {});

struct TestRoi {
    std::string name, type;  // type: RT ROI Interpreted Type (PTV, ORGAN, EXTERNAL, …)
    std::array<int, 3> color{255, 0, 0};
    bool has_color = true;
    std::vector<std::vector<vec3>> contours;  // closed planar polygons
};
// A stack of circles: radius(z) (no contour where ≤ 0), centre (cx, cy), planes z0 + k·dz.
std::vector<std::vector<vec3>> circle_stack(vec3 centre, double radius, double z0, double dz,
                                            int planes, int points = 48);

// `character_set`: the Specific Character Set written (none when ""); ROI names are stored as
// their bytes, so a Latin-1 name is given in Latin-1.
void write_structure_set(const std::string& path, const std::vector<TestRoi>& rois,
                         const DicomRefs& refs = {}, const std::string& character_set = "");

// prescription_gy ≤ 0: the plan states none.
void write_rt_plan(const std::string& path, double prescription_gy, const vec3& isocentre,
                   const DicomRefs& refs = {});

// Rewrites the file with these attributes stored as VR UN (their implicit little-endian bytes),
// as some converters write them.
void rewrite_as_unknown_vr(const std::string& path, const std::vector<std::string>& keywords);

}  // namespace isoink::test
