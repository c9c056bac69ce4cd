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

// Min, max and mean over every sample; percentiles (1, 5, 25, 50, 75, 95, 99) exact over every
// sample (the sample of rank round(p/100 · (n − 1)) in ascending order) in O(n): a histogram for
// 8- and 16-bit samples; for wider ones a histogram of the top 16 bits of an order-preserving key,
// then selection among the samples of the bins that hold the ranks (checked against the memory
// limit). In parallel, and the same answer at any thread count.
VolumeStats compute_stats(const Volume& volume);

}  // namespace isoink
