#include "dicom_writer.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmdata/dcvrobow.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace isoink::test {
namespace {

std::string join(const std::vector<double>& v) {
    std::ostringstream s;
    s.precision(10);
    for (std::size_t i = 0; i < v.size(); ++i) s << (i ? "\\" : "") << v[i];
    return s.str();
}

void check(const OFCondition& c, const std::string& what) {
    if (c.bad()) throw std::runtime_error(what + ": " + c.text());
}

const char* default_frame = "1.2.826.0.1.3680043.2.1143.999.1";
const char* default_ct_series = "1.2.826.0.1.3680043.2.1143.999.3";

void common(DcmDataset* ds, const char* modality, const char* sop_class, const DicomRefs& refs,
            bool frame = true) {
    char uid[100];
    ds->putAndInsertString(DCM_SOPClassUID, sop_class);
    ds->putAndInsertString(DCM_SOPInstanceUID,
                           refs.sop.empty() ? dcmGenerateUniqueIdentifier(uid) : refs.sop.c_str());
    ds->putAndInsertString(DCM_Modality, modality);
    ds->putAndInsertString(DCM_PatientName, "Test^Phantom");
    ds->putAndInsertString(DCM_PatientID, "T0001");
    if (frame)
        ds->putAndInsertString(DCM_FrameOfReferenceUID,
                               refs.frame.empty() ? default_frame : refs.frame.c_str());
    ds->putAndInsertString(DCM_StudyInstanceUID, "1.2.826.0.1.3680043.2.1143.999.2");
    if (!refs.series.empty()) ds->putAndInsertString(DCM_SeriesInstanceUID, refs.series.c_str());
}

void save(DcmFileFormat& f, const std::string& path) {
    check(f.saveFile(path.c_str(), EXS_LittleEndianExplicit), path);
}

void image_plane(DcmDataset* ds, const DicomGrid& g, double z) {
    ds->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
    ds->putAndInsertString(DCM_ImagePositionPatient, join({g.origin.x, g.origin.y, z}).c_str());
    ds->putAndInsertString(DCM_PixelSpacing, join({g.spacing.y, g.spacing.x}).c_str());
    ds->putAndInsertUint16(DCM_Rows, Uint16(g.dims.y));
    ds->putAndInsertUint16(DCM_Columns, Uint16(g.dims.x));
    ds->putAndInsertUint16(DCM_BitsAllocated, 16);
    ds->putAndInsertUint16(DCM_BitsStored, 16);
    ds->putAndInsertUint16(DCM_HighBit, 15);
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
}

vec3 world(const DicomGrid& g, int i, int j, int k) { return g.origin + g.spacing * vec3(i, j, k); }

}  // namespace

void write_ct_series(const std::string& folder, const DicomGrid& g,
                     const std::function<double(const vec3&)>& hu,
                     const std::string& patient_position, const DicomRefs& refs,
                     const std::function<std::string(int)>& name) {
    std::filesystem::create_directories(folder);
    for (int k = 0; k < g.dims.z; ++k) {
        DcmFileFormat f;
        DcmDataset* ds = f.getDataset();
        DicomRefs slice = refs;
        slice.sop.clear();
        if (slice.series.empty()) slice.series = default_ct_series;
        common(ds, "CT", UID_CTImageStorage, slice);
        ds->putAndInsertString(DCM_PatientPosition, patient_position.c_str());
        image_plane(ds, g, g.origin.z + k * g.spacing.z);
        ds->putAndInsertUint16(DCM_PixelRepresentation, 1);
        ds->putAndInsertString(DCM_RescaleIntercept, "-1024");
        ds->putAndInsertString(DCM_RescaleSlope, "1");
        std::vector<Uint16> px(std::size_t(g.dims.x) * g.dims.y);
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i)
                px[std::size_t(j) * g.dims.x + i] =
                    Uint16(std::int16_t(std::lround(hu(world(g, i, j, k)) + 1024.0)));
        ds->putAndInsertUint16Array(DCM_PixelData, px.data(), px.size());
        save(f, folder + "/" + (name ? name(k) : "CT_" + std::to_string(g.dims.z - k) + ".dcm"));
    }
}

void write_rt_dose(const std::string& path, const DicomGrid& g,
                   const std::function<double(const vec3&)>& gy, double scaling,
                   const DicomRefs& refs) {
    DcmFileFormat f;
    DcmDataset* ds = f.getDataset();
    common(ds, "RTDOSE", UID_RTDoseStorage, refs);
    if (!refs.referenced_sop.empty()) {
        DcmItem* r = nullptr;
        check(ds->findOrCreateSequenceItem(DCM_ReferencedRTPlanSequence, r, 0), "plan ref");
        r->putAndInsertString(DCM_ReferencedSOPClassUID, UID_RTPlanStorage);
        r->putAndInsertString(DCM_ReferencedSOPInstanceUID, refs.referenced_sop.c_str());
    }
    image_plane(ds, g, g.origin.z);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
    ds->putAndInsertString(DCM_NumberOfFrames, std::to_string(g.dims.z).c_str());
    std::vector<double> offsets;
    for (int k = 0; k < g.dims.z; ++k) offsets.push_back(k * g.spacing.z);
    ds->putAndInsertString(DCM_GridFrameOffsetVector, join(offsets).c_str());
    ds->putAndInsertString(DCM_DoseGridScaling, join({scaling}).c_str());
    ds->putAndInsertString(DCM_DoseUnits, "GY");
    ds->putAndInsertString(DCM_DoseType, "PHYSICAL");
    ds->putAndInsertString(DCM_DoseSummationType, "PLAN");
    std::vector<Uint16> px(std::size_t(g.dims.x) * g.dims.y * g.dims.z);
    std::size_t n = 0;
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i)
                px[n++] =
                    Uint16(std::clamp(std::lround(gy(world(g, i, j, k)) / scaling), 0L, 65535L));
    ds->putAndInsertUint16Array(DCM_PixelData, px.data(), px.size());
    save(f, path);
}

std::vector<std::vector<vec3>> circle_stack(vec3 centre, double radius, double z0, double dz,
                                            int planes, int points) {
    std::vector<std::vector<vec3>> out;
    for (int k = 0; k < planes; ++k) {
        const double z = z0 + k * dz, h = z - centre.z;
        const double r2 = radius * radius - h * h;
        if (r2 <= 0.0) continue;
        std::vector<vec3> c;
        for (int q = 0; q < points; ++q) {
            const double a = 2 * M_PI * q / points;
            c.push_back(vec3(centre.x + std::sqrt(r2) * std::cos(a),
                             centre.y + std::sqrt(r2) * std::sin(a), z));
        }
        out.push_back(c);
    }
    return out;
}

void write_structure_set(const std::string& path, const std::vector<TestRoi>& rois,
                         const DicomRefs& refs, const std::string& character_set) {
    DcmFileFormat f;
    DcmDataset* ds = f.getDataset();
    if (!character_set.empty())
        ds->putAndInsertString(DCM_SpecificCharacterSet, character_set.c_str());
    common(ds, "RTSTRUCT", UID_RTStructureSetStorage, refs, false);
    ds->putAndInsertString(DCM_StructureSetLabel, "test");
    // As planning systems write it: the frame and the CT series in the Referenced Frame of
    // Reference Sequence.
    DcmItem* fr = nullptr;
    check(ds->findOrCreateSequenceItem(DCM_ReferencedFrameOfReferenceSequence, fr, 0), "frame");
    fr->putAndInsertString(DCM_FrameOfReferenceUID,
                           refs.frame.empty() ? default_frame : refs.frame.c_str());
    DcmItem* st = nullptr;
    check(fr->findOrCreateSequenceItem(DCM_RTReferencedStudySequence, st, 0), "study");
    DcmItem* se = nullptr;
    check(st->findOrCreateSequenceItem(DCM_RTReferencedSeriesSequence, se, 0), "series");
    se->putAndInsertString(DCM_SeriesInstanceUID, refs.referenced_series.empty()
                                                      ? default_ct_series
                                                      : refs.referenced_series.c_str());
    for (std::size_t i = 0; i < rois.size(); ++i) {
        const TestRoi& r = rois[i];
        const std::string number = std::to_string(i + 1);
        DcmItem* roi = nullptr;
        check(ds->findOrCreateSequenceItem(DCM_StructureSetROISequence, roi, long(i)), "roi");
        roi->putAndInsertString(DCM_ROINumber, number.c_str());
        roi->putAndInsertString(DCM_ROIName, r.name.c_str());
        DcmItem* obs = nullptr;
        check(ds->findOrCreateSequenceItem(DCM_RTROIObservationsSequence, obs, long(i)), "obs");
        obs->putAndInsertString(DCM_ObservationNumber, number.c_str());
        obs->putAndInsertString(DCM_ReferencedROINumber, number.c_str());
        obs->putAndInsertString(DCM_RTROIInterpretedType, r.type.c_str());
        DcmItem* rc = nullptr;
        check(ds->findOrCreateSequenceItem(DCM_ROIContourSequence, rc, long(i)), "contour");
        rc->putAndInsertString(DCM_ReferencedROINumber, number.c_str());
        if (r.has_color)
            rc->putAndInsertString(
                DCM_ROIDisplayColor,
                join({double(r.color[0]), double(r.color[1]), double(r.color[2])}).c_str());
        for (std::size_t c = 0; c < r.contours.size(); ++c) {
            DcmItem* item = nullptr;
            check(rc->findOrCreateSequenceItem(DCM_ContourSequence, item, long(c)), "item");
            item->putAndInsertString(DCM_ContourGeometricType, "CLOSED_PLANAR");
            item->putAndInsertString(DCM_NumberOfContourPoints,
                                     std::to_string(r.contours[c].size()).c_str());
            std::vector<double> xyz;
            for (const vec3& p : r.contours[c]) xyz.insert(xyz.end(), {p.x, p.y, p.z});
            item->putAndInsertString(DCM_ContourData, join(xyz).c_str());
        }
    }
    save(f, path);
}

void write_rt_plan(const std::string& path, double prescription_gy, const vec3& isocentre,
                   const DicomRefs& refs) {
    DcmFileFormat f;
    DcmDataset* ds = f.getDataset();
    common(ds, "RTPLAN", UID_RTPlanStorage, refs);
    ds->putAndInsertString(DCM_RTPlanLabel, "TestPlan");
    if (prescription_gy > 0) {
        DcmItem* ref = nullptr;
        check(ds->findOrCreateSequenceItem(DCM_DoseReferenceSequence, ref, 0), "dose ref");
        ref->putAndInsertString(DCM_TargetPrescriptionDose, join({prescription_gy}).c_str());
    }
    if (!refs.referenced_sop.empty()) {
        DcmItem* r = nullptr;
        check(ds->findOrCreateSequenceItem(DCM_ReferencedStructureSetSequence, r, 0), "rs ref");
        r->putAndInsertString(DCM_ReferencedSOPClassUID, UID_RTStructureSetStorage);
        r->putAndInsertString(DCM_ReferencedSOPInstanceUID, refs.referenced_sop.c_str());
    }
    DcmItem* beam = nullptr;
    check(ds->findOrCreateSequenceItem(DCM_BeamSequence, beam, 0), "beam");
    DcmItem* cp = nullptr;
    check(beam->findOrCreateSequenceItem(DCM_ControlPointSequence, cp, 0), "control point");
    cp->putAndInsertString(DCM_IsocenterPosition,
                           join({isocentre.x, isocentre.y, isocentre.z}).c_str());
    save(f, path);
}

void rewrite_as_unknown_vr(const std::string& path, const std::vector<std::string>& keywords) {
    DcmFileFormat f;
    check(f.loadFile(path.c_str()), path);
    f.loadAllDataIntoMemory();  // large values load lazily, from the file about to be replaced
    DcmDataset* ds = f.getDataset();
    for (const std::string& keyword : keywords) {
        DcmTag tag;
        check(DcmTag::findTagFromName(keyword.c_str(), tag), keyword);
        DcmElement* e = nullptr;
        check(ds->findAndGetElement(tag, e), keyword);
        // The value's bytes as implicit little endian would hold them.
        std::vector<Uint8> value;
        if (e->getVR() == EVR_US) {
            Uint16 v = 0;
            e->getUint16(v);
            value = {Uint8(v & 255), Uint8(v >> 8)};
        } else {
            OFString text;
            e->getOFStringArray(text);
            value.assign(text.begin(), text.end());
            if (value.size() % 2) value.push_back(' ');
        }
        DcmOtherByteOtherWord* un =
            new DcmOtherByteOtherWord(DcmTag(tag.getGroup(), tag.getElement(), EVR_UN));
        un->putUint8Array(value.data(), Uint32(value.size()));
        delete ds->remove(e);
        check(ds->insert(un, true), keyword);
    }
    check(f.saveFile(path.c_str(), EXS_LittleEndianExplicit), path);
}

}  // namespace isoink::test
