#include "dicom/dicom_file.h"

#include "core/error.h"
#include "core/utf8.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcitem.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dcstack.h>
#include <dcmtk/dcmdata/dctag.h>
#include <dcmtk/dcmdata/dcvrds.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <dcmtk/oflog/oflog.h>

#include <algorithm>
#include <cmath>
#include <cstring>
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

// UN elements (an implicit-VR value in an explicit-VR file) re-made with their dictionary VR:
// text VRs from the bytes as they are, binary numbers decoded little-endian (the transfer
// syntax such files are written in). Returns how many were re-made.
std::size_t retype_unknown_vr(DcmFileFormat& file) {
    struct Found {
        DcmItem* parent;
        DcmElement* element;
    };
    std::vector<Found> found;
    DcmStack stack;
    DcmDataset* ds = file.getDataset();
    while (ds->nextObject(stack, OFTrue).good()) {
        DcmObject* o = stack.top();
        if (o->ident() != EVR_UN || stack.card() < 2) continue;
        DcmObject* parent = stack.elem(1);
        if (parent->ident() == EVR_item || parent->ident() == EVR_dataset)
            found.push_back(Found{static_cast<DcmItem*>(parent), static_cast<DcmElement*>(o)});
    }
    std::size_t done = 0;
    for (const Found& f : found) {
        const DcmTag dict(f.element->getTag().getXTag());  // the dictionary's VR
        const DcmEVR vr = dict.getEVR();
        Uint8* bytes = nullptr;
        if (f.element->getUint8Array(bytes).bad()) continue;
        const std::size_t n = f.element->getLength();
        const std::string raw(reinterpret_cast<const char*>(bytes), n);
        DcmElement* made = nullptr;
        if (DcmItem::newDicomElement(made, dict).bad() || !made) continue;
        OFCondition put = EC_IllegalCall;
        const auto le = [&](std::size_t i, int size) {
            std::uint64_t v = 0;
            for (int b = 0; b < size; ++b) v |= std::uint64_t(bytes[i + b]) << (8 * b);
            return v;
        };
        switch (vr) {
            case EVR_US:
                for (std::size_t i = 0; i + 2 <= n; i += 2)
                    put = made->putUint16(Uint16(le(i, 2)), unsigned(i / 2));
                break;
            case EVR_SS:
                for (std::size_t i = 0; i + 2 <= n; i += 2)
                    put = made->putSint16(Sint16(le(i, 2)), unsigned(i / 2));
                break;
            case EVR_UL:
                for (std::size_t i = 0; i + 4 <= n; i += 4)
                    put = made->putUint32(Uint32(le(i, 4)), unsigned(i / 4));
                break;
            case EVR_SL:
                for (std::size_t i = 0; i + 4 <= n; i += 4)
                    put = made->putSint32(Sint32(le(i, 4)), unsigned(i / 4));
                break;
            case EVR_FL:
                for (std::size_t i = 0; i + 4 <= n; i += 4) {
                    const std::uint32_t w = std::uint32_t(le(i, 4));
                    float x;
                    std::memcpy(&x, &w, 4);
                    put = made->putFloat32(x, unsigned(i / 4));
                }
                break;
            case EVR_FD:
                for (std::size_t i = 0; i + 8 <= n; i += 8) {
                    const std::uint64_t w = le(i, 8);
                    double x;
                    std::memcpy(&x, &w, 8);
                    put = made->putFloat64(x, unsigned(i / 8));
                }
                break;
            case EVR_AE:
            case EVR_AS:
            case EVR_CS:
            case EVR_DA:
            case EVR_DS:
            case EVR_DT:
            case EVR_IS:
            case EVR_LO:
            case EVR_LT:
            case EVR_PN:
            case EVR_SH:
            case EVR_ST:
            case EVR_TM:
            case EVR_UI:
            case EVR_UT:
            case EVR_UC:
                put = made->putString(raw.c_str());
                break;
            default:
                break;  // sequences, OB/OW and ambiguous VRs stay as they are
        }
        if (put.bad() || f.parent->insert(made, OFTrue).bad()) {
            delete made;
            continue;
        }
        ++done;
    }
    return done;
}

}  // namespace

DicomFile::DicomFile(const std::string& path, bool headers_only)
    : path_(path), file_(std::make_unique<DcmFileFormat>()) {
    quiet_dcmtk();
    if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": no such file");
    const OFCondition st =
        file_->loadFileUntilTag(path.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                                ERM_autoDetect, headers_only ? DCM_PixelData : DCM_UndefinedTagKey);
    if (st.bad())
        throw InputError(path + ": not a readable DICOM file (" + std::string(st.text()) + ")");
    if (file_->getDataset()->containsUnknownVR()) unknown_vr_ = retype_unknown_vr(*file_) > 0;
    const E_TransferSyntax xfer = file_->getDataset()->getOriginalXfer();
    big_endian_ = DcmXfer(xfer).getByteOrder() == EBO_BigEndian;
    decode_text();
}

void DicomFile::decode_text() {
    OFString declared;
    dataset().findAndGetOFStringArray(DCM_SpecificCharacterSet, declared);
    std::string set = declared.c_str();
    while (!set.empty() && (set.back() == ' ' || set.front() == ' '))
        set.erase(set.back() == ' ' ? set.end() - 1 : set.begin());
    if (set.empty() || set == "ISO_IR 6" || set == "ISO_IR 192") return;
    OFCondition st = file_->convertToUTF8();
    // "ISO 2022 IR 100" alone (a single-byte set with code extensions, its G1 set from the
    // start) is the same text as "ISO_IR 100" until an escape changes it; dcmdata takes only
    // the latter as a first value.
    if (st.bad() && set.rfind("ISO 2022 IR ", 0) == 0 && set.find('\\') == std::string::npos) {
        const std::string plain = "ISO_IR " + set.substr(12);
        dataset().putAndInsertString(DCM_SpecificCharacterSet, plain.c_str());
        st = file_->convertToUTF8();
    }
    if (st.bad())
        warnings_.push_back(path_ + ": its text in Specific Character Set '" + set +
                            "' could not be converted to UTF-8 (" + st.text() +
                            "); what is not UTF-8 is read as Latin-1");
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
    DcmElement* e = nullptr;
    if (const_cast<DcmItem&>(item).findAndGetElement(tag, e).bad() || !e) return std::nullopt;
    std::string out;
    char* raw = nullptr;
    Uint32 length = 0;
    if (e->isaString() && e->getString(raw, length).good()) {
        // The stored text as it is: getOFStringArray normalises value by value, which costs
        // O(values²) on a long Contour Data (1.5 s for a 2 MB structure set).
        if (raw) out.assign(raw, length);
    } else {
        OFString s;
        if (e->getOFStringArray(s).bad()) return std::nullopt;
        out = s.c_str();
    }
    while (!out.empty() && (out.back() == ' ' || out.back() == '\0')) out.pop_back();
    while (!out.empty() && out.front() == ' ') out.erase(out.begin());
    if (!is_utf8(out)) {
        if (!latin1_warned_)
            warnings_.push_back(path_ + ": " + DcmTag(tag).getTagName() +
                                " holds bytes that are not UTF-8 in its character set; read as "
                                "Latin-1");
        latin1_warned_ = true;
        out = latin1_to_utf8(out);
    }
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

bool is_dicom_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    char magic[4] = {};
    f.seekg(128);
    return f.read(magic, 4) && std::string(magic, 4) == "DICM";
}

std::vector<std::string> dicom_files_in(const std::string& folder, bool recursive) {
    namespace fs = std::filesystem;
    if (!fs::is_directory(folder)) throw InputError(folder + ": not a folder");
    std::vector<std::string> out;
    const auto consider = [&](const fs::directory_entry& e) {
        if (e.is_regular_file() && is_dicom_file(e.path().string()))
            out.push_back(e.path().string());
    };
    if (recursive)
        for (const auto& e : fs::recursive_directory_iterator(folder)) consider(e);
    else
        for (const auto& e : fs::directory_iterator(folder)) consider(e);
    std::sort(out.begin(), out.end());
    if (out.empty()) throw InputError(folder + ": holds no DICOM files");
    return out;
}

}  // namespace isoink
