#include "metrics/dose_volume.h"

#include "core/error.h"
#include "volume/sample_type.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace isoink {
namespace {

// A volume's samples as floats, checked for NaN: a float32 volume's own (a structure's field is
// one: tens of millions of samples for a body at 1 mm, not copied), else converted.
struct Floats {
    std::vector<float> owned;
    const float* data = nullptr;
};
Floats as_floats(const Volume& v, const char* what) {
    const ivec3 d = v.dims();
    const std::size_t n = std::size_t(d.x) * std::size_t(d.y) * std::size_t(d.z);
    Floats out;
    if (v.type() == SampleType::float32) {
        out.data = v.samples<float>();
    } else {
        out.owned.resize(n);
        dispatch_sample_type(v.type(), [&](auto* tag) {
            using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
            const T* s = v.samples<T>();
            for (std::size_t i = 0; i < n; ++i) out.owned[i] = float(s[i]);
        });
        out.data = out.owned.data();
    }
    for (std::size_t i = 0; i < n; ++i)
        if (std::isnan(out.data[i]))
            throw InputError(std::string("dose–volume histogram: the ") + what +
                             " holds NaN samples; give the volume a NaN policy (docs/scene.md)");
    return out;
}

// Trilinear interpolation of a float grid at an index-space point inside it.
struct Trilinear {
    const float* s;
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

// The lowest and highest of a cell's eight corners (clamped at a one-sample axis): the
// trilinear interpolant's range over the cell.
void corner_range(const float* s, const ivec3& d, int i, int j, int k, float& lo, float& hi) {
    const std::size_t sy = std::size_t(d.x), sz = std::size_t(d.x) * std::size_t(d.y);
    lo = 1e30f;
    hi = -1e30f;
    for (int q = 0; q < 8; ++q) {
        const int x = std::min(i + (q & 1), d.x - 1), y = std::min(j + (q >> 1 & 1), d.y - 1),
                  z = std::min(k + (q >> 2 & 1), d.z - 1);
        const float v = s[std::size_t(x) + sy * std::size_t(y) + sz * std::size_t(z)];
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
}

double cell_volume(const Grid& g) { return std::abs(glm::determinant(g.index_to_world_linear())); }

}  // namespace

constexpr int dose_bins = 65536;

RegionDose region_dose(const Volume& field, const Volume& dose, const DvhOptions& o) {
    const Floats phi_samples = as_floats(field, "structure's field");
    const Floats gy_samples = as_floats(dose, "dose");
    const float* phi = phi_samples.data;
    const float* gy = gy_samples.data;
    const ivec3 fd = field.dims();
    const Trilinear g{gy, dose.dims()};
    const Grid& fg = field.grid();
    const Grid& dg = dose.grid();
    const double cell = cell_volume(fg);
    const auto max_spacing = [](const Grid& gr) {
        return std::max({gr.spacing.x, gr.spacing.y, gr.spacing.z});
    };
    const auto min_spacing = [](const Grid& gr) {
        return std::min({gr.spacing.x, gr.spacing.y, gr.spacing.z});
    };
    const int ni =
        o.inside_samples > 0
            ? o.inside_samples
            : std::clamp(int(std::ceil(2.0 * max_spacing(fg) / min_spacing(dg) - 1e-9)), 1, 4);
    const int nb = std::max(1, o.boundary_samples);
    RegionDose r;
    const ivec3 gd = dose.dims();
    const std::size_t n_gy = std::size_t(gd.x) * std::size_t(gd.y) * std::size_t(gd.z);
    const auto [lo_it, hi_it] = std::minmax_element(gy, gy + n_gy);
    r.lo_gy = n_gy == 0 ? 0.0 : *lo_it;
    r.bin_gy = std::max(1e-9, (n_gy == 0 ? 1.0 : double(*hi_it) - r.lo_gy) / dose_bins);
    // Whole samples per bin, of each weight (inside cells' and boundary cells'): integer sums,
    // exact in any order.
    struct Counts {
        std::vector<std::uint64_t> inside, boundary;
        std::uint64_t total_inside = 0, total_boundary = 0, out_inside = 0, out_boundary = 0;
        double min = 1e300, max = -1e300;
    };
    const int nz = std::max(1, fd.z - 1);
    // Field index → dose index is affine: q = b + A p (A's columns the images of the axes).
    const vec3 b0 = dg.world_to_index(fg.index_to_world(vec3(0.0)));
    const vec3 ax = dg.world_to_index(fg.index_to_world(vec3(1, 0, 0))) - b0;
    const vec3 ay = dg.world_to_index(fg.index_to_world(vec3(0, 1, 0))) - b0;
    const vec3 az = dg.world_to_index(fg.index_to_world(vec3(0, 0, 1))) - b0;
    const auto to_dose = [&](const vec3& p) { return b0 + p.x * ax + p.y * ay + p.z * az; };
    // A cell's image in the dose grid lies within its corner's image plus the positive (and
    // negative) parts of the axes' images.
    const vec3 reach_hi =
        glm::max(ax, vec3(0.0)) + glm::max(ay, vec3(0.0)) + glm::max(az, vec3(0.0));
    const vec3 reach_lo =
        glm::min(ax, vec3(0.0)) + glm::min(ay, vec3(0.0)) + glm::min(az, vec3(0.0));
    // Field rows along x map to dose rows along x when the grids' axes align (the usual case):
    // then along a row of samples the dose's y and z weights are fixed, its values bilinear in y
    // and z at the dose's x nodes once per row, and each sample one lerp along x.
    const double tol = 1e-12 * (1.0 + glm::length(ax) + glm::length(ay) + glm::length(az));
    const bool aligned = std::abs(ax.y) + std::abs(ax.z) < tol &&
                         std::abs(ay.x) + std::abs(ay.z) < tol &&
                         std::abs(az.x) + std::abs(az.y) < tol;
    const ivec3 dd = dose.dims();
    tbb::enumerable_thread_specific<Counts> per_thread([] {
        Counts c;
        c.inside.assign(dose_bins + 1, 0);
        c.boundary.assign(dose_bins + 1, 0);
        return c;
    });
    const double lo_gy = r.lo_gy, per_bin = 1.0 / r.bin_gy;
    const auto bin_of = [lo_gy, per_bin](double d) {
        return std::size_t(std::clamp(int((d - lo_gy) * per_bin), 0, dose_bins));
    };
    // Along a row of whole cells: the samples' step in the dose's x, its last x and last cell.
    const double step = ax.x / ni, top = double(dd.x - 1);
    const int last = std::max(0, dd.x - 2);
    tbb::parallel_for(tbb::blocked_range<int>(0, nz, 4), [&](const tbb::blocked_range<int>& range) {
        Counts& c = per_thread.local();
        std::vector<int> whole_cells;
        std::vector<double> row;  // the dose bilinear in y, z at each x node of a sample row
        std::vector<float> node_lo(std::size_t(fd.x)), node_hi(std::size_t(fd.x));
        const auto count = [&](double d, std::vector<std::uint64_t>& bins) {
            c.min = std::min(c.min, d);
            c.max = std::max(c.max, d);
            ++bins[bin_of(d)];
        };
        for (int k = range.begin(); k < range.end(); ++k)
            for (int j = 0; j + 1 < std::max(2, fd.y); ++j) {
                whole_cells.clear();
                // Each x node's range over the row's four (y, z) corners; a cell's is two nodes'.
                const std::size_t sy = std::size_t(fd.x), sz = sy * std::size_t(fd.y);
                const std::size_t j1 = std::size_t(std::min(j + 1, fd.y - 1)),
                                  k1 = std::size_t(std::min(k + 1, fd.z - 1));
                const float* rows[4] = {phi + sy * std::size_t(j) + sz * std::size_t(k),
                                        phi + sy * j1 + sz * std::size_t(k),
                                        phi + sy * std::size_t(j) + sz * k1,
                                        phi + sy * j1 + sz * k1};
                for (int x = 0; x < fd.x; ++x) {
                    const float a = rows[0][x], b = rows[1][x], cc = rows[2][x], e = rows[3][x];
                    node_lo[std::size_t(x)] = std::min(std::min(a, b), std::min(cc, e));
                    node_hi[std::size_t(x)] = std::max(std::max(a, b), std::max(cc, e));
                }
                for (int i = 0; i + 1 < std::max(2, fd.x); ++i) {
                    const std::size_t i1 = std::size_t(std::min(i + 1, fd.x - 1));
                    const float lo = std::min(node_lo[std::size_t(i)], node_lo[i1]);
                    const float hi = std::max(node_hi[std::size_t(i)], node_hi[i1]);
                    if (!(hi > 0.0f)) continue;  // wholly outside (the trilinear max is a corner's)
                    // Wholly inside the region and the dose grid: the coarser sampling will do.
                    const vec3 corner = to_dose(vec3(i, j, k));
                    const bool whole =
                        lo > 0.0f && g.inside(corner + reach_lo) && g.inside(corner + reach_hi);
                    if (whole && aligned) {
                        whole_cells.push_back(i);
                        continue;
                    }
                    const int n = whole ? ni : nb;
                    std::vector<std::uint64_t>& bins = whole ? c.inside : c.boundary;
                    std::uint64_t& total = whole ? c.total_inside : c.total_boundary;
                    std::uint64_t& outside = whole ? c.out_inside : c.out_boundary;
                    // The field at the cell's points from its eight corners, as Trilinear::at
                    // reads and weighs them (the same values, without its index arithmetic).
                    const std::size_t base =
                        std::size_t(i) + sy * std::size_t(j) + sz * std::size_t(k);
                    const std::size_t ox = fd.x > 1 ? 1 : 0, oy = fd.y > 1 ? sy : 0,
                                      oz = fd.z > 1 ? sz : 0;
                    double v[8];
                    for (int q = 0; q < 8; ++q)
                        v[q] = phi[base + (q & 1 ? ox : 0) + (q & 2 ? oy : 0) + (q & 4 ? oz : 0)];
                    const auto weight = [&](int cell_index, int axis_dims, int s_index) {
                        const double at = cell_index + (s_index + 0.5) / n;
                        return axis_dims > 1 ? at - cell_index : 0.0;
                    };
                    for (int cz = 0; cz < n; ++cz)
                        for (int b = 0; b < n; ++b)
                            for (int a = 0; a < n; ++a) {
                                const vec3 p(i + (a + 0.5) / n, j + (b + 0.5) / n,
                                             k + (cz + 0.5) / n);
                                if (!whole) {
                                    const double ux = weight(i, fd.x, a), uy = weight(j, fd.y, b),
                                                 uz = weight(k, fd.z, cz);
                                    const double x00 = v[0] + ux * (v[1] - v[0]);
                                    const double x10 = v[2] + ux * (v[3] - v[2]);
                                    const double x01 = v[4] + ux * (v[5] - v[4]);
                                    const double x11 = v[6] + ux * (v[7] - v[6]);
                                    const double y0 = x00 + uy * (x10 - x00),
                                                 y1 = x01 + uy * (x11 - x01);
                                    if (!(y0 + uz * (y1 - y0) > 0.0)) continue;
                                }
                                ++total;
                                const vec3 q = to_dose(p);
                                if (!whole && !g.inside(q)) {
                                    ++outside;
                                    continue;
                                }
                                count(g.at(q), bins);
                            }
                }
                if (whole_cells.empty()) continue;
                c.total_inside += std::uint64_t(whole_cells.size()) * std::uint64_t(ni * ni * ni);
                // The dose x nodes the row's whole cells reach.
                const auto node = [&](double x) {
                    return std::min(int(std::clamp(x, 0.0, top)), last);
                };
                const double x_lo = b0.x + whole_cells.front() * ax.x,
                             x_hi = b0.x + (whole_cells.back() + 1) * ax.x;
                const int n0 = node(std::min(x_lo, x_hi)),
                          n1 = std::min(node(std::max(x_lo, x_hi)) + 1, dd.x - 1);
                row.resize(std::size_t(n1 - n0 + 2));  // and a copy of the last: x's upper node
                for (int cz = 0; cz < ni; ++cz)
                    for (int b = 0; b < ni; ++b) {
                        const vec3 p0(0.0, j + (b + 0.5) / ni, k + (cz + 0.5) / ni);
                        const vec3 q0 = to_dose(p0);
                        for (int x = n0; x <= n1; ++x)
                            row[std::size_t(x - n0)] = g.at(vec3(x, q0.y, q0.z));
                        row[std::size_t(n1 - n0 + 1)] = row[std::size_t(n1 - n0)];
                        const double* rv = row.data();  // rv[k]: the dose at node n0 + k
                        std::uint64_t* hist = c.inside.data();
                        double lo = c.min, hi = c.max;
                        for (int i : whole_cells) {
                            const double first = q0.x + (i + 0.5 / ni) * ax.x;
                            for (int a = 0; a < ni; ++a) {
                                const double x = std::clamp(first + a * step, 0.0, top);
                                const int cx = std::min(int(x), last);
                                const std::size_t k = std::size_t(cx - n0);
                                const double d = rv[k] + (x - cx) * (rv[k + 1] - rv[k]);
                                lo = std::min(lo, d);
                                hi = std::max(hi, d);
                                ++hist[bin_of(d)];
                            }
                        }
                        c.min = lo;
                        c.max = hi;
                    }
            }
    });
    Counts all;
    all.inside.assign(dose_bins + 1, 0);
    all.boundary.assign(dose_bins + 1, 0);
    for (const Counts& c : per_thread) {
        for (std::size_t b = 0; b < all.inside.size(); ++b) {
            all.inside[b] += c.inside[b];
            all.boundary[b] += c.boundary[b];
        }
        all.total_inside += c.total_inside;
        all.total_boundary += c.total_boundary;
        all.out_inside += c.out_inside;
        all.out_boundary += c.out_boundary;
        all.min = std::min(all.min, c.min);
        all.max = std::max(all.max, c.max);
    }
    const double wi = cell / double(ni * ni * ni), wb = cell / double(nb * nb * nb);
    r.volume_mm3.resize(all.inside.size());
    for (std::size_t b = 0; b < all.inside.size(); ++b)
        r.volume_mm3[b] = double(all.inside[b]) * wi + double(all.boundary[b]) * wb;
    r.volume_mm3_total = double(all.total_inside) * wi + double(all.total_boundary) * wb;
    r.outside_mm3 = double(all.out_inside) * wi + double(all.out_boundary) * wb;
    if (all.max >= all.min) {
        r.min_gy = all.min;
        r.max_gy = all.max;
    }
    return r;
}

double dose_at_volume(const RegionDose& r, double percent) {
    const double total = r.covered_mm3();
    if (!(total > 0.0)) return 0.0;
    const double target = std::clamp(percent, 0.0, 100.0) / 100.0 * total;
    // From the hottest bin down, to the bin where the volume reaches the target; within it, the
    // dose where its volume (spread evenly over the bin) makes up the rest.
    double acc = 0.0;
    for (std::size_t b = r.volume_mm3.size(); b-- > 0;) {
        const double v = r.volume_mm3[b];
        if (v > 0.0 && acc + v >= target) {
            const double top = std::min(r.lo_gy + (double(b) + 1.0) * r.bin_gy, r.max_gy);
            const double bottom = std::max(r.lo_gy + double(b) * r.bin_gy, r.min_gy);
            return top - (target - acc) / v * (top - bottom);
        }
        acc += v;
    }
    return r.min_gy;
}

double volume_at_dose(const RegionDose& r, double gy) {
    const double total = r.covered_mm3();
    if (!(total > 0.0)) return 0.0;
    const double x = (gy - r.lo_gy) / r.bin_gy;
    if (x <= 0.0) return 100.0;
    double acc = 0.0;
    const std::size_t first = std::size_t(std::min(x, double(r.volume_mm3.size())));
    for (std::size_t b = first + 1; b < r.volume_mm3.size(); ++b) acc += r.volume_mm3[b];
    if (first < r.volume_mm3.size()) acc += r.volume_mm3[first] * (double(first) + 1.0 - x);
    return std::min(100.0, 100.0 * acc / total);
}

DvhStats dvh_stats(const RegionDose& r, double rx) {
    DvhStats s;
    s.volume_cc = r.volume_mm3_total / 1000.0;
    s.coverage_pct =
        r.volume_mm3_total > 0.0 ? 100.0 * r.covered_mm3() / r.volume_mm3_total : 100.0;
    const double total = r.covered_mm3();
    if (!(total > 0.0)) return s;
    s.max_gy = r.max_gy;
    s.min_gy = r.min_gy;
    double sum = 0.0;  // each bin's volume at its middle
    for (std::size_t b = 0; b < r.volume_mm3.size(); ++b)
        sum += r.volume_mm3[b] * (r.lo_gy + (double(b) + 0.5) * r.bin_gy);
    s.mean_gy = std::clamp(sum / total, r.min_gy, r.max_gy);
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
    if (!(r.covered_mm3() > 0.0) || !(max_gy > 0.0)) return out;
    // volume_at_dose at every step, from the bins' suffix sums (one pass, not one per step).
    const std::size_t nb = r.volume_mm3.size();
    std::vector<double> above(nb + 1, 0.0);  // above[b]: the volume in bins b and higher
    for (std::size_t b = nb; b-- > 0;) above[b] = above[b + 1] + r.volume_mm3[b];
    const double total = r.covered_mm3();
    for (std::size_t s = 0; s < out.size(); ++s) {
        const double x = (max_gy * double(s) / double(out.size() - 1) - r.lo_gy) / r.bin_gy;
        if (x <= 0.0) {
            out[s] = 100.0;
            continue;
        }
        const std::size_t first = std::size_t(std::min(x, double(nb)));
        double acc = above[std::min(first + 1, nb)];
        if (first < nb) acc += r.volume_mm3[first] * (double(first) + 1.0 - x);
        out[s] = std::min(100.0, 100.0 * acc / total);
    }
    return out;
}

double isodose_volume_mm3(const Volume& dose, double level, int n) {
    const Floats samples = as_floats(dose, "dose");
    const float* gy = samples.data;
    const ivec3 d = dose.dims();
    const Trilinear g{gy, d};
    const double cell = cell_volume(dose.grid());
    n = std::max(1, n);
    const int nz = std::max(1, d.z - 1);
    std::vector<double> slabs(std::size_t(nz), 0.0);
    tbb::parallel_for(0, nz, [&](int k) {
        double acc = 0.0;
        for (int j = 0; j + 1 < std::max(2, d.y); ++j)
            for (int i = 0; i + 1 < std::max(2, d.x); ++i) {
                float lo, hi;
                corner_range(gy, d, i, j, k, lo, hi);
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
    const double tv = target.covered_mm3();
    const double tv_piv = volume_at_dose(target, rx) / 100.0 * tv;
    return tv > 0.0 && piv_mm3 > 0.0 ? tv_piv * tv_piv / (tv * piv_mm3) : 0.0;
}

double homogeneity_index(const DvhStats& t) {
    return t.d50_gy > 0.0 ? (t.d2_gy - t.d98_gy) / t.d50_gy : 0.0;
}

}  // namespace isoink
