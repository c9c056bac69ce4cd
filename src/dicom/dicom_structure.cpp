// RT Structure Sets: ROIs and contours, a signed-distance field per ROI, and RT Plan prescriptions.
#include "contours/contour_field.h"
#include "contours/pixel_staircase.h"
#include "contours/planar_contours.h"
#include "core/error.h"
#include "dicom/dicom_file.h"
#include "dicom/dicom_rt.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcitem.h>
#include <dcmtk/dcmdata/dcsequen.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <string_view>

namespace isoink {
namespace {

// The band beyond which a field holds ± the band only: 4 voxels of the base grid.
double field_band(const Grid& base) {
    return 4.0 * std::max({base.spacing.x, base.spacing.y, base.spacing.z});
}

}  // namespace

const Roi& StructureSet::find(const std::string& name) const {
    for (const Roi& r : rois)
        if (r.name == name) return r;
    std::string names;
    for (const Roi& r : rois) names += (names.empty() ? "" : ", ") + r.name;
    throw InputError(path + ": no ROI named '" + name + "'; the structure set has: " + names);
}

namespace {

StructureSet read_structure_set_file(const std::string& path) {
    DicomFile f(path);
    if (f.modality() != "RTSTRUCT") f.fail("is a " + f.modality() + " object; expected RTSTRUCT");
    DcmItem& ds = f.dataset();
    StructureSet s;
    s.path = path;
    DcmSequenceOfItems* rois = nullptr;
    if (ds.findAndGetSequence(DCM_StructureSetROISequence, rois).bad() || !rois)
        f.fail("has no Structure Set ROI Sequence");
    std::map<int, std::size_t> by_number;
    for (unsigned long i = 0; i < rois->card(); ++i) {
        DcmItem* item = rois->getItem(i);
        Roi r;
        r.number = int(f.numbers(*item, DCM_ROINumber, "ROI Number", 1)[0]);
        r.name = f.text(*item, DCM_ROIName).value_or("ROI " + std::to_string(r.number));
        by_number[r.number] = s.rois.size();
        s.rois.push_back(r);
    }
    DcmSequenceOfItems* obs = nullptr;
    if (ds.findAndGetSequence(DCM_RTROIObservationsSequence, obs).good() && obs)
        for (unsigned long i = 0; i < obs->card(); ++i) {
            DcmItem* item = obs->getItem(i);
            const auto n =
                f.numbers(*item, DCM_ReferencedROINumber, "Referenced ROI Number", 1, false);
            if (!n.empty() && by_number.count(int(n[0])))
                s.rois[by_number[int(n[0])]].interpreted_type =
                    f.text(*item, DCM_RTROIInterpretedType).value_or("");
        }
    DcmSequenceOfItems* contours = nullptr;
    if (ds.findAndGetSequence(DCM_ROIContourSequence, contours).good() && contours)
        for (unsigned long i = 0; i < contours->card(); ++i) {
            DcmItem* item = contours->getItem(i);
            const auto n = f.numbers(*item, DCM_ReferencedROINumber, "Referenced ROI Number", 1);
            if (!by_number.count(int(n[0]))) continue;
            Roi& roi = s.rois[by_number[int(n[0])]];
            const auto rgb = f.numbers(*item, DCM_ROIDisplayColor, "ROI Display Color", 3, false);
            if (rgb.size() == 3)
                roi.display_color = glm::clamp(vec3(rgb[0], rgb[1], rgb[2]) / 255.0, 0.0, 1.0);
            DcmSequenceOfItems* cs = nullptr;
            if (item->findAndGetSequence(DCM_ContourSequence, cs).bad() || !cs) continue;
            for (unsigned long k = 0; k < cs->card(); ++k) {
                DcmItem* c = cs->getItem(k);
                Contour contour;
                contour.type = f.text(*c, DCM_ContourGeometricType).value_or("");
                const auto xyz = f.numbers(*c, DCM_ContourData, "Contour Data", 0, false);
                if (xyz.size() % 3 != 0)
                    f.fail("a contour of " + roi.name + " has " + std::to_string(xyz.size()) +
                           " coordinates, not a multiple of 3");
                for (std::size_t q = 0; q + 2 < xyz.size(); q += 3)
                    contour.points.emplace_back(xyz[q], xyz[q + 1], xyz[q + 2]);
                roi.contours.push_back(std::move(contour));
            }
        }
    s.warnings = f.warnings();
    return s;
}

}  // namespace

StructureSet read_structure_set(const std::string& path) {
    // The last few files read, by path and content (the bytes' hash; a millisecond against the
    // parse's 30 for a pelvis): a viewer parses its scene for every frame, and the file's DICOM
    // parse would be most of a draft.
    struct Entry {
        std::string path;
        std::size_t size, hash;
        std::shared_ptr<const StructureSet> set;
    };
    static std::mutex mutex;
    static std::deque<Entry> recent;
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool read = bool(in) || in.eof();
    const std::size_t hash = std::hash<std::string_view>()(bytes);
    if (read) {
        std::lock_guard<std::mutex> lock(mutex);
        for (const Entry& e : recent)
            if (e.path == path && e.size == bytes.size() && e.hash == hash) return *e.set;
    }
    auto set = std::make_shared<const StructureSet>(read_structure_set_file(path));
    if (read) {
        std::lock_guard<std::mutex> lock(mutex);
        recent.push_front(Entry{path, bytes.size(), hash, set});
        if (recent.size() > 4) recent.pop_back();
    }
    return *set;
}

double contours_area(const std::vector<const Contour*>& contours) {
    // The plane's x, y: contours are axial here (contours/planar_contours.h counts the nesting).
    ContourPlane plane;
    for (const Contour* c : contours) {
        std::vector<vec2> polygon;
        for (const vec3& p : c->points) polygon.emplace_back(p.x, p.y);
        plane.polygons.push_back(std::move(polygon));
    }
    return enclosed_area(plane);
}

RoiExtent roi_extent(const Roi& roi) {
    std::map<long long, std::vector<const Contour*>> planes;
    RoiExtent e;
    for (const Contour& c : roi.contours) {
        if (c.type != "CLOSED_PLANAR" || c.points.size() < 3) continue;
        double z = 0.0;
        std::vector<vec2> in_plane;
        for (const vec3& p : c.points) {
            z += p.z;
            in_plane.emplace_back(p.x, p.y);
        }
        planes[std::llround(1000.0 * z / double(c.points.size()))].push_back(&c);
        e.pixel_traced += is_pixel_staircase(in_plane);
    }
    e.planes = planes.size();
    if (planes.size() < 2) return e;
    std::vector<double> w, area;
    for (const auto& [key, list] : planes) {
        w.push_back(key / 1000.0);
        area.push_back(contours_area(list));
    }
    for (std::size_t k = 0; k < w.size(); ++k) {
        const double below = k > 0 ? w[k] - w[k - 1] : w[1] - w[0];
        const double above = k + 1 < w.size() ? w[k + 1] - w[k] : w[k] - w[k - 1];
        e.volume_mm3 += area[k] * 0.5 * (below + above);
    }
    return e;
}

std::string roi_colour_text(const Roi& roi) {
    if (!roi.display_color) return "";
    const vec3 c = *roi.display_color * 255.0;
    return std::to_string(std::lround(c.r)) + "," + std::to_string(std::lround(c.g)) + "," +
           std::to_string(std::lround(c.b));
}

std::size_t Roi::closed_planar_count() const {
    std::size_t n = 0;
    for (const Contour& c : contours) n += c.type == "CLOSED_PLANAR" && c.points.size() >= 3;
    return n;
}

Grid roi_grid(const Roi& roi, const Grid& base, int supersample) {
    vec3 lo(1e300), hi(-1e300);
    for (const Contour& c : roi.contours)
        for (const vec3& p : c.points) {
            const vec3 q = base.world_to_index(p);
            lo = glm::min(lo, q);
            hi = glm::max(hi, q);
        }
    if (lo.x > hi.x) lo = hi = vec3(0.0);
    const int s = std::max(1, supersample);
    const vec3 margin = field_band(base) / base.spacing + 1.0;  // in base voxels
    const vec3 first = glm::floor(lo - margin), last = glm::ceil(hi + margin);
    Grid g = base;
    g.origin = base.index_to_world(first);
    g.spacing = base.spacing / double(s);
    const vec3 samples = (last - first) * double(s) + 1.0;
    // A contour point at 1e30 mm must not become an int that wraps: refuse the extent first.
    for (int a = 0; a < 3; ++a)
        if (!(samples[a] <= double(1 << 30)))
            throw InputError("ROI '" + roi.name + "': its contours span " +
                             std::to_string((hi[a] - lo[a]) * base.spacing[a]) + " mm along axis " +
                             std::to_string(a) + ", more than a field grid can sample");
    g.dims = ivec3(samples);
    g.checked_voxel_count("ROI '" + roi.name + "'");
    return g;
}

Volume structure_field(const Roi& roi, const Grid& base, int supersample, const std::string& source,
                       ContourInterpolation method) {
    const Grid g = roi_grid(roi, base, supersample);
    // Closed planar contours grouped by plane, in the field grid's frame: u, v in the plane, w
    // along its normal (the grid's third axis).
    const vec3 u = g.direction[0], v = g.direction[1], w = g.direction[2];
    std::map<long long, ContourPlane> by_plane;  // key: w rounded to 1e-3 mm
    std::size_t skipped = 0;
    for (const Contour& c : roi.contours) {
        if (c.type != "CLOSED_PLANAR" || c.points.size() < 3) {
            ++skipped;
            continue;
        }
        std::vector<vec2> poly;
        double wsum = 0, wlo = 1e300, whi = -1e300;
        for (const vec3& p : c.points) {
            poly.emplace_back(glm::dot(p - g.origin, u), glm::dot(p - g.origin, v));
            const double wp = glm::dot(p - g.origin, w);
            wsum += wp;
            wlo = std::min(wlo, wp);
            whi = std::max(whi, wp);
        }
        // Planar contours must lie in the grid's slice planes (a tilted grid would mix them).
        if (whi - wlo > 0.01)
            throw InputError(source + ": ROI '" + roi.name + "': a contour spans " +
                             std::to_string(whi - wlo) +
                             " mm across the grid's slices; its planes are not the grid's (sample "
                             "it on an axis-aligned grid: \"spacing_mm\")");
        const long long key = std::llround(1000.0 * wsum / double(c.points.size()));
        by_plane[key].w = double(key) / 1000.0;
        by_plane[key].polygons.push_back(std::move(poly));
    }
    if (by_plane.empty())
        throw InputError(source + ": ROI '" + roi.name + "' has no closed planar contours" +
                         (skipped ? " (only " + std::to_string(skipped) + " point or open contours)"
                                  : std::string()));
    std::vector<ContourPlane> planes;
    for (auto& [key, plane] : by_plane) planes.push_back(std::move(plane));
    Volume out(g, SampleType::float32, source + " field of " + roi.name);
    out.source = source + " (" + roi.name + ")";
    fill_contour_field(planes, ContourFieldGrid{g.dims, g.spacing}, field_band(base),
                       base.spacing.z, method, out.samples<float>());
    return out;
}

std::vector<Volume> structure_fields(const std::vector<const Roi*>& rois, const Grid& base,
                                     int supersample, const std::string& source,
                                     ContourInterpolation method) {
    std::vector<Volume> out(rois.size());
    tbb::parallel_for(std::size_t(0), rois.size(), [&](std::size_t i) {
        out[i] = structure_field(*rois[i], base, supersample, source, method);
    });
    return out;
}

std::optional<vec3> read_isocentre(const std::string& path) {
    DicomFile f(path);
    if (f.modality() != "RTPLAN") f.fail("is a " + f.modality() + " object; expected RTPLAN");
    for (const DcmTagKey& beams : {DCM_IonBeamSequence, DCM_BeamSequence}) {
        DcmSequenceOfItems* seq = nullptr;
        if (f.dataset().findAndGetSequence(beams, seq).bad() || !seq) continue;
        for (unsigned long i = 0; i < seq->card(); ++i) {
            DcmItem* beam = seq->getItem(i);
            const DcmTagKey points = beams == DCM_IonBeamSequence ? DCM_IonControlPointSequence
                                                                  : DCM_ControlPointSequence;
            DcmSequenceOfItems* cps = nullptr;
            if (beam->findAndGetSequence(points, cps).bad() || !cps || cps->card() == 0) continue;
            const auto p =
                f.numbers(*cps->getItem(0), DCM_IsocenterPosition, "Isocenter Position", 3, false);
            if (p.size() == 3) return vec3(p[0], p[1], p[2]);
        }
    }
    return std::nullopt;
}

PatientFacts read_patient_facts(const std::string& path) {
    DicomFile f(std::filesystem::is_directory(path) ? dicom_files_in(path).front() : path);
    PatientFacts p;
    p.position = f.text(f.dataset(), DCM_PatientPosition).value_or("");
    p.name = f.text(f.dataset(), DCM_PatientName).value_or("");
    p.id = f.text(f.dataset(), DCM_PatientID).value_or("");
    return p;
}

std::optional<double> read_prescription_gy(const std::string& path) {
    DicomFile f(path);
    const std::string m = f.modality();
    if (m != "RTPLAN") f.fail("is a " + m + " object; expected RTPLAN");
    DcmSequenceOfItems* refs = nullptr;
    if (f.dataset().findAndGetSequence(DCM_DoseReferenceSequence, refs).bad() || !refs)
        return std::nullopt;
    for (unsigned long i = 0; i < refs->card(); ++i) {
        DcmItem* item = refs->getItem(i);
        for (const DcmTagKey& tag : {DCM_TargetPrescriptionDose, DCM_DeliveryMaximumDose}) {
            const auto v = f.numbers(*item, tag, "Target Prescription Dose", 1, false);
            if (!v.empty() && v[0] > 0) return v[0];
        }
    }
    return std::nullopt;
}

std::string read_plan_label(const std::string& path) {
    DicomFile f(path);
    const std::string m = f.modality();
    if (m != "RTPLAN") f.fail("is a " + m + " object; expected RTPLAN");
    for (const DcmTagKey& tag : {DCM_RTPlanLabel, DCM_RTPlanName})
        if (const auto t = f.text(f.dataset(), tag); t && !t->empty()) return *t;
    return "";
}

}  // namespace isoink
