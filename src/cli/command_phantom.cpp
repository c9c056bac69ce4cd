// `isoink phantom NAME -o FILE.nrrd`: the synthetic volumes with known answers, written as NRRD.
#include "cli/commands.h"
#include "core/error.h"
#include "volume/load_volume.h"
#include "volume/phantoms.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>

namespace isoink {
namespace {

struct PhantomArgs {
    std::string name, output, target_output, type = "float32";
    double scale = 1.0;
    std::vector<std::string> params;
    bool raw = false, list = false;
    CommonFlags common;
};

// Stores round(value · scale) in `type`, clamped to its range (float types are not rounded).
Volume convert(Volume v, SampleType type, double scale) {
    if (type == SampleType::float32 && scale == 1.0) return v;
    Volume out(v.grid(), type, v.source);
    out.source = v.source;
    const float* in = v.samples<float>();
    dispatch_sample_type(type, [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        T* o = out.samples<T>();
        for (std::uint64_t i = 0; i < v.grid().voxel_count(); ++i) {
            double x = double(in[i]) * scale;
            if constexpr (std::is_integral_v<T>)
                x = std::clamp(std::round(x), double(std::numeric_limits<T>::lowest()),
                               double(std::numeric_limits<T>::max()));
            o[i] = T(x);
        }
        return 0;
    });
    return out;
}

void run_phantom(const PhantomArgs& a) {
    const ThreadLimit limit(a.common.threads);
    if (a.list || a.name.empty()) {
        for (const PhantomInfo& p : phantom_catalogue()) {
            std::printf("%-15s %s\n   ", p.name, p.summary);
            for (const auto& [k, v] : p.defaults) std::printf(" %s=%g", k, v);
            std::printf("   (isovalue %g)\n", p.suggested_isovalue);
        }
        return;
    }
    if (a.output.empty()) throw UsageError("phantom: expected -o FILE.nrrd");
    PhantomParams params;
    for (const std::string& kv : a.params) {
        const auto eq = kv.find('=');
        char* end = nullptr;
        const double v = eq == std::string::npos ? 0.0 : std::strtod(kv.c_str() + eq + 1, &end);
        if (eq == std::string::npos || end == kv.c_str() + eq + 1 || *end != '\0')
            throw UsageError("phantom: -p " + kv + ": expected name=number");
        params[kv.substr(0, eq)] = v;
    }
    SampleType type;
    if (!parse_sample_type(a.type, type))
        throw UsageError(
            "phantom: --type " + a.type +
            ": expected uint8, int8, uint16, int16, uint32, int32, float32 or float64");
    NrrdWriteOptions w;
    w.gzip = !a.raw;
    const Volume v = convert(make_phantom(a.name, params), type, a.scale);
    write_nrrd(v, a.output, w);
    std::printf("%s\n", a.output.c_str());
    if (a.name == "dose") {
        // The plan's target goes beside the dose, on the same grid.
        std::string target = a.target_output;
        if (target.empty()) {
            const std::filesystem::path p(a.output);
            target = (p.parent_path() / (p.stem().string() + "_target.nrrd")).string();
        }
        PhantomParams tp;
        for (const char* k : {"size", "extent_mm"})
            if (params.count(k)) tp[k] = params.at(k);
        write_nrrd(convert(make_phantom("dose_target", tp), type, a.scale), target, w);
        std::printf("%s\n", target.c_str());
    }
}

}  // namespace

void add_phantom_command(CLI::App& root) {
    auto args = std::make_shared<PhantomArgs>();
    CLI::App* cmd =
        root.add_subcommand("phantom", "Write a synthetic volume with known answers (NRRD)");
    cmd->add_option("name", args->name,
                    "sphere, torus, ellipsoid, marschner_lobb, dose, dose_target");
    cmd->add_option("-o,--output", args->output, "Output .nrrd");
    cmd->add_option("-p,--param", args->params, "Parameter name=value (repeatable; see --list)");
    cmd->add_option("--target-output", args->target_output,
                    "dose only: where the target goes (default NAME_target.nrrd)");
    cmd->add_flag("--raw", args->raw, "Write raw samples instead of gzip");
    cmd->add_option("--type", args->type, "Sample type to store (default float32)");
    cmd->add_option("--scale", args->scale,
                    "Multiply values by this before storing (e.g. 100: Gy to cGy)");
    cmd->add_flag("--list", args->list, "List phantoms, their parameters and defaults");
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_phantom(*args); });
}

}  // namespace isoink
