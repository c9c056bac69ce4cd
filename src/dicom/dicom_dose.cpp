// RT Dose and CT series through dcmdata.
#include "core/error.h"
#include "core/memory.h"
#include "dicom/dicom_file.h"
#include "dicom/dicom_rt.h"
#include "volume/load_volume.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcitem.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace isoink {
namespace {

// Row and column directions, spacings and position of one image plane.
struct Plane {
    vec3 row, col, position;
    double row_spacing, col_spacing;  // between rows (along col), between columns (along row)
    int rows, columns;
};

Plane read_plane(const DicomFile& f) {
    DcmItem& ds = f.dataset();
    Plane p;
    const auto iop = f.numbers(ds, DCM_ImageOrientationPatient, "Image Orientation (Patient)", 6);
    const auto ipp = f.numbers(ds, DCM_ImagePositionPatient, "Image Position (Patient)", 3);
    const auto ps = f.numbers(ds, DCM_PixelSpacing, "Pixel Spacing", 2);
    p.row = vec3(iop[0], iop[1], iop[2]);
    p.col = vec3(iop[3], iop[4], iop[5]);
    if (std::abs(glm::length(p.row) - 1) > 1e-3 || std::abs(glm::length(p.col) - 1) > 1e-3 ||
        std::abs(glm::dot(p.row, p.col)) > 1e-3)
        f.fail("Image Orientation (Patient) is not two orthonormal directions");
    p.row = glm::normalize(p.row);
    p.col = glm::normalize(p.col);
    p.position = vec3(ipp[0], ipp[1], ipp[2]);
    p.row_spacing = ps[0];
    p.col_spacing = ps[1];
    if (!(ps[0] > 0 && ps[1] > 0)) f.fail("Pixel Spacing must be positive");
    const auto rows = f.numbers(ds, DCM_Rows, "Rows", 1),
               cols = f.numbers(ds, DCM_Columns, "Columns", 1);
    p.rows = int(rows[0]);
    p.columns = int(cols[0]);
    if (p.rows < 1 || p.columns < 1 || p.rows > 65535 || p.columns > 65535)
        f.fail("Rows/Columns out of range");
    return p;
}

// The stored samples of a frame block as doubles: 8/16/32-bit, signed or not.
std::vector<double> read_samples(DicomFile& f, std::size_t count) {
    DcmItem& ds = f.dataset();
    const int bits = int(f.numbers(ds, DCM_BitsAllocated, "Bits Allocated", 1)[0]);
    const bool is_signed =
        f.numbers(ds, DCM_PixelRepresentation, "Pixel Representation", 1, false).size() &&
        f.numbers(ds, DCM_PixelRepresentation, "Pixel Representation", 1)[0] == 1;
    if (bits != 16 && bits != 32)
        f.fail("Bits Allocated is " + std::to_string(bits) + "; expected 16 or 32");
    f.decode_pixels();
    const Uint16* words = nullptr;
    unsigned long n = 0;
    if (ds.findAndGetUint16Array(DCM_PixelData, words, &n).bad() || !words)
        f.fail("has no Pixel Data");
    const std::size_t per = bits / 16;
    if (n < count * per)
        f.fail("Pixel Data holds " + std::to_string(n * 2) + " bytes; expected " +
               std::to_string(count * per * 2) + " (truncated?)");
    std::vector<double> out(count);
    for (std::size_t i = 0; i < count; ++i) {
        if (bits == 16) {
            out[i] = is_signed ? double(std::int16_t(words[i])) : double(words[i]);
        } else {
            // dcmdata swaps OW data as 16-bit words, so a big-endian file's 32-bit samples come
            // back with their halves exchanged.
            const std::uint32_t lo = words[2 * i + (f.was_big_endian() ? 1 : 0)];
            const std::uint32_t hi = words[2 * i + (f.was_big_endian() ? 0 : 1)];
            const std::uint32_t v = lo | (hi << 16);
            out[i] = is_signed ? double(std::int32_t(v)) : double(v);
        }
    }
    return out;
}

}  // namespace

Volume read_rt_dose(const std::string& path, DoseInfo* info) {
    DicomFile f(path);
    DcmItem& ds = f.dataset();
    const std::string modality = f.modality();
    if (modality != "RTDOSE")
        f.fail("is a " + (modality.empty() ? std::string("file with no Modality") : modality) +
               " object; expected RTDOSE");
    DoseInfo d;
    d.transfer_syntax = f.transfer_syntax();
    d.units = f.text(ds, DCM_DoseUnits).value_or("");
    d.type = f.text(ds, DCM_DoseType).value_or("");
    d.summation = f.text(ds, DCM_DoseSummationType).value_or("");
    if (d.units != "GY" && d.units != "RELATIVE")
        f.fail("Dose Units is '" + d.units + "'; expected GY or RELATIVE");
    d.scaling = f.numbers(ds, DCM_DoseGridScaling, "Dose Grid Scaling", 1)[0];
    if (!(d.scaling > 0)) f.fail("Dose Grid Scaling must be positive");
    const Plane p = read_plane(f);
    const auto frames_v = f.numbers(ds, DCM_NumberOfFrames, "Number of Frames", 1, false);
    const int frames = frames_v.empty() ? 1 : int(frames_v[0]);
    std::vector<double> offsets =
        frames > 1 ? f.numbers(ds, DCM_GridFrameOffsetVector, "Grid Frame Offset Vector", 0)
                   : std::vector<double>{0.0};
    if (int(offsets.size()) != frames)
        f.fail("Grid Frame Offset Vector has " + std::to_string(offsets.size()) + " values for " +
               std::to_string(frames) + " frames");
    const vec3 normal = glm::cross(p.row, p.col);
    if (offsets[0] != 0.0) {
        // Absolute offsets give each plane's position along the normal; make them relative.
        d.absolute_offsets = true;
        const double first = offsets[0];
        for (double& o : offsets) o -= first;
        if (std::abs(first - glm::dot(p.position, normal)) > 1e-3 * std::max(1.0, std::abs(first)))
            f.fail("Grid Frame Offset Vector starts at " + std::to_string(first) +
                   ", which is neither 0 (relative) nor the first plane's position (absolute)");
    }
    double step = frames > 1 ? (offsets.back() - offsets.front()) / (frames - 1) : 1.0;
    for (int k = 1; k < frames; ++k)
        if (std::abs(offsets[k] - k * step) > 1e-3 * std::abs(step) + 1e-4)
            f.fail("Grid Frame Offset Vector is unevenly spaced (plane " + std::to_string(k) +
                   " at " + std::to_string(offsets[k]) + " mm, expected " +
                   std::to_string(k * step) + "); resampling such grids is not supported");
    if (frames > 1 && step == 0.0) f.fail("Grid Frame Offset Vector has zero spacing");
    Grid g;
    g.dims = ivec3(p.columns, p.rows, frames);
    g.spacing = vec3(p.col_spacing, p.row_spacing, std::abs(step));
    g.direction = mat3(p.row, p.col, step < 0 ? -normal : normal);
    g.origin = p.position;
    check_grid(g, path);
    const std::size_t count = std::size_t(g.voxel_count());
    check_allocation(count * 12, path);  // the samples as read and as float32
    const std::vector<double> raw = read_samples(f, count);
    Volume v(g, SampleType::float32, path);
    v.source = path;
    float* s = v.samples<float>();
    d.raw_min = *std::min_element(raw.begin(), raw.end());
    d.raw_max = *std::max_element(raw.begin(), raw.end());
    for (std::size_t i = 0; i < count; ++i) s[i] = float(raw[i] * d.scaling);
    if (info) *info = d;
    return v;
}

Volume read_ct_series(const std::string& folder, CtInfo* info, const std::string& series) {
    struct Slice {
        std::unique_ptr<DicomFile> file;
        Plane plane;
        double along;
    };
    std::vector<Slice> slices;
    std::map<std::string, int> series_count;  // SeriesInstanceUID → slices
    for (const std::string& path : dicom_files_in(folder)) {
        auto f = std::make_unique<DicomFile>(path);
        if (f->modality() != "CT") continue;  // a series folder may hold other objects
        const std::string uid = f->text(f->dataset(), DCM_SeriesInstanceUID).value_or("");
        ++series_count[uid];
        if (!series.empty() && uid != series) continue;
        const Plane p = read_plane(*f);
        slices.push_back(Slice{std::move(f), p, 0.0});
    }
    std::string listed;
    for (const auto& [uid, n] : series_count)
        listed += (listed.empty() ? "" : ", ") + (uid.empty() ? "(no UID)" : uid) + " (" +
                  std::to_string(n) + " slices)";
    if (slices.empty())
        throw InputError(folder + (series.empty()
                                       ? ": holds no CT images"
                                       : ": holds no CT images of series " + series +
                                             (listed.empty() ? "" : "; it holds " + listed)));
    if (series.empty() && series_count.size() > 1)
        throw InputError(folder + ": holds " + std::to_string(series_count.size()) +
                         " CT series: " + listed + "; give \"series\" (its Series Instance UID)");
    const Plane& first = slices[0].plane;
    const vec3 normal = glm::cross(first.row, first.col);
    for (Slice& s : slices) {
        const Plane& p = s.plane;
        if (p.rows != first.rows || p.columns != first.columns ||
            glm::length(p.row - first.row) > 1e-4 || glm::length(p.col - first.col) > 1e-4 ||
            std::abs(p.row_spacing - first.row_spacing) > 1e-4 ||
            std::abs(p.col_spacing - first.col_spacing) > 1e-4)
            s.file->fail("differs in size, orientation or spacing from the rest of the series in " +
                         folder);
        s.along = glm::dot(p.position, normal);
    }
    // Sorted by position along the normal, not by file name.
    std::sort(slices.begin(), slices.end(),
              [](const Slice& a, const Slice& b) { return a.along < b.along; });
    const std::size_t n = slices.size();
    const double step = n > 1 ? (slices.back().along - slices.front().along) / double(n - 1) : 1.0;
    for (std::size_t k = 1; k < n; ++k)
        if (std::abs(slices[k].along - slices[0].along - double(k) * step) >
            1e-2 * std::abs(step) + 1e-3)
            slices[k].file->fail("breaks the even slice spacing of the series (" +
                                 std::to_string(step) +
                                 " mm); missing slices are not interpolated");
    if (n > 1 && !(step > 0)) throw InputError(folder + ": two CT slices share a position");
    // Each slice carries its own rescale; all must be integral to keep int16.
    std::vector<double> slopes(n), intercepts(n);
    bool integral = true;
    for (std::size_t k = 0; k < n; ++k) {
        DicomFile& f = *slices[k].file;
        const auto sl = f.numbers(f.dataset(), DCM_RescaleSlope, "Rescale Slope", 1, false);
        const auto in = f.numbers(f.dataset(), DCM_RescaleIntercept, "Rescale Intercept", 1, false);
        slopes[k] = sl.empty() ? 1.0 : sl[0];
        intercepts[k] = in.empty() ? 0.0 : in[0];
        integral &= slopes[k] == 1.0 && intercepts[k] == std::floor(intercepts[k]);
    }
    Grid g;
    g.dims = ivec3(first.columns, first.rows, int(n));
    g.spacing = vec3(first.col_spacing, first.row_spacing, n > 1 ? step : 1.0);
    g.direction = mat3(first.row, first.col, normal);
    g.origin = slices[0].plane.position;
    check_grid(g, folder);
    Volume v(g, integral ? SampleType::int16 : SampleType::float32, folder);
    v.source = folder;
    const std::size_t per = std::size_t(first.rows) * first.columns;
    for (std::size_t k = 0; k < n; ++k) {
        const std::vector<double> raw = read_samples(*slices[k].file, per);
        for (std::size_t i = 0; i < per; ++i) {
            const double hu = raw[i] * slopes[k] + intercepts[k];
            if (integral)
                v.samples<std::int16_t>()[k * per + i] =
                    std::int16_t(std::clamp(hu, -32768.0, 32767.0));
            else
                v.samples<float>()[k * per + i] = float(hu);
        }
    }
    if (info) *info = CtInfo{n, slopes[0], intercepts[0]};
    return v;
}

}  // namespace isoink
