#include "contours/contour_field.h"

#include "contours/pixel_staircase.h"
#include "contours/plane_distance.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace isoink {
namespace {

// A knot of a column's profile: a position along the normal and the distances there.
struct Knot {
    double w;
    const float* d;
};

// The virtual planes that close one end (contour_field.h). Beyond the end plane a section
// around its centroid c shrinks about it, scaled by σ, and the field there is σ·D(c + (p − c)/σ),
// D the end plane's distances; a ring or several contours thin instead, D − (1 − σ)ρ. σ falls
// with the sections' size ρ, whose square is extrapolated to 0 at the closing distance δc. Knots
// at σ = ¾, ½, ¼ and one at 1.25 δc beyond the tip (less max(ρ, half a gap), so every sample is
// outside there) carry the same cubic over the cap.
struct Cap {
    std::vector<double> delta;  // outward distances of the knots from the end plane
    std::vector<std::vector<float>> images;
    // A blunt end (its profile would not close within a gap: a box, a cylinder) closes with a
    // flat lid this far out instead; the field is min(interpolated, lid − δ) along the column.
    double lid = std::numeric_limits<double>::infinity();
};

vec2 centroid(const ContourPlane& plane) {
    double area = 0.0;
    vec2 moment(0.0);
    for (const auto& p : plane.polygons)
        for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
            const double cross = p[j].x * p[i].y - p[i].x * p[j].y;
            area += cross;
            moment += cross * (p[j] + p[i]);
        }
    if (std::abs(area) < 1e-12)
        return plane.polygons.empty() || plane.polygons[0].empty() ? vec2(0.0)
                                                                   : plane.polygons[0][0];
    return moment / (3.0 * area);
}

// D at (x, y) mm: bilinear between the lattice samples, −reach off the lattice.
double sample(const std::vector<float>& d, const ContourFieldGrid& g, double x, double y,
              double reach) {
    const double fx = x / g.spacing.x, fy = y / g.spacing.y;
    if (!(fx >= 0.0 && fy >= 0.0 && fx <= g.dims.x - 1 && fy <= g.dims.y - 1)) return -reach;
    const int i = std::min(int(fx), std::max(g.dims.x - 2, 0)),
              j = std::min(int(fy), std::max(g.dims.y - 2, 0));
    const double tx = fx - i, ty = fy - j;
    const auto at = [&](int a, int b) {
        return double(d[std::size_t(std::min(b, g.dims.y - 1)) * g.dims.x +
                        std::size_t(std::min(a, g.dims.x - 1))]);
    };
    return (1 - ty) * ((1 - tx) * at(i, j) + tx * at(i + 1, j)) +
           ty * ((1 - tx) * at(i, j + 1) + tx * at(i + 1, j + 1));
}

// y = a x² + b x + c through three points (x[2] = 0, the end plane; the others inward).
struct Parabola {
    double a = 0, b = 0, c = 0;
    Parabola(const double x[3], const double y[3]) {
        const double d01 = (y[1] - y[0]) / (x[1] - x[0]), d12 = (y[2] - y[1]) / (x[2] - x[1]);
        a = (d12 - d01) / (x[2] - x[0]);
        b = d12 - a * (x[1] + x[2]);
        c = y[2];
    }
    // The first x > 0 where y = level, or 0 when there is none.
    double first_beyond(double level) const {
        const double cc = c - level;
        if (std::abs(a) < 1e-12) return b < 0.0 && cc > 0.0 ? -cc / b : 0.0;
        const double disc = b * b - 4.0 * a * cc;
        if (disc < 0.0) return 0.0;
        double best = 0.0;
        for (double r : {(-b - std::sqrt(disc)) / (2.0 * a), (-b + std::sqrt(disc)) / (2.0 * a)})
            if (r > 0.0 && (best == 0.0 || r < best)) best = r;
        return best;
    }
};

// The size of a section whose falling off closes the cap: its inradius (the largest distance
// inside) when every plane read has it within their reach, else √(area/π) (a large section,
// whose inradius the reach hides; it shrinks about its centroid, so both fall alike).
struct SectionSizes {
    bool inradius = true;
    double of(const ContourPlane& p, const std::vector<float>& d) const {
        return inradius ? max_inside(d) : std::sqrt(std::max(enclosed_area(p), 0.0) / M_PI);
    }
    static double max_inside(const std::vector<float>& d) {
        double r = 0.0;
        for (float v : d) r = std::max(r, double(v));
        return r;
    }
};

// `next_in`, `third`: the planes inward from the end (null where there are none), with their
// distances.
Cap make_cap(const ContourPlane& end, const ContourPlane* next_in, const ContourPlane* third,
             const std::vector<float>& d, const std::vector<float>* d_in,
             const std::vector<float>* d_third, const ContourFieldGrid& g, double single_gap,
             double reach) {
    SectionSizes size;
    for (const std::vector<float>* x : {&d, d_in, d_third})
        if (x && SectionSizes::max_inside(*x) > 0.9 * reach) size.inradius = false;
    // Both the scaled and the thinned section's size ρ fall as √(δc − δ) near the tip: ρ² is a
    // parabola in w for a sphere, an ellipsoid and a torus (through the end's three planes),
    // about a line over the last gap.
    const double rho = size.of(end, d);
    double gap = single_gap, close = 0.5 * single_gap;
    std::optional<Parabola> profile;  // ρ² beyond the end, when three planes give it
    Cap cap;
    double line_close = 0.0;  // where the line of ρ² reaches 0 (infinite if ρ does not fall)
    if (next_in) {
        gap = std::abs(end.w - next_in->w);
        const double inner = size.of(*next_in, *d_in);
        line_close = inner > rho && rho > 0.0 ? gap * rho * rho / (inner * inner - rho * rho)
                     : rho > 0.0              ? std::numeric_limits<double>::infinity()
                                              : 0.0;
        close = line_close;
        double estimate = line_close;  // the best guess of where the shape closes
        if (third && rho > 0.0) {
            const double r3 = size.of(*third, *d_third);
            const double x[3] = {-std::abs(end.w - third->w), -gap, 0.0},
                         y[3] = {r3 * r3, inner * inner, rho * rho};
            const Parabola p(x, y);
            const double root = p.first_beyond(0.0);
            if (root > 0.0) estimate = root;
            if (root > 0.0 && root <= gap) {
                close = root;
                profile = p;
            }
        }
        // A blunt end, whose profile would not close within two gaps, ends in a lid: half a
        // gap out (the stacked-slab convention) for sections that do not shrink, out to a gap
        // the faster they do, where it meets the rounded cap bounded by a gap.
        if (estimate > 2.0 * gap) cap.lid = gap * (0.5 + gap / estimate);
        close = close > 0.0 ? std::min(close, gap) : 0.5 * gap;
    }
    close = std::max(close, 0.05 * gap);
    // The knot where the section is σ of the end's: where ρ² reaches σ²ρ², on the parabola or
    // on the line to δc.
    const auto knot = [&](double sigma) {
        const double on_line = close * (1.0 - sigma * sigma);
        if (!profile) return on_line;
        const double x = profile->first_beyond(sigma * sigma * rho * rho);
        return x > 0.0 && x < close ? x : on_line;
    };
    const vec2 c = centroid(end);
    // A section around its centroid shrinks about it; one that is not (a ring, several
    // contours) thins, each part toward its own middle: D − (1 − σ)ρ (ρ its inradius, within the
    // reach; a larger one shrinks about the centroid all the same).
    const bool solid = sample(d, g, c.x, c.y, reach) > 0.0 || !size.inradius;
    // Under a lid the sections shrink along the line of ρ² (not at all when they do not) up
    // to the lid, with no knot beyond it, so the walls run straight into the lid's edge.
    std::vector<double> sigmas{0.75, 0.5, 0.25};
    if (std::isfinite(cap.lid)) {
        sigmas.clear();
        for (double f : {1.0 / 3.0, 2.0 / 3.0, 1.0}) {
            cap.delta.push_back(f * cap.lid);
            sigmas.push_back(std::sqrt(std::max(0.0, 1.0 - f * cap.lid / line_close)));
        }
    }
    for (double sigma : sigmas) {
        if (!std::isfinite(cap.lid)) cap.delta.push_back(knot(sigma));
        std::vector<float> image(d.size());
        tbb::parallel_for(0, g.dims.y, [&](int j) {
            for (int i = 0; i < g.dims.x; ++i) {
                const std::size_t q = std::size_t(j) * g.dims.x + i;
                if (!solid) {
                    image[q] = float(d[q] - (1.0 - sigma) * rho);
                    continue;
                }
                const vec2 p(i * g.spacing.x, j * g.spacing.y);
                const vec2 from = c + (p - c) / sigma;
                image[q] = float(sigma * sample(d, g, from.x, from.y, reach));
            }
        });
        cap.images.push_back(std::move(image));
    }
    if (std::isfinite(cap.lid)) return cap;
    // Beyond the tip every sample is outside.
    cap.delta.push_back(1.25 * close);
    std::vector<float> beyond(cap.images.back());
    for (float& v : beyond) v = float(v - std::max(rho, 0.5 * gap));
    cap.images.push_back(std::move(beyond));
    return cap;
}

// The slope at each knot of the profile through `k`, per sample (see contour_field.h).
std::vector<float> slopes(const std::vector<Knot>& k, std::size_t i, std::size_t per) {
    std::vector<float> m(per);
    for (std::size_t q = 0; q < per; ++q) {
        if (i == 0 || i + 1 == k.size()) {
            const std::size_t a = i == 0 ? 0 : i - 1;
            m[q] = float((k[a + 1].d[q] - k[a].d[q]) / (k[a + 1].w - k[a].w));
            continue;
        }
        const double hl = k[i].w - k[i - 1].w, hr = k[i + 1].w - k[i].w;
        const double left = (k[i].d[q] - k[i - 1].d[q]) / hl,
                     right = (k[i + 1].d[q] - k[i].d[q]) / hr;
        double s = (right * hl + left * hr) / (hl + hr);
        if (left * right >= 0.0) {
            const double limit = 3.0 * std::min(std::abs(left), std::abs(right));
            s = std::clamp(s, -limit, limit);
        }
        m[q] = float(s);
    }
    return m;
}

void fill_cubic(const std::vector<ContourPlane>& planes, const std::vector<std::vector<float>>& d,
                const ContourFieldGrid& g, double band, double reach, double single_gap,
                float* out) {
    const std::size_t n = planes.size();
    const Cap below =
        make_cap(planes.front(), n > 1 ? &planes[1] : nullptr, n > 2 ? &planes[2] : nullptr,
                 d.front(), n > 1 ? &d[1] : nullptr, n > 2 ? &d[2] : nullptr, g, single_gap, reach);
    const Cap above = make_cap(
        planes.back(), n > 1 ? &planes[n - 2] : nullptr, n > 2 ? &planes[n - 3] : nullptr, d.back(),
        n > 1 ? &d[n - 2] : nullptr, n > 2 ? &d[n - 3] : nullptr, g, single_gap, reach);
    std::vector<Knot> k;
    for (std::size_t c = below.delta.size(); c-- > 0;)
        k.push_back({planes.front().w - below.delta[c], below.images[c].data()});
    for (std::size_t i = 0; i < n; ++i) k.push_back({planes[i].w, d[i].data()});
    for (std::size_t c = 0; c < above.delta.size(); ++c)
        k.push_back({planes.back().w + above.delta[c], above.images[c].data()});
    const std::size_t per = std::size_t(g.dims.x) * g.dims.y;
    std::vector<std::vector<float>> m(k.size());
    tbb::parallel_for(std::size_t(0), k.size(), [&](std::size_t i) { m[i] = slopes(k, i, per); });
    tbb::parallel_for(0, g.dims.z, [&](int slice) {
        const double w = slice * g.spacing.z;
        float* o = out + std::size_t(slice) * per;
        // Beyond an end plane its lid bounds the field (infinite without one); on the planes
        // the field stays their distance.
        const double lid =
            std::min(w < planes.front().w ? w - (planes.front().w - below.lid) : HUGE_VAL,
                     w > planes.back().w ? planes.back().w + above.lid - w : HUGE_VAL);
        const auto clamped = [&](double v) {
            return float(std::clamp(std::min(v, lid), -band, band));
        };
        // Beyond the virtual planes the profile falls on as it falls between them.
        if (w <= k.front().w || w >= k.back().w) {
            const std::size_t a = w <= k.front().w ? 0 : k.size() - 2;
            const double x = w <= k.front().w ? w - k[0].w : w - k.back().w;
            const float* end = w <= k.front().w ? k[0].d : k.back().d;
            for (std::size_t q = 0; q < per; ++q) {
                const double s = (k[a + 1].d[q] - k[a].d[q]) / (k[a + 1].w - k[a].w);
                o[q] = clamped(end[q] + s * x);
            }
            return;
        }
        std::size_t s = 0;
        while (k[s + 1].w <= w) ++s;
        const double h = k[s + 1].w - k[s].w, t = (w - k[s].w) / h;
        const double t2 = t * t, t3 = t2 * t;
        const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2,
                     h11 = t3 - t2;
        const float *d0 = k[s].d, *d1 = k[s + 1].d, *m0 = m[s].data(), *m1 = m[s + 1].data();
        for (std::size_t q = 0; q < per; ++q)
            o[q] = clamped(h00 * d0[q] + h10 * h * m0[q] + h01 * d1[q] + h11 * h * m1[q]);
    });
}

void fill_linear(const std::vector<ContourPlane>& planes, const std::vector<std::vector<float>>& d,
                 const ContourFieldGrid& g, double band, double single_gap, float* out) {
    const std::size_t n = planes.size();
    const double half_gap =
        n > 1 ? 0.5 * (planes.back().w - planes.front().w) / double(n - 1) : 0.5 * single_gap;
    const std::size_t per = std::size_t(g.dims.x) * g.dims.y;
    tbb::parallel_for(0, g.dims.z, [&](int slice) {
        const double w = slice * g.spacing.z;
        const auto hi = std::lower_bound(planes.begin(), planes.end(), w,
                                         [](const ContourPlane& p, double x) { return p.w < x; });
        std::size_t a = 0, b = 0;
        double t = 0.0;
        if (hi == planes.end()) {
            a = b = n - 1;
        } else if (hi != planes.begin()) {
            b = std::size_t(hi - planes.begin());
            a = b - 1;
            t = (w - planes[a].w) / (planes[b].w - planes[a].w);
        }
        const double cap =
            std::min(w - (planes.front().w - half_gap), (planes.back().w + half_gap) - w);
        float* o = out + std::size_t(slice) * per;
        for (std::size_t q = 0; q < per; ++q) {
            const double v = (1.0 - t) * d[a][q] + t * d[b][q];
            o[q] = float(std::clamp(std::min(v, cap), -band, band));
        }
    });
}

}  // namespace

const char* contour_interpolation_name(ContourInterpolation m) {
    return m == ContourInterpolation::cubic ? "cubic" : "linear";
}

bool parse_contour_interpolation(const std::string& name, ContourInterpolation& out) {
    if (name == "cubic")
        out = ContourInterpolation::cubic;
    else if (name == "linear")
        out = ContourInterpolation::linear;
    else
        return false;
    return true;
}

void fill_contour_field(const std::vector<ContourPlane>& drawn, const ContourFieldGrid& grid,
                        double band, double single_gap, ContourInterpolation method, float* out) {
    // Contours traced on pixel edges are their pixels' boundary; the anatomy's runs through the
    // middles of those edges (pixel_staircase.h).
    std::vector<ContourPlane> planes = drawn;
    for (ContourPlane& p : planes) smooth_pixel_staircases(p);
    const std::size_t n = planes.size();
    // Each plane's distance image once. The three planes at each end reach past the band by
    // their equivalent radius (at most 30 mm more): the caps read their distances inside (the
    // sections' sizes and the scaled sections' distances, which shape the cap's profile).
    const auto ends = [&](std::size_t i) {
        return method == ContourInterpolation::cubic && (i < 3 || i + 3 >= n);
    };
    double reach = band;
    for (std::size_t i = 0; i < n; ++i)
        if (ends(i))
            reach = std::max(
                reach,
                band + std::min(30.0, std::sqrt(std::max(enclosed_area(planes[i]), 0.0) / M_PI)));
    std::vector<std::vector<float>> d(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        d[i] = plane_distance_image(planes[i], grid.dims.x, grid.dims.y, grid.spacing.x,
                                    grid.spacing.y, ends(i) ? reach : band);
    });
    if (method == ContourInterpolation::cubic)
        fill_cubic(planes, d, grid, band, reach, single_gap, out);
    else
        fill_linear(planes, d, grid, band, single_gap, out);
}

}  // namespace isoink
