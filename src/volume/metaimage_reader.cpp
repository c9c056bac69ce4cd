// MetaImage (.mha with the samples attached, .mhd naming a data file): the ITK text header,
// parsed here since Debian has no small MetaIO library. World space is LPS, as ITK writes it.
#include "core/error.h"
#include "core/memory.h"
#include "volume/load_volume.h"
#include "volume/raw_samples.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace isoink {
namespace {

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return "";
    const auto b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
}

std::vector<double> numbers(const std::string& path, const std::string& key,
                            const std::string& text, std::size_t count) {
    std::istringstream in(text);
    std::vector<double> v;
    double x;
    while (in >> x) v.push_back(x);
    if (v.size() < count || !in.eof())
        throw InputError(path + ": " + key + " = '" + text + "'; expected " +
                         std::to_string(count) + " numbers");
    return v;
}

bool is_true(const std::string& v) { return v == "True" || v == "true" || v == "1" || v == "TRUE"; }

}  // namespace

// A byte count from the header: a whole number in [0, 2⁶²), checked before the conversion.
static std::uint64_t byte_count(const std::string& path, const char* key, double v) {
    if (!(v >= 0.0 && v < 4.6e18 && v == std::floor(v)))
        throw InputError(path + ": " + key + " = " + std::to_string(v) +
                         "; expected a whole number of bytes ≥ 0 (or -1 for HeaderSize)");
    return std::uint64_t(v);
}

Volume read_metaimage(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open for reading");
    std::map<std::string, std::string> keys;
    std::string line;
    std::uint64_t data_offset = 0;
    bool found_data_key = false;
    int line_count = 0;
    while (std::getline(in, line)) {
        if (++line_count > 200 || line.size() > 4096)
            throw InputError(path +
                             ": no ElementDataFile within the first 200 header lines; "
                             "expected a MetaImage header");
        const auto eq = line.find('=');
        if (eq == std::string::npos) {
            if (trim(line).empty()) continue;
            throw InputError(path + ": header line " + std::to_string(line_count) +
                             " has no '='; expected 'Key = Value'");
        }
        const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
        keys[key] = value;
        if (key == "ElementDataFile") {
            found_data_key = true;
            data_offset = std::uint64_t(in.tellg());
            break;
        }
    }
    if (!found_data_key)
        throw InputError(path + ": no ElementDataFile key; expected a MetaImage header");
    auto get = [&](const std::string& k) -> std::string {
        const auto it = keys.find(k);
        return it == keys.end() ? std::string() : it->second;
    };
    const std::string ndims_text = get("NDims");
    // Compared as a double: a huge NDims must not be converted to int (undefined; found by
    // fuzzing).
    const double ndims_value = ndims_text.empty() ? 0.0 : numbers(path, "NDims", ndims_text, 1)[0];
    const int ndims = ndims_value == 2.0 ? 2 : ndims_value == 3.0 ? 3 : 0;
    if (ndims != 2 && ndims != 3)
        throw InputError(path + ": NDims = '" + ndims_text + "'; expected 3 (or 2)");
    if (!get("ElementNumberOfChannels").empty() && get("ElementNumberOfChannels") != "1")
        throw InputError(path + ": ElementNumberOfChannels = " + get("ElementNumberOfChannels") +
                         "; expected a scalar volume (1)");
    Grid grid;
    const auto dims = numbers(path, "DimSize", get("DimSize"), ndims);
    for (int a = 0; a < ndims; ++a) {
        if (!(dims[a] >= 1 && dims[a] < double(1 << 30) && dims[a] == std::floor(dims[a])))
            throw InputError(path + ": DimSize = '" + get("DimSize") +
                             "'; expected positive integers");
        grid.dims[a] = int(dims[a]);
    }
    if (ndims == 2) grid.dims[2] = 1;
    for (const char* k : {"ElementSpacing", "ElementSize"})
        if (!get(k).empty()) {
            const auto s = numbers(path, k, get(k), ndims);
            for (int a = 0; a < ndims; ++a) grid.spacing[a] = s[a];
            break;
        }
    for (const char* k : {"Offset", "Origin", "Position"})
        if (!get(k).empty()) {
            const auto o = numbers(path, k, get(k), ndims);
            for (int a = 0; a < ndims; ++a) grid.origin[a] = o[a];
            break;
        }
    for (const char* k : {"TransformMatrix", "Rotation", "Orientation"})
        if (!get(k).empty()) {
            const auto m = numbers(path, k, get(k), std::size_t(ndims * ndims));
            // Row-major in the file; each row is the world direction of one index axis.
            for (int a = 0; a < ndims; ++a)
                for (int c = 0; c < ndims; ++c) grid.direction[a][c] = m[a * ndims + c];
            break;
        }
    check_grid(grid, path);
    SampleType type;
    std::string et = get("ElementType");
    if (et.rfind("MET_", 0) == 0) et = et.substr(4);
    static const std::map<std::string, SampleType> met = {
        {"UCHAR", SampleType::uint8},   {"CHAR", SampleType::int8},
        {"USHORT", SampleType::uint16}, {"SHORT", SampleType::int16},
        {"UINT", SampleType::uint32},   {"INT", SampleType::int32},
        {"ULONG", SampleType::uint32},  {"LONG", SampleType::int32},
        {"FLOAT", SampleType::float32}, {"DOUBLE", SampleType::float64}};
    const auto t = met.find(et);
    if (t == met.end())
        throw InputError(
            path + ": ElementType = '" + get("ElementType") +
            "'; expected MET_UCHAR, MET_CHAR, MET_(U)SHORT, MET_(U)INT, MET_FLOAT or MET_DOUBLE");
    type = t->second;
    const bool big = is_true(get("BinaryDataByteOrderMSB")) || is_true(get("ElementByteOrderMSB"));
    const bool compressed = is_true(get("CompressedData"));
    std::string data_file = get("ElementDataFile");
    if (data_file == "LIST" || data_file.find('%') != std::string::npos)
        throw InputError(path + ": ElementDataFile = " + data_file +
                         "; slice lists are not supported, expected LOCAL or one file name");
    std::string data_path = path;
    if (data_file != "LOCAL") {
        data_path = (std::filesystem::path(path).parent_path() / data_file).string();
        data_offset = 0;
    }
    const std::uint64_t needed = grid.byte_count(type, path);
    check_allocation(needed, path);
    if (!get("HeaderSize").empty()) {
        const double hs = numbers(path, "HeaderSize", get("HeaderSize"), 1)[0];
        if (hs == -1) {
            const std::uint64_t size = file_size_or_throw(data_path);
            if (size < needed)
                throw InputError(data_path + ": holds " + std::to_string(size) +
                                 " bytes; expected at least " + std::to_string(needed));
            data_offset = size - needed;
        } else {
            data_offset += byte_count(path, "HeaderSize", hs);
        }
    }
    Volume volume(grid, type, path);
    volume.source = path;
    if (compressed) {
        const std::string cds = get("CompressedDataSize");
        const std::uint64_t cbytes =
            cds.empty() ? 0
                        : byte_count(path, "CompressedDataSize",
                                     numbers(path, "CompressedDataSize", cds, 1)[0]);
        read_compressed_samples(data_path, data_offset, cbytes, big, volume);
    } else {
        read_raw_samples(data_path, data_offset, big, volume);
    }
    return volume;
}

}  // namespace isoink
