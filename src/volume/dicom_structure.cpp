// RT Structure Sets: ROIs and contours, a signed-distance field per ROI, and RT Plan prescriptions.
#include "core/error.h"
#include "volume/dicom_file.h"
#include "volume/dicom_rt.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcitem.h>
#include <dcmtk/dcmdata/dcsequen.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace isoink {
namespace {

// Signed distance (positive inside, even–odd) from a point to closed polygons in one plane,
// in 2D coordinates of that plane.
double polygon_distance(const std::vector<std::vector<vec2>>& polys, const vec2& p) {
    double best = 1e300;
    bool inside = false;
    for (const auto& poly : polys) {
        const std::size_t n = poly.size();
        for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
            const vec2 a = poly[j], b = poly[i];
            if ((b.y > p.y) != (a.y > p.y) && p.x < (a.x - b.x) * (p.y - b.y) / (a.y - b.y) + b.x)
                inside = !inside;
            const vec2 ab = b - a;
            const double len2 = glm::dot(ab, ab);
            const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
            best = std::min(best, glm::length(p - (a + t * ab)));
        }
    }
    return inside ? best : -best;
}

struct Box2 {
    vec2 lo{1e300}, hi{-1e300};
    double distance(const vec2& p) const {
        const vec2 d = glm::max(glm::max(lo - p, p - hi), vec2(0.0));
        return glm::length(d);
    }
};

}  // namespace

const Roi& StructureSet::find(const std::string& name) const {
    for (const Roi& r : rois)
        if (r.name == name) return r;
    std::string names;
    for (const Roi& r : rois) names += (names.empty() ? "" : ", ") + r.name;
    throw InputError(path + ": no ROI named '" + name + "'; the structure set has: " + names);
}

StructureSet read_structure_set(const std::string& path) {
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
    return s;
}

double contours_area(const std::vector<const Contour*>& contours) {
    // Even–odd: a contour's area counts with the sign of (−1)^(number of contours enclosing it).
    double total = 0.0;
    for (const Contour* c : contours) {
        double a = 0.0;
        const auto& p = c->points;
        for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
            a += p[j].x * p[i].y - p[i].x * p[j].y;
        int depth = 0;
        for (const Contour* o : contours) {
            if (o == c || o->points.empty()) continue;
            const vec3 q = c->points[0];
            bool in = false;
            for (std::size_t i = 0, j = o->points.size() - 1; i < o->points.size(); j = i++) {
                const vec3 u = o->points[j], v = o->points[i];
                if ((v.y > q.y) != (u.y > q.y) &&
                    q.x < (u.x - v.x) * (q.y - v.y) / (u.y - v.y) + v.x)
                    in = !in;
            }
            depth += in;
        }
        total += (depth % 2 ? -1.0 : 1.0) * std::abs(0.5 * a);
    }
    return total;
}

Volume structure_field(const Roi& roi, const Grid& base, int supersample,
                       const std::string& source) {
    // Closed planar contours grouped by plane, in the grid's frame: u, v in the plane, w along
    // its normal (the grid's third axis).
    const vec3 u = base.direction[0], v = base.direction[1], w = base.direction[2];
    std::map<long long, std::vector<std::vector<vec2>>> planes;  // key: w rounded to 1e-3 mm
    std::size_t skipped = 0;
    for (const Contour& c : roi.contours) {
        if (c.type != "CLOSED_PLANAR" || c.points.size() < 3) {
            ++skipped;
            continue;
        }
        std::vector<vec2> poly;
        double wsum = 0;
        for (const vec3& p : c.points) {
            poly.emplace_back(glm::dot(p - base.origin, u), glm::dot(p - base.origin, v));
            wsum += glm::dot(p - base.origin, w);
        }
        planes[std::llround(1000.0 * wsum / double(c.points.size()))].push_back(std::move(poly));
    }
    if (planes.empty())
        throw InputError(source + ": ROI '" + roi.name + "' has no closed planar contours" +
                         (skipped ? " (only " + std::to_string(skipped) + " point or open contours)"
                                  : std::string()));
    std::vector<double> plane_w;
    std::vector<const std::vector<std::vector<vec2>>*> plane_polys;
    for (const auto& [key, polys] : planes) {
        plane_w.push_back(double(key) / 1000.0);
        plane_polys.push_back(&polys);
    }
    std::vector<Box2> plane_boxes;
    for (const auto* polys : plane_polys) {
        Box2 b;
        for (const auto& poly : *polys)
            for (const vec2& q : poly) {
                b.lo = glm::min(b.lo, q);
                b.hi = glm::max(b.hi, q);
            }
        plane_boxes.push_back(b);
    }
    // Beyond this distance from the contours the field is a lower bound of the distance only.
    const double band = 4.0 * std::max({base.spacing.x, base.spacing.y, base.spacing.z});
    const double half_gap =
        plane_w.size() > 1 ? 0.5 * (plane_w.back() - plane_w.front()) / double(plane_w.size() - 1)
                           : 0.5 * base.spacing.z;
    Grid g = base;
    const int s = std::max(1, supersample);
    g.dims = (base.dims - 1) * s + 1;
    g.spacing = base.spacing / double(s);
    Volume out(g, SampleType::float32, source + " field of " + roi.name);
    out.source = source + " (" + roi.name + ")";
    float* field = out.samples<float>();
    const std::size_t per = std::size_t(g.dims.x) * g.dims.y;
    tbb::parallel_for(0, g.dims.z, [&](int k) {
        const double wk = k * g.spacing.z;
        // The neighbouring contour planes, interpolated (shape-based interpolation).
        const auto hi = std::lower_bound(plane_w.begin(), plane_w.end(), wk);
        std::size_t a = 0, b = 0;
        double t = 0.0;
        if (hi == plane_w.begin())
            a = b = 0;
        else if (hi == plane_w.end())
            a = b = plane_w.size() - 1;
        else {
            b = std::size_t(hi - plane_w.begin());
            a = b - 1;
            t = (wk - plane_w[a]) / (plane_w[b] - plane_w[a]);
        }
        // Distance inside the slab from the first to the last plane, widened by half a gap.
        const double cap =
            std::min(wk - (plane_w.front() - half_gap), (plane_w.back() + half_gap) - wk);
        float* slice = field + std::size_t(k) * per;
        if (cap < -band) {
            std::fill(slice, slice + per, float(cap));
            return;
        }
        const Box2& box_a = plane_boxes[a];
        const Box2& box_b = plane_boxes[b];
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i) {
                const vec2 p(i * g.spacing.x, j * g.spacing.y);
                // Far outside both planes' contours the exact distance does not matter: the
                // distance to their bounding boxes (a lower bound, and outside) stands in.
                const double outside = std::min(box_a.distance(p), box_b.distance(p));
                double d;
                if (outside > band) {
                    d = -outside;
                } else {
                    d = polygon_distance(*plane_polys[a], p);
                    if (b != a) d = (1.0 - t) * d + t * polygon_distance(*plane_polys[b], p);
                }
                slice[std::size_t(j) * g.dims.x + i] = float(std::min(d, cap));
            }
    });
    return out;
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

}  // namespace isoink
