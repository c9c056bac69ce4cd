// A treatment plan's export folder read as a catalogue: every DICOM file's header (never its
// name) says what it is — by SOP Class UID, else Modality — and what it references; the plan's
// files are chosen by following those references (DESIGN.md "Figures": RT Dose → RT Plan →
// RT Structure Set → CT series, all in one Frame of Reference).
#pragma once

#include <string>
#include <vector>

namespace isoink {

enum class DicomKind { ct, rt_dose, rt_structure_set, rt_plan, other };

struct DicomObject {
    DicomKind kind = DicomKind::other;
    std::string path, modality, sop_instance, series, frame_of_reference;
    std::string description;  // RT Plan Label, Structure Set Label, Series Description, …
    std::string summation;    // RT Dose: Dose Summation Type
    std::vector<std::string> references;  // SOP Instance UIDs: dose → plan, plan → structures
    std::vector<std::string> referenced_series;  // structure set → CT series
};

struct CtSeries {
    std::string uid, folder, frame_of_reference, description;
    std::vector<std::string> files;
};

struct DicomCatalog {
    std::string folder;
    std::vector<DicomObject> objects;  // every RT object; CT slices are grouped in `series`
    std::vector<CtSeries> series;
    std::size_t unreadable = 0;  // files with the DICM mark that dcmdata could not read
    // Files whose SOP Instance UID another file already has (the same object, e.g. in another
    // transfer syntax): the one nearest the folder's top is kept.
    std::vector<std::string> duplicates;
    // Text that reading the headers had to guess (a character set it could not convert).
    std::vector<std::string> warnings;
};

// Reads the headers (up to Pixel Data) of every DICOM file under `folder`, recursively. Throws
// InputError for a folder that does not exist or holds no DICOM files.
DicomCatalog read_dicom_catalog(const std::string& folder);

// One file's header as a catalogue entry (kind, UIDs, references). Throws InputError when the
// file is not DICOM. `warnings` receives what reading its text had to guess.
DicomObject describe_dicom_file(const std::string& path, std::vector<std::string>* warnings);

// The files of one plan, and how each was chosen (one line each, for the report).
struct PlanFiles {
    std::string dose, plan, structures;  // paths; plan and structures may be empty
    const CtSeries* ct = nullptr;        // may be null
    std::vector<std::string> choices;
};

// Follows the references: the RT Dose (the only one, else the PLAN summation one, else an error
// naming them); the RT Plan it references (else the only plan); the structure set the plan
// references (else the only one in the dose's Frame of Reference); the CT series the structure
// set references (else the only one in the Frame of Reference). A structure set whose Frame of
// Reference differs from the dose's or the CT's is refused, naming both UIDs. Throws InputError
// for a folder without an RT Dose.
PlanFiles choose_plan_files(const DicomCatalog& catalog);

}  // namespace isoink
