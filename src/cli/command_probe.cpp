// `isoink probe VOLUME --points P.csv`: values, derivatives and curvature at world points, with
// a chosen kernel, as CSV (as Teem's gprobe does for one point at a time).
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "surface/curvature.h"
#include "volume/kernels.h"
#include "volume/load_volume.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

namespace isoink {
namespace {

struct ProbeArgs {
    std::string volume, points, output, kernel = "catmull-rom",
                                        quantities = "value,gradient,k1,k2,e1";
    bool prefilter = false;
    CommonFlags common;
};

std::vector<vec3> read_points(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open the points file");
    std::string line;
    if (!std::getline(in, line)) throw InputError(path + ": empty; expected a header line x,y,z");
    std::string header;
    for (char c : line)
        if (c != ' ' && c != '\r') header += c;
    if (header != "x,y,z") throw InputError(path + ": header is '" + line + "'; expected x,y,z");
    std::vector<vec3> points;
    int number = 1;
    while (std::getline(in, line)) {
        ++number;
        if (line.find_first_not_of(" \r\t") == std::string::npos) continue;
        std::istringstream s(line);
        vec3 p;
        char c1 = 0, c2 = 0;
        if (!(s >> p.x >> c1 >> p.y >> c2 >> p.z) || c1 != ',' || c2 != ',' ||
            !std::isfinite(p.x + p.y + p.z))
            throw InputError(path + ": line " + std::to_string(number) + " is '" + line +
                             "'; expected three finite numbers x,y,z in mm");
        points.push_back(p);
    }
    return points;
}

void run_probe(const ProbeArgs& a) {
    const ThreadLimit limit(a.common.threads);
    Kernel kernel;
    if (!parse_kernel(a.kernel, kernel))
        throw UsageError("probe: --kernel " + a.kernel + ": expected one of " + kernel_names());
    std::vector<std::string> qs;
    {
        std::stringstream s(a.quantities);
        std::string q;
        while (std::getline(s, q, ','))
            if (!q.empty()) qs.push_back(q);
    }
    static const std::map<std::string, std::vector<std::string>> columns = {
        {"value", {"value"}},
        {"gradient", {"gx", "gy", "gz"}},
        {"normal", {"nx", "ny", "nz"}},
        {"hessian", {"hxx", "hxy", "hxz", "hyy", "hyz", "hzz"}},
        {"k1", {"k1"}},
        {"k2", {"k2"}},
        {"e1", {"e1x", "e1y", "e1z"}},
        {"e2", {"e2x", "e2y", "e2z"}},
        {"valid", {"valid"}}};
    for (const std::string& q : qs)
        if (!columns.count(q))
            throw UsageError("probe: --quantities: unknown '" + q +
                             "'; expected value, gradient, normal, hessian, k1, k2, e1, e2, valid");
    const std::vector<vec3> points = read_points(a.points);
    const Volume volume = load_volume(a.volume);
    const FieldProbe probe(volume, kernel, a.prefilter);
    // Gradients below this (a millionth of the data range per voxel) count as zero.
    double lo = 0, hi = 0;
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        lo = hi = double(s[0]);
        for (std::uint64_t i = 0; i < volume.grid().voxel_count(); ++i) {
            lo = std::min(lo, double(s[i]));
            hi = std::max(hi, double(s[i]));
        }
        return 0;
    });
    const double floor =
        1e-6 * (hi - lo) /
            std::max({volume.grid().spacing.x, volume.grid().spacing.y, volume.grid().spacing.z}) +
        1e-300;
    std::ostringstream out;
    out.precision(10);
    out << "x,y,z";
    for (const std::string& q : qs)
        for (const std::string& c : columns.at(q)) out << "," << c;
    out << "\n";
    for (const vec3& p : points) {
        const Derivatives d = probe.at_world(p);
        const Curvature c = curvature_from_derivatives(d.gradient, d.hessian, floor);
        out << p.x << "," << p.y << "," << p.z;
        const mat3& h = d.hessian;
        for (const std::string& q : qs) {
            if (q == "value") out << "," << d.value;
            if (q == "gradient")
                out << "," << d.gradient.x << "," << d.gradient.y << "," << d.gradient.z;
            if (q == "normal") out << "," << c.normal.x << "," << c.normal.y << "," << c.normal.z;
            if (q == "hessian")
                out << "," << h[0][0] << "," << h[1][0] << "," << h[2][0] << "," << h[1][1] << ","
                    << h[2][1] << "," << h[2][2];
            if (q == "k1") out << "," << c.k1;
            if (q == "k2") out << "," << c.k2;
            if (q == "e1") out << "," << c.e1.x << "," << c.e1.y << "," << c.e1.z;
            if (q == "e2") out << "," << c.e2.x << "," << c.e2.y << "," << c.e2.z;
            if (q == "valid") out << "," << (c.valid ? 1 : 0);
        }
        out << "\n";
    }
    if (a.output.empty()) {
        std::cout << out.str();
        return;
    }
    write_text_file(a.output, out.str());
}

}  // namespace

void add_probe_command(CLI::App& root) {
    auto args = std::make_shared<ProbeArgs>();
    CLI::App* cmd = root.add_subcommand(
        "probe", "Values, derivatives and curvature of a volume at world points (CSV)");
    cmd->add_option("volume", args->volume, "Volume file")->required();
    cmd->add_option("--points", args->points, "CSV with header x,y,z (world mm), one point per row")
        ->required();
    cmd->add_option("--kernel", args->kernel,
                    "one of " + kernel_names() + " (default catmull-rom)");
    cmd->add_flag("--prefilter", args->prefilter,
                  "bspline3, bspline5, c4hexic: prefilter so the kernel interpolates");
    cmd->add_option("--quantities", args->quantities,
                    "Comma list of value, gradient, normal, hessian, k1, k2, e1, e2, valid "
                    "(default value,gradient,k1,k2,e1)");
    cmd->add_option("-o,--output", args->output, "Output CSV (default: standard output)");
    add_common_flags(cmd, args->common);
    cmd->callback([args] { run_probe(*args); });
}

}  // namespace isoink
