// The native sample types a volume keeps, with names and sizes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace isoink {

enum class SampleType { uint8, int8, uint16, int16, uint32, int32, float32, float64 };

std::size_t sample_size(SampleType type);
const char* sample_type_name(SampleType type);  // "uint8", ..., "float64"
bool is_floating(SampleType type);
// Accepts the names above and common aliases (uchar, short, float, double, ...).
// Returns false when the text names no type.
bool parse_sample_type(const std::string& text, SampleType& type);

// Calls f(static_cast<const T*>(nullptr)) with T the C++ type of `type`: a switch done once,
// outside hot loops, so the loop itself is compiled per type.
template <class F>
decltype(auto) dispatch_sample_type(SampleType type, F&& f) {
    switch (type) {
        case SampleType::uint8:
            return f(static_cast<const std::uint8_t*>(nullptr));
        case SampleType::int8:
            return f(static_cast<const std::int8_t*>(nullptr));
        case SampleType::uint16:
            return f(static_cast<const std::uint16_t*>(nullptr));
        case SampleType::int16:
            return f(static_cast<const std::int16_t*>(nullptr));
        case SampleType::uint32:
            return f(static_cast<const std::uint32_t*>(nullptr));
        case SampleType::int32:
            return f(static_cast<const std::int32_t*>(nullptr));
        case SampleType::float32:
            return f(static_cast<const float*>(nullptr));
        case SampleType::float64:
            break;
    }
    return f(static_cast<const double*>(nullptr));
}

}  // namespace isoink
