// Summary statistics of a volume for `isoink info`: range, mean, percentiles.
#pragma once

#include "volume/volume.h"

#include <vector>

namespace isoink {

struct VolumeStats {
    double min = 0.0, max = 0.0, mean = 0.0;
    std::vector<std::pair<double, double>> percentiles;  // (percent, value)
    std::uint64_t percentile_samples = 0;  // how many samples the percentiles were taken from
};

// Min, max and mean over every sample; percentiles (1, 5, 25, 50, 75, 95, 99) exact when the
// volume has at most 2^22 samples, else from an evenly strided subset of that many.
VolumeStats compute_stats(const Volume& volume);

}  // namespace isoink
