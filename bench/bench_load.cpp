// Loading, stage by stage, for each file named: the read into memory (load_volume: header,
// samples, byte order, the NaN check), the macrocells, and `isoink info`'s statistics; medians
// of REPS runs, MB/s of samples. bench/load_vs_numpy.py runs it beside numpy.fromfile.
// Usage: isoink_bench_load REPS FILE...
#include "bench_timing.h"
#include "volume/load_volume.h"
#include "volume/macrocells.h"
#include "volume/volume_stats.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using namespace isoink;

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s REPS FILE...\n", argv[0]);
        return 2;
    }
    const int reps = std::max(1, std::atoi(argv[1]));
    std::printf(
        "| file | MB of samples | load ms | load MB/s | macrocells ms | statistics ms |\n"
        "|---|---|---|---|---|---|\n");
    for (int a = 2; a < argc; ++a) {
        const std::string path = argv[a];
        std::vector<double> load, blocks, stats;
        double mb = 0.0;
        for (int r = 0; r < reps; ++r) {
            Volume v;
            load.push_back(bench::seconds([&] { v = load_volume(path); }));
            mb = double(v.byte_count()) / 1e6;
            blocks.push_back(bench::seconds([&] { const Macrocells m(v); }));
            stats.push_back(bench::seconds([&] { (void)compute_stats(v); }));
        }
        std::printf("| %s | %.1f | %.1f | %.0f | %.1f | %.1f |\n",
                    std::filesystem::path(path).filename().c_str(), mb, 1e3 * bench::median(load),
                    mb / bench::median(load), 1e3 * bench::median(blocks),
                    1e3 * bench::median(stats));
        std::fflush(stdout);
    }
    return 0;
}
