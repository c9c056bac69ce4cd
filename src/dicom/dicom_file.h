// One DICOM file read leniently through DCMTK's dcmdata: any transfer syntax (encapsulated RLE
// and deflated data are decoded to explicit little endian first), with accessors that name the
// file and the attribute in their errors. The RT helpers of dcmrt refuse files that omit
// attributes real planning systems often leave out, so isoink reads the attributes itself.
#pragma once

#include "core/math.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

class DcmFileFormat;
class DcmItem;
class DcmTagKey;

namespace isoink {

class DicomFile {
public:
    // Throws InputError when the file is not DICOM (or is truncated). `headers_only` stops
    // before Pixel Data. Elements of VR UN (what some converters write when they turn
    // implicit-VR data into explicit-VR files) are re-made with the data dictionary's VR, so
    // UN-encoded attributes read as what they are (sequences stored as UN are left alone).
    explicit DicomFile(const std::string& path, bool headers_only = false);
    ~DicomFile();

    const std::string& path() const { return path_; }
    std::string modality() const;
    std::string transfer_syntax() const;  // the file's own, by name
    bool was_big_endian() const { return big_endian_; }
    bool had_unknown_vr() const { return unknown_vr_; }
    DcmItem& dataset() const;

    // Converts encapsulated pixel data to native little endian; throws InputError on failure.
    void decode_pixels();

    // An attribute's value, trimmed, always in UTF-8: text in a Specific Character Set other
    // than the default repertoire is converted when the file is read (DCMTK through iconv: the
    // ISO 8859 family, ISO 2022 code extensions, GB18030, …); text that still is not UTF-8
    // (an unknown set, or 8-bit bytes in a file that declares none) is read as Latin-1 and a
    // warning says so.
    std::optional<std::string> text(const DcmItem& item, const DcmTagKey& tag) const;
    // What reading the file's text had to guess, each naming the file (for reports).
    const std::vector<std::string>& warnings() const { return warnings_; }
    std::vector<double> numbers(const DcmItem& item, const DcmTagKey& tag, const char* name,
                                std::size_t count,
                                bool required = true) const;  // exactly `count` (0: any number ≥ 1)
    [[noreturn]] void fail(const std::string& what) const;

private:
    std::string path_;
    std::unique_ptr<DcmFileFormat> file_;
    void decode_text();
    bool big_endian_ = false, unknown_vr_ = false;
    mutable bool latin1_warned_ = false;
    mutable std::vector<std::string> warnings_;
};

// Whether the file is DICOM Part 10 ("DICM" at byte 128).
bool is_dicom_file(const std::string& path);

// The DICOM files in a folder (not recursive, or recursive), sorted by path; throws InputError
// when none.
std::vector<std::string> dicom_files_in(const std::string& folder, bool recursive = false);

}  // namespace isoink
