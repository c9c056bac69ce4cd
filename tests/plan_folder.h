// A plan folder as a clinic exports it, written by the tests (dicom_writer.h): a small body CT in
// two series, a Gaussian dose, a plan, a PTV and an organ, every file name scrambled.
#pragma once

#include "dicom_writer.h"

#include <string>

namespace isoink::test {

extern const DicomGrid grid;  // the CT's and the dose's grid
extern const char* frame;     // the plan's Frame of Reference UID
extern const char* other_frame;

double body_hu(const vec3& p);  // an ellipsoidal body of 30 HU in air
double dose_gy(const vec3& p);  // 50 Gy at the origin, falling as a Gaussian of σ = 14 mm
TestRoi ptv();                  // a stack of circles of 9 mm about the origin
TestRoi organ();                // a bladder of 7 mm beside it

// A name no convention would guess.
std::string scrambled(int k);

// Two CT series in one folder (the structure set references the first), a dose that references
// the plan, a plan (prescribing `prescription` Gy) that references the first structure set, and
// a stray second structure set (which references the other series). Every name scrambled. The
// dose is dose_gy × `dose_scale`.
std::string export_folder(double prescription = 50.0, double dose_scale = 1.0);

}  // namespace isoink::test
