// One volume reader per binary (ISOINK_FUZZ_FORMAT_*): NRRD (Teem), MetaImage, NIfTI-1
// (nifticlib), or headerless raw, whose layout the input's first 8 bytes choose.
#include "core/error.h"
#include "fuzz_input.h"
#include "volume/load_volume.h"
#include "volume/volume_stats.h"

#include <cstdint>

using namespace isoink;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::limit_memory();
    try {
#if defined(ISOINK_FUZZ_FORMAT_nrrd)
        const Volume v = load_volume(fuzz::write_input(data, size, ".nrrd"));
#elif defined(ISOINK_FUZZ_FORMAT_metaimage)
        const Volume v = load_volume(fuzz::write_input(data, size, ".mha"));
#elif defined(ISOINK_FUZZ_FORMAT_nifti)
        const Volume v = load_volume(fuzz::write_input(data, size, ".nii"));
#else
        if (size < 8) return 0;
        LoadOptions o;
        RawLayout r;
        r.dims = ivec3(1 + data[0] % 40, 1 + data[1] % 40, 1 + data[2] % 40);
        const SampleType types[] = {SampleType::uint8,   SampleType::int8,   SampleType::uint16,
                                    SampleType::int16,   SampleType::uint32, SampleType::int32,
                                    SampleType::float32, SampleType::float64};
        r.type = types[data[3] % 8];
        r.big_endian = data[4] & 1;
        r.header_bytes = data[5] % 16;
        r.spacing = vec3(0.25 + data[6] % 8, 1.0, 0.5 + data[7] % 4);
        o.raw = r;
        o.nan.replace = (data[4] & 2) != 0;
        const Volume v = load_volume(fuzz::write_input(data + 8, size - 8, ".raw"), o);
#endif
        // Whatever loads must describe itself without trouble.
        (void)compute_stats(v);
    } catch (const InputError&) {
    }
    return 0;
}
