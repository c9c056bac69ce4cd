// A DICOM plan whose dose–volume histograms are known, for bench/dvh_vs_peers.py: a spherical
// PTV (r = 15 mm) at the centre of a radially falling dose D(ρ) = 60 exp(−ρ²/(2·22²)) Gy, and an
// organ (a sphere of 10 mm) beside it in the gradient, contoured as 96-gons on planes of the
// given spacing that do not align with the dose grid; the dose stored as uint16 on a grid of the
// given spacing, offset from the planes by a fraction. Writes OUT/RD.dcm, RS.dcm, RP.dcm and
// OUT/truth.json: per ROI the true volume and two DVH truths — the stored dose's (its trilinear
// interpolant over the true sphere) and the analytic dose's — each by brute force on a 0.2 mm
// lattice. Usage: isoink_bench_dvh_phantom OUT DOSE_MM PLANE_MM
#include "dicom_writer.h"
#include "volume/volume.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>

using namespace isoink;

namespace {

const double prescription = 50.0, scaling = 1e-3;  // uint16 × 1 mGy: up to 65.5 Gy

double dose_at(const vec3& p) { return 60.0 * std::exp(-glm::dot(p, p) / (2.0 * 22.0 * 22.0)); }

struct Sphere {
    const char* name;
    const char* type;
    vec3 centre;
    double radius;
    std::array<int, 3> color;
};

const Sphere rois[] = {{"PTV", "PTV", vec3(0.0), 15.0, {230, 40, 40}},
                       {"OAR", "ORGAN", vec3(28.0, 0.0, 0.0), 10.0, {60, 160, 230}}};

// The stored dose's trilinear interpolant (the uint16 samples as the file holds them).
struct Stored {
    test::DicomGrid g;
    std::vector<double> s;
    double at(const vec3& p) const {
        const vec3 q = (p - g.origin) / g.spacing;
        const ivec3 c = glm::clamp(ivec3(glm::floor(q)), ivec3(0), g.dims - 2);
        const vec3 u = q - vec3(c);
        double out = 0.0;
        for (int k = 0; k < 8; ++k) {
            const int a = k & 1, b = k >> 1 & 1, e = k >> 2 & 1;
            const std::size_t i =
                std::size_t(c.x + a) +
                std::size_t(g.dims.x) *
                    (std::size_t(c.y + b) + std::size_t(g.dims.y) * std::size_t(c.z + e));
            out += s[i] * (a ? u.x : 1 - u.x) * (b ? u.y : 1 - u.y) * (e ? u.z : 1 - u.z);
        }
        return out;
    }
};

nlohmann::json stats(std::vector<double> d, double voxel_mm3) {
    std::sort(d.begin(), d.end(), std::greater<>());
    const auto at = [&](double pct) {
        return d[std::min(d.size() - 1,
                          std::size_t(std::ceil(pct / 100.0 * double(d.size()))) - 1)];
    };
    const double mean = std::accumulate(d.begin(), d.end(), 0.0) / double(d.size());
    const double v95 = 100.0 *
                       double(std::count_if(d.begin(), d.end(),
                                            [](double x) { return x >= 0.95 * prescription; })) /
                       double(d.size());
    return {{"volume_cc", double(d.size()) * voxel_mm3 / 1000.0},
            {"mean_gy", mean},
            {"D98_gy", at(98)},
            {"D95_gy", at(95)},
            {"D50_gy", at(50)},
            {"D2_gy", at(2)},
            {"V95_pct", v95}};
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: %s OUT DOSE_MM PLANE_MM\n", argv[0]);
        return 2;
    }
    const std::string out = argv[1];
    const double ds = std::atof(argv[2]), ps = std::atof(argv[3]);
    std::filesystem::create_directories(out);
    const std::string frame = "1.2.826.0.1.3680043.2.1143.888.1";
    const std::string plan = "1.2.826.0.1.3680043.2.1143.888.3",
                      rs = "1.2.826.0.1.3680043.2.1143.888.4";
    Stored stored;
    stored.g.spacing = vec3(ds);
    stored.g.origin = vec3(-50.0) + vec3(0.37, 0.21, 0.53) * ds;
    stored.g.dims = ivec3(int(std::ceil(100.0 / ds)) + 1);
    test::write_rt_dose(out + "/RD.dcm", stored.g, dose_at, scaling, {"", "", frame, plan, ""});
    const ivec3 d = stored.g.dims;
    stored.s.resize(std::size_t(d.x) * std::size_t(d.y) * std::size_t(d.z));
    for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
            for (int i = 0; i < d.x; ++i)
                stored.s[std::size_t(i) +
                         std::size_t(d.x) * (std::size_t(j) + std::size_t(d.y) * k)] =
                    std::round(dose_at(stored.g.origin + vec3(i, j, k) * stored.g.spacing) /
                               scaling) *
                    scaling;
    std::vector<test::TestRoi> written;
    for (const Sphere& s : rois) {
        // Planes offset from the dose grid by 0.41 of a plane.
        const double z0 = s.centre.z - std::ceil(s.radius / ps) * ps + 0.41 * ps;
        written.push_back({s.name, s.type, s.color, true,
                           test::circle_stack(s.centre, s.radius, z0, ps,
                                              int(std::ceil(2.0 * s.radius / ps)) + 2, 96)});
    }
    test::write_structure_set(out + "/RS.dcm", written, {rs, "", frame, "", ""});
    test::write_rt_plan(out + "/RP.dcm", prescription, vec3(0.0), {plan, "", frame, rs, ""});
    nlohmann::json truth = {{"prescription_gy", prescription},
                            {"dose_mm", ds},
                            {"plane_mm", ps},
                            {"rois", nlohmann::json::array()}};
    const double h = 0.2;
    for (const Sphere& s : rois) {
        std::vector<double> a, b;
        for (double z = -s.radius + h / 2; z < s.radius; z += h)
            for (double y = -s.radius + h / 2; y < s.radius; y += h)
                for (double x = -s.radius + h / 2; x < s.radius; x += h)
                    if (x * x + y * y + z * z < s.radius * s.radius) {
                        const vec3 p = s.centre + vec3(x, y, z);
                        a.push_back(stored.at(p));
                        b.push_back(dose_at(p));
                    }
        truth["rois"].push_back({{"name", s.name},
                                 {"volume_cc", 4.0 / 3.0 * M_PI * std::pow(s.radius, 3) / 1000.0},
                                 {"stored", stats(a, h * h * h)},
                                 {"analytic", stats(b, h * h * h)}});
    }
    std::ofstream(out + "/truth.json") << truth.dump(2) << "\n";
    return 0;
}
