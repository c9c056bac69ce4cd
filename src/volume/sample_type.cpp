#include "volume/sample_type.h"

#include <algorithm>
#include <cctype>

namespace isoink {

std::size_t sample_size(SampleType type) {
    switch (type) {
        case SampleType::uint8:
        case SampleType::int8:
            return 1;
        case SampleType::uint16:
        case SampleType::int16:
            return 2;
        case SampleType::uint32:
        case SampleType::int32:
        case SampleType::float32:
            return 4;
        case SampleType::float64:
            return 8;
    }
    return 8;
}

const char* sample_type_name(SampleType type) {
    switch (type) {
        case SampleType::uint8:
            return "uint8";
        case SampleType::int8:
            return "int8";
        case SampleType::uint16:
            return "uint16";
        case SampleType::int16:
            return "int16";
        case SampleType::uint32:
            return "uint32";
        case SampleType::int32:
            return "int32";
        case SampleType::float32:
            return "float32";
        case SampleType::float64:
            return "float64";
    }
    return "?";
}

bool is_floating(SampleType type) {
    return type == SampleType::float32 || type == SampleType::float64;
}

bool parse_sample_type(const std::string& text, SampleType& type) {
    std::string t = text;
    std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
    struct Name {
        const char* name;
        SampleType type;
    };
    static const Name names[] = {
        {"uint8", SampleType::uint8},
        {"uchar", SampleType::uint8},
        {"unsigned char", SampleType::uint8},
        {"int8", SampleType::int8},
        {"char", SampleType::int8},
        {"signed char", SampleType::int8},
        {"uint16", SampleType::uint16},
        {"ushort", SampleType::uint16},
        {"unsigned short", SampleType::uint16},
        {"int16", SampleType::int16},
        {"short", SampleType::int16},
        {"uint32", SampleType::uint32},
        {"uint", SampleType::uint32},
        {"unsigned int", SampleType::uint32},
        {"int32", SampleType::int32},
        {"int", SampleType::int32},
        {"float32", SampleType::float32},
        {"float", SampleType::float32},
        {"float64", SampleType::float64},
        {"double", SampleType::float64},
    };
    for (const Name& n : names)
        if (t == n.name) {
            type = n.type;
            return true;
        }
    return false;
}

}  // namespace isoink
