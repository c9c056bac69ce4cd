#include "volume/dicom_file.h"

#include "core/error.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dcvrds.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <dcmtk/oflog/oflog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace isoink {
namespace {

// DCMTK logs warnings to stderr by default; isoink reports what matters itself.
void quiet_dcmtk() {
    static const bool done = [] {
        OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
        DcmRLEDecoderRegistration::registerCodecs();
        return true;
    }();
    (void)done;
}

}  // namespace

DicomFile::DicomFile(const std::string& path)
    : path_(path), file_(std::make_unique<DcmFileFormat>()) {
    quiet_dcmtk();
    if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": no such file");
    const OFCondition st = file_->loadFile(path.c_str());
    if (st.bad())
        throw InputError(path + ": not a readable DICOM file (" + std::string(st.text()) + ")");
    const E_TransferSyntax xfer = file_->getDataset()->getOriginalXfer();
    big_endian_ = DcmXfer(xfer).getByteOrder() == EBO_BigEndian;
}

DicomFile::~DicomFile() = default;

DcmItem& DicomFile::dataset() const { return *file_->getDataset(); }

std::string DicomFile::modality() const { return text(dataset(), DCM_Modality).value_or(""); }

std::string DicomFile::transfer_syntax() const {
    return DcmXfer(file_->getDataset()->getOriginalXfer()).getXferName();
}

void DicomFile::decode_pixels() {
    DcmDataset* ds = file_->getDataset();
    const OFCondition st = ds->chooseRepresentation(EXS_LittleEndianExplicit, nullptr);
    if (st.bad() || !ds->canWriteXfer(EXS_LittleEndianExplicit))
        fail("cannot decode the pixel data of transfer syntax " + transfer_syntax() + " (" +
             st.text() + ")");
}

std::optional<std::string> DicomFile::text(const DcmItem& item, const DcmTagKey& tag) const {
    OFString s;
    if (const_cast<DcmItem&>(item).findAndGetOFStringArray(tag, s).bad()) return std::nullopt;
    std::string out(s.c_str());
    while (!out.empty() && (out.back() == ' ' || out.back() == '\0')) out.pop_back();
    while (!out.empty() && out.front() == ' ') out.erase(out.begin());
    return out;
}

std::vector<double> DicomFile::numbers(const DcmItem& item, const DcmTagKey& tag, const char* name,
                                       std::size_t count, bool required) const {
    const auto t = text(item, tag);
    if (!t || t->empty()) {
        if (!required) return {};
        fail(std::string("has no ") + name);
    }
    std::vector<double> v;
    std::stringstream ss(*t);
    std::string part;
    while (std::getline(ss, part, '\\')) {
        char* end = nullptr;
        const double x = std::strtod(part.c_str(), &end);
        if (end == part.c_str() || !std::isfinite(x))
            fail(std::string(name) + " holds '" + *t + "'; expected numbers");
        v.push_back(x);
    }
    if ((count && v.size() != count) || v.empty())
        fail(std::string(name) + " holds " + std::to_string(v.size()) + " values; expected " +
             (count ? std::to_string(count) : std::string("at least one")));
    return v;
}

void DicomFile::fail(const std::string& what) const { throw InputError(path_ + ": " + what); }

std::vector<std::string> dicom_files_in(const std::string& folder) {
    namespace fs = std::filesystem;
    if (!fs::is_directory(folder)) throw InputError(folder + ": not a folder");
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(folder)) {
        if (!e.is_regular_file()) continue;
        // DICOM Part 10 files carry "DICM" at byte 128.
        std::ifstream f(e.path(), std::ios::binary);
        char magic[4] = {};
        f.seekg(128);
        if (f.read(magic, 4) && std::string(magic, 4) == "DICM") out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
    if (out.empty()) throw InputError(folder + ": holds no DICOM files");
    return out;
}

}  // namespace isoink
