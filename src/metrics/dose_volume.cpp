#include "metrics/dose_volume.h"

#include "core/error.h"
#include "volume/sample_type.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace isoink {
namespace {

// A volume's samples as floats (structure fields and dose grids are a few million samples at
// most), checked for NaN.
std::vector<float> as_floats(const Volume& v, const char* what) {
    const ivec3 d = v.dims();
    std::vector<float> out(std::size_t(d.x) * std::size_t(d.y) * std::size_t(d.z));
    dispatch_sample_type(v.type(), [&](auto* tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = v.samples<T>();
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = float(s[i]);
    });
    for (float x : out)
        if (std::isnan(x))
            throw InputError(std::string("dose–volume histogram: the ") + what +
                             " holds NaN samples; give the volume a NaN policy (docs/scene.md)");
    return out;
}

// Trilinear interpolation of a float grid at an index-space point inside it.
struct Trilinear {
    const std::vector<float>& s;
    ivec3 d;
    double at(const vec3& p) const {
        int c[3];
        double u[3];
        for (int a = 0; a < 3; ++a) {
            const double top = double(d[a] - 1);
            const double x = std::clamp(p[a], 0.0, top);
            c[a] = d[a] > 1 ? std::min(int(x), d[a] - 2) : 0;
            u[a] = d[a] > 1 ? x - c[a] : 0.0;
        }
        const std::size_t sy = std::size_t(d.x), sz = std::size_t(d.x) * std::size_t(d.y);
        const std::size_t ox = d.x > 1 ? 1 : 0, oy = d.y > 1 ? sy : 0, oz = d.z > 1 ? sz : 0;
        const std::size_t base =
            std::size_t(c[0]) + sy * std::size_t(c[1]) + sz * std::size_t(c[2]);
        const auto v = [&](std::size_t o) { return double(s[base + o]); };
        const double x00 = v(0) + u[0] * (v(ox) - v(0));
        const double x10 = v(oy) + u[0] * (v(oy + ox) - v(oy));
        const double x01 = v(oz) + u[0] * (v(oz + ox) - v(oz));
        const double x11 = v(oz + oy) + u[0] * (v(oz + oy + ox) - v(oz + oy));
        const double y0 = x00 + u[1] * (x10 - x00), y1 = x01 + u[1] * (x11 - x01);
        return y0 + u[2] * (y1 - y0);
    }
    bool inside(const vec3& p) const {
        const double eps = 1e-9;
        for (int a = 0; a < 3; ++a)
            if (!(p[a] >= -eps && p[a] <= double(d[a] - 1) + eps)) return false;
        return true;
    }
};

double cell_volume(const Grid& g) { return std::abs(glm::determinant(g.index_to_world_linear())); }

}  // namespace

RegionDose region_dose(const Volume& field, const Volume& dose, const DvhOptions& o) {
    const std::vector<float> phi = as_floats(field, "structure's field");
    const std::vector<float> gy = as_floats(dose, "dose");
    const ivec3 fd = field.dims();
    const Trilinear f{phi, fd}, g{gy, dose.dims()};
    const Grid& fg = field.grid();
    const Grid& dg = dose.grid();
    const double cell = cell_volume(fg);
    const int ni = std::max(1, o.inside_samples), nb = std::max(1, o.boundary_samples);
    struct Slab {
        std::vector<float> dose, volume;
        double total = 0.0, outside = 0.0;
    };
    const int nz = std::max(1, fd.z - 1);
    std::vector<Slab> slabs(static_cast<std::size_t>(nz));
    const std::size_t sy = std::size_t(fd.x), sz = std::size_t(fd.x) * std::size_t(fd.y);
    tbb::parallel_for(0, nz, [&](int k) {
        Slab& out = slabs[std::size_t(k)];
        for (int j = 0; j + 1 < std::max(2, fd.y); ++j)
            for (int i = 0; i + 1 < std::max(2, fd.x); ++i) {
                float lo = 1e30f, hi = -1e30f;
                for (int c = 0; c < 8; ++c) {
                    const int x = std::min(i + (c & 1), fd.x - 1),
                              y = std::min(j + (c >> 1 & 1), fd.y - 1),
                              z = std::min(k + (c >> 2 & 1), fd.z - 1);
                    const float v = phi[std::size_t(x) + sy * std::size_t(y) + sz * std::size_t(z)];
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
                if (!(hi > 0.0f)) continue;  // wholly outside (the trilinear max is a corner's)
                // Wholly inside the region and the dose grid: the coarser sampling will do.
                bool whole = lo > 0.0f;
                for (int c = 0; whole && c < 8; ++c)
                    whole = g.inside(dg.world_to_index(
                        fg.index_to_world(vec3(i + (c & 1), j + (c >> 1 & 1), k + (c >> 2 & 1)))));
                const int n = whole ? ni : nb;
                const double w = cell / double(n * n * n);
                for (int c = 0; c < n; ++c)
                    for (int b = 0; b < n; ++b)
                        for (int a = 0; a < n; ++a) {
                            const vec3 p(i + (a + 0.5) / n, j + (b + 0.5) / n, k + (c + 0.5) / n);
                            if (!whole && !(f.at(p) > 0.0)) continue;
                            out.total += w;
                            const vec3 q = dg.world_to_index(fg.index_to_world(p));
                            if (!g.inside(q)) {
                                out.outside += w;
                                continue;
                            }
                            out.dose.push_back(float(g.at(q)));
                            out.volume.push_back(float(w));
                        }
            }
    });
    RegionDose r;
    std::vector<float> d, v;
    for (const Slab& s : slabs) {
        d.insert(d.end(), s.dose.begin(), s.dose.end());
        v.insert(v.end(), s.volume.begin(), s.volume.end());
        r.volume_mm3_total += s.total;
        r.outside_mm3 += s.outside;
    }
    std::vector<std::uint32_t> order(d.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return d[a] > d[b]; });
    r.dose_gy.resize(d.size());
    r.volume_mm3.resize(d.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        r.dose_gy[i] = d[order[i]];
        r.volume_mm3[i] = v[order[i]];
    }
    return r;
}

namespace {

double covered(const RegionDose& r) {
    double t = 0.0;
    for (float w : r.volume_mm3) t += w;
    return t;
}

}  // namespace

double dose_at_volume(const RegionDose& r, double percent) {
    if (r.dose_gy.empty()) return 0.0;
    const double target = std::clamp(percent, 0.0, 100.0) / 100.0 * covered(r);
    double acc = 0.0;
    for (std::size_t i = 0; i < r.dose_gy.size(); ++i) {
        acc += r.volume_mm3[i];
        if (acc >= target) return r.dose_gy[i];
    }
    return r.dose_gy.back();
}

double volume_at_dose(const RegionDose& r, double gy) {
    const double total = covered(r);
    if (!(total > 0.0)) return 0.0;
    double acc = 0.0;
    for (std::size_t i = 0; i < r.dose_gy.size() && r.dose_gy[i] >= gy; ++i) acc += r.volume_mm3[i];
    return 100.0 * acc / total;
}

DvhStats dvh_stats(const RegionDose& r, double rx) {
    DvhStats s;
    s.volume_cc = r.volume_mm3_total / 1000.0;
    s.coverage_pct =
        r.volume_mm3_total > 0.0 ? 100.0 * (1.0 - r.outside_mm3 / r.volume_mm3_total) : 100.0;
    if (r.dose_gy.empty()) return s;
    s.max_gy = r.dose_gy.front();
    s.min_gy = r.dose_gy.back();
    double sum = 0.0, total = 0.0;
    for (std::size_t i = 0; i < r.dose_gy.size(); ++i) {
        sum += double(r.dose_gy[i]) * r.volume_mm3[i];
        total += r.volume_mm3[i];
    }
    s.mean_gy = sum / total;
    s.d98_gy = dose_at_volume(r, 98.0);
    s.d95_gy = dose_at_volume(r, 95.0);
    s.d50_gy = dose_at_volume(r, 50.0);
    s.d2_gy = dose_at_volume(r, 2.0);
    if (rx > 0.0) {
        s.v95_pct = volume_at_dose(r, 0.95 * rx);
        s.v100_pct = volume_at_dose(r, rx);
    }
    return s;
}

std::vector<double> cumulative_dvh(const RegionDose& r, double max_gy, int bins) {
    std::vector<double> out(std::size_t(std::max(bins, 1)) + 1, 0.0);
    const double total = covered(r);
    if (!(total > 0.0) || !(max_gy > 0.0)) return out;
    // From the highest bin down, the samples in order (sorted from the highest dose).
    double acc = 0.0;
    std::size_t i = 0;
    for (int b = int(out.size()) - 1; b >= 0; --b) {
        const double at = max_gy * b / double(out.size() - 1);
        while (i < r.dose_gy.size() && r.dose_gy[i] >= at) acc += r.volume_mm3[i++];
        out[std::size_t(b)] = 100.0 * acc / total;
    }
    return out;
}

double isodose_volume_mm3(const Volume& dose, double level, int n) {
    const std::vector<float> gy = as_floats(dose, "dose");
    const ivec3 d = dose.dims();
    const Trilinear g{gy, d};
    const double cell = cell_volume(dose.grid());
    n = std::max(1, n);
    const int nz = std::max(1, d.z - 1);
    std::vector<double> slabs(std::size_t(nz), 0.0);
    const std::size_t sy = std::size_t(d.x), sz = std::size_t(d.x) * std::size_t(d.y);
    tbb::parallel_for(0, nz, [&](int k) {
        double acc = 0.0;
        for (int j = 0; j + 1 < std::max(2, d.y); ++j)
            for (int i = 0; i + 1 < std::max(2, d.x); ++i) {
                float lo = 1e30f, hi = -1e30f;
                for (int c = 0; c < 8; ++c) {
                    const int x = std::min(i + (c & 1), d.x - 1),
                              y = std::min(j + (c >> 1 & 1), d.y - 1),
                              z = std::min(k + (c >> 2 & 1), d.z - 1);
                    const float v = gy[std::size_t(x) + sy * std::size_t(y) + sz * std::size_t(z)];
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
                if (!(hi >= level)) continue;
                if (lo >= level) {
                    acc += cell;
                    continue;
                }
                int in = 0;
                for (int c = 0; c < n; ++c)
                    for (int b = 0; b < n; ++b)
                        for (int a = 0; a < n; ++a)
                            in += g.at(vec3(i + (a + 0.5) / n, j + (b + 0.5) / n,
                                            k + (c + 0.5) / n)) >= level;
                acc += cell * in / double(n * n * n);
            }
        slabs[std::size_t(k)] = acc;
    });
    double total = 0.0;
    for (double s : slabs) total += s;
    return total;
}

double paddick_conformity(const RegionDose& target, double rx, double piv_mm3) {
    double tv_piv = 0.0, tv = 0.0;
    for (std::size_t i = 0; i < target.dose_gy.size(); ++i) {
        tv += target.volume_mm3[i];
        if (target.dose_gy[i] >= rx) tv_piv += target.volume_mm3[i];
    }
    return tv > 0.0 && piv_mm3 > 0.0 ? tv_piv * tv_piv / (tv * piv_mm3) : 0.0;
}

double homogeneity_index(const DvhStats& t) {
    return t.d50_gy > 0.0 ? (t.d2_gy - t.d98_gy) / t.d50_gy : 0.0;
}

}  // namespace isoink
