// The NIfTI-1 datatype codes of isoink's sample types: one table, read by the NIfTI reader and
// the writer alike.
#pragma once

#include "volume/sample_type.h"

#include <nifti1.h>

#include <array>
#include <utility>

namespace isoink {

inline constexpr std::array<std::pair<int, SampleType>, 8> nifti_sample_types = {{
    {DT_UINT8, SampleType::uint8},
    {DT_INT8, SampleType::int8},
    {DT_UINT16, SampleType::uint16},
    {DT_INT16, SampleType::int16},
    {DT_UINT32, SampleType::uint32},
    {DT_INT32, SampleType::int32},
    {DT_FLOAT32, SampleType::float32},
    {DT_FLOAT64, SampleType::float64},
}};

}  // namespace isoink
