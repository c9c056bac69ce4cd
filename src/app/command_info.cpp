// `isoink info FILE`: what a volume holds and where it sits in the world.
#include <cstdio>
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "app/json_reader.h"
#include "volume/load_volume.h"
#include "volume/volume_stats.h"

namespace isoink {
namespace {

struct InfoArgs {
    std::string file;
    bool json_out = false;
    bool allow_nan = false;
};

void run_info(const InfoArgs& a) {
    LoadOptions options;
    if (a.allow_nan) {
        options.nan.replace = true;
        options.nan.replacement = 0.0;
    }
    const Volume v = load_volume(a.file, options);
    const Grid& g = v.grid();
    const VolumeStats st = compute_stats(v);
    const Box b = g.world_bounds();
    if (a.json_out) {
        json j = {{"file", a.file},
                  {"dims", {g.dims.x, g.dims.y, g.dims.z}},
                  {"type", sample_type_name(v.type())},
                  {"spacing_mm", {g.spacing.x, g.spacing.y, g.spacing.z}},
                  {"origin_mm", {g.origin.x, g.origin.y, g.origin.z}},
                  {"direction", {{g.direction[0].x, g.direction[0].y, g.direction[0].z},
                                 {g.direction[1].x, g.direction[1].y, g.direction[1].z},
                                 {g.direction[2].x, g.direction[2].y, g.direction[2].z}}},
                  {"bounds_mm", {{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}}},
                  {"min", st.min}, {"max", st.max}, {"mean", st.mean}};
        for (const auto& [p, val] : st.percentiles) j["percentiles"][std::to_string(int(p))] = val;
        std::cout << j.dump(2) << "\n";
        return;
    }
    std::printf("file       %s\n", a.file.c_str());
    std::printf("dims       %d x %d x %d  (%s, %.1f MiB)\n", g.dims.x, g.dims.y, g.dims.z,
                sample_type_name(v.type()), double(v.byte_count()) / (1 << 20));
    std::printf("spacing    %g x %g x %g mm\n", g.spacing.x, g.spacing.y, g.spacing.z);
    std::printf("origin     (%g, %g, %g) mm\n", g.origin.x, g.origin.y, g.origin.z);
    for (int a2 = 0; a2 < 3; ++a2)
        std::printf("axis %c     (%+.6f, %+.6f, %+.6f)\n", "ijk"[a2], g.direction[a2].x, g.direction[a2].y,
                    g.direction[a2].z);
    std::printf("bounds     (%g, %g, %g) .. (%g, %g, %g) mm\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
    std::printf("range      %g .. %g   mean %g\n", st.min, st.max, st.mean);
    std::printf("percentile");
    for (const auto& [p, val] : st.percentiles) std::printf("  %g%%: %g", p, val);
    std::printf("\n");
}

}  // namespace

void add_info_command(CLI::App& root) {
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd = root.add_subcommand("info", "Describe a volume: grid, placement, type, range, percentiles");
    cmd->add_option("file", args->file, "Volume file (.nrrd .nhdr .nii .nii.gz .mha .mhd)")->required();
    cmd->add_flag("--json", args->json_out, "Print JSON instead of text");
    cmd->add_flag("--allow-nan", args->allow_nan, "Count NaN/Inf samples as 0 instead of refusing the file");
    cmd->callback([args] { run_info(*args); });
}

}  // namespace isoink
