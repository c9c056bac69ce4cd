// RT Dose through DCMTK and isoink's checks (frames, offsets, scaling, geometry).
#include "core/error.h"
#include "dicom/dicom_rt.h"
#include "fuzz_input.h"
#include "volume/volume_stats.h"

#include <cstdint>

using namespace isoink;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::limit_memory();
    try {
        DoseInfo info;
        const Volume v = read_rt_dose(fuzz::write_input(data, size, ".dcm"), &info);
        (void)compute_stats(v);
    } catch (const InputError&) {
    }
    return 0;
}
