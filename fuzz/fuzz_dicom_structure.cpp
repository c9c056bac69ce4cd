// RT Structure Sets: the reader, then every ROI sampled as a signed-distance field on a small
// grid (the polygon rasterisation and the interpolation between planes see the fuzzed points).
#include "core/error.h"
#include "dicom/dicom_rt.h"
#include "fuzz_input.h"

#include <cstdint>

using namespace isoink;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::limit_memory();
    try {
        const StructureSet s = read_structure_set(fuzz::write_input(data, size, ".dcm"));
        Grid g;
        g.dims = ivec3(12, 12, 10);
        g.spacing = vec3(4.0, 4.0, 3.0);
        g.origin = vec3(-24.0, -24.0, -15.0);
        for (const Roi& roi : s.rois) {
            try {
                (void)structure_field(roi, g, 1, "fuzz");
            } catch (const InputError&) {
            }
        }
    } catch (const InputError&) {
    }
    return 0;
}
