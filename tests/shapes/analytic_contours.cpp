#include "shapes/analytic_contours.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace isoink::test {
namespace {

constexpr int arc_points = 160;

std::vector<vec2> ellipse(vec2 c, double a, double b) {
    std::vector<vec2> p;
    for (int i = 0; i < arc_points; ++i) {
        const double t = 2.0 * M_PI * i / arc_points;
        p.emplace_back(c.x + a * std::cos(t), c.y + b * std::sin(t));
    }
    return p;
}

// Points spread evenly over the unit sphere (a Fibonacci lattice).
std::vector<vec3> sphere_directions(int n) {
    std::vector<vec3> d;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
        d.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
    }
    return d;
}

double percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

}  // namespace

AnalyticShape ellipsoid(vec3 c, vec3 r) {
    AnalyticShape s;
    s.name = "ellipsoid";
    s.lo = c - r;
    s.hi = c + r;
    s.inside = [=](const vec3& p) { return glm::dot((p - c) / r, (p - c) / r) < 1.0; };
    s.section = [=](double z) {
        const double q = 1.0 - (z - c.z) * (z - c.z) / (r.z * r.z);
        std::vector<std::vector<vec2>> out;
        if (q > 0) out.push_back(ellipse(vec2(c), r.x * std::sqrt(q), r.y * std::sqrt(q)));
        return out;
    };
    for (const vec3& u : sphere_directions(4000))
        s.points.push_back({c + r * u, glm::normalize(u / r)});
    return s;
}

AnalyticShape torus(vec3 c, double major, double minor) {
    AnalyticShape s;
    s.name = "torus";
    s.lo = c - vec3(major + minor, major + minor, minor);
    s.hi = c + vec3(major + minor, major + minor, minor);
    s.inside = [=](const vec3& p) {
        const vec3 d = p - c;
        const double rho = std::hypot(d.x, d.y) - major;
        return rho * rho + d.z * d.z < minor * minor;
    };
    s.section = [=](double z) {
        const double q = minor * minor - (z - c.z) * (z - c.z);
        std::vector<std::vector<vec2>> out;
        if (q > 0) {
            out.push_back(ellipse(vec2(c), major + std::sqrt(q), major + std::sqrt(q)));
            out.push_back(ellipse(vec2(c), major - std::sqrt(q), major - std::sqrt(q)));
        }
        return out;
    };
    const int nu = 120, nv = 48;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const double u = 2 * M_PI * i / nu, v = 2 * M_PI * (j + 0.5) / nv;
            const vec3 n(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
            s.points.push_back({c + major * vec3(std::cos(u), std::sin(u), 0) + minor * n, n});
        }
    return s;
}

AnalyticShape merging_spheres(vec3 c, double r, double e, double crease_mm) {
    AnalyticShape s;
    s.name = "merging spheres";
    const vec3 a = c - vec3(e, 0, 0), b = c + vec3(e, 0, 0);
    s.lo = a - vec3(r);
    s.hi = b + vec3(r);
    s.inside = [=](const vec3& p) {
        return glm::dot(p - a, p - a) < r * r || glm::dot(p - b, p - b) < r * r;
    };
    s.section = [=](double z) {
        const double q = r * r - (z - c.z) * (z - c.z);
        std::vector<std::vector<vec2>> out;
        if (q <= 0) return out;
        const double rho = std::sqrt(q);
        if (rho <= e) {  // apart
            out.push_back(ellipse(vec2(a), rho, rho));
            out.push_back(ellipse(vec2(b), rho, rho));
            return out;
        }
        // One outline: the left circle's arc outside the right one, then the right's.
        const double t0 = std::atan2(std::sqrt(rho * rho - e * e), e);
        std::vector<vec2> p;
        for (int i = 0; i <= arc_points; ++i) {
            const double t = t0 + (2 * M_PI - 2 * t0) * i / arc_points;
            p.emplace_back(a.x + rho * std::cos(t), a.y + rho * std::sin(t));
        }
        for (int i = 1; i < arc_points; ++i) {
            const double t = -(M_PI - t0) + 2 * (M_PI - t0) * i / arc_points;
            p.emplace_back(b.x + rho * std::cos(t), b.y + rho * std::sin(t));
        }
        out.push_back(p);
        return out;
    };
    const double crease_r = std::sqrt(r * r - e * e);
    for (const vec3& u : sphere_directions(3000))
        for (const vec3& centre : {a, b}) {
            const vec3 p = centre + r * u;
            const vec3 other = centre == a ? b : a;
            if (glm::length(p - other) < r) continue;
            // The crease: the circle x = c.x, ρ = crease_r.
            const double off = std::hypot(p.x - c.x, std::hypot(p.y - c.y, p.z - c.z) - crease_r);
            if (off < crease_mm) continue;
            s.points.push_back({p, u});
        }
    return s;
}

double SampledField::at(const vec3& p) const {
    const vec3 q = glm::clamp((p - origin) / grid.spacing, vec3(0.0), vec3(grid.dims - 1));
    const ivec3 i = glm::min(ivec3(glm::floor(q)), glm::max(grid.dims - 2, ivec3(0)));
    const vec3 t = q - vec3(i);
    const auto v = [&](int x, int y, int z) {
        return double(values[(std::size_t(z) * grid.dims.y + y) * grid.dims.x + x]);
    };
    double out = 0;
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
                out += (dx ? t.x : 1 - t.x) * (dy ? t.y : 1 - t.y) * (dz ? t.z : 1 - t.z) *
                       v(std::min(i.x + dx, grid.dims.x - 1), std::min(i.y + dy, grid.dims.y - 1),
                         std::min(i.z + dz, grid.dims.z - 1));
    return out;
}

vec3 SampledField::gradient(const vec3& p) const {
    const vec3 q = glm::clamp((p - origin) / grid.spacing, vec3(0.0), vec3(grid.dims - 1));
    const ivec3 i = glm::min(ivec3(glm::floor(q)), glm::max(grid.dims - 2, ivec3(0)));
    const vec3 t = q - vec3(i);
    const auto v = [&](ivec3 n) {
        n = glm::clamp(n, ivec3(0), grid.dims - 1);
        return double(values[(std::size_t(n.z) * grid.dims.y + n.y) * grid.dims.x + n.x]);
    };
    vec3 out(0.0);
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
                const ivec3 n = i + ivec3(dx, dy, dz);
                vec3 g;
                for (int a = 0; a < 3; ++a) {
                    ivec3 e(0);
                    e[a] = 1;
                    g[a] = (v(n + e) - v(n - e)) / (2.0 * grid.spacing[a]);
                }
                out += (dx ? t.x : 1 - t.x) * (dy ? t.y : 1 - t.y) * (dz ? t.z : 1 - t.z) * g;
            }
    return out;
}

SampledField reconstruct(const AnalyticShape& s, double gap, double phase, double spacing,
                         ContourInterpolation method) {
    const double band = 4.0;
    SampledField f;
    f.origin = s.lo - vec3(band + 2 * spacing);
    const vec3 extent = s.hi - s.lo + 2.0 * vec3(band + 2 * spacing);
    f.grid.spacing = vec3(spacing);
    f.grid.dims = ivec3(glm::ceil(extent / spacing)) + 1;
    std::vector<ContourPlane> planes;
    for (double z = s.lo.z + phase * gap; z < s.hi.z; z += gap) {
        ContourPlane p;
        p.w = z - f.origin.z;
        for (auto poly : s.section(z)) {
            for (vec2& q : poly) q -= vec2(f.origin);
            p.polygons.push_back(poly);
        }
        if (!p.polygons.empty()) planes.push_back(p);
    }
    f.values.resize(std::size_t(f.grid.dims.x) * f.grid.dims.y * f.grid.dims.z);
    fill_contour_field(planes, f.grid, band, gap, method, f.values.data());
    return f;
}

FieldMeasures measure(const AnalyticShape& s, const SampledField& f) {
    FieldMeasures m;
    std::vector<double> angles, distances;
    for (const SurfacePoint& sp : s.points) {
        const vec3 g = f.gradient(sp.p);
        const double len = glm::length(g);
        angles.push_back(len > 0 ? std::acos(std::clamp(glm::dot(-g / len, sp.n), -1.0, 1.0)) *
                                       180.0 / M_PI
                                 : 180.0);
        // The field's zero nearest the point along the true normal.
        double best = 3.0, prev = f.at(sp.p - 3.0 * sp.n);
        for (double t = -2.95; t <= 3.0; t += 0.05) {
            const double v = f.at(sp.p + t * sp.n);
            if ((v > 0) != (prev > 0)) {
                const double root = t - 0.05 * v / (v - prev);
                if (std::abs(root) < std::abs(best)) best = root;
            }
            prev = v;
        }
        distances.push_back(std::abs(best));
        if (std::getenv("ISOINK_DEBUG_POINTS"))
            std::printf("pt %.3f %.3f %.3f %.3f %.3f\n", sp.p.x, sp.p.y, sp.p.z, angles.back(),
                        distances.back());
    }
    double sum = 0;
    for (double a : angles) sum += a;
    m.normal_mean_deg = sum / double(angles.size());
    m.normal_p95_deg = percentile(angles, 0.95);
    m.distance_p95_mm = percentile(distances, 0.95);
    m.distance_max_mm = percentile(distances, 1.0);
    // Silhouettes: pixels of 0.25 mm, the column sampled every 0.1 mm.
    const auto iou = [&](int axis) {
        const int u = axis == 2 ? 0 : 1, v = axis == 2 ? 1 : 2;
        const vec3 lo = s.lo - vec3(1.0), hi = s.hi + vec3(1.0);
        std::size_t both = 0, either = 0;
        for (double a = lo[u]; a <= hi[u]; a += 0.25)
            for (double b = lo[v]; b <= hi[v]; b += 0.25) {
                bool truth = false, field = false;
                for (double c = lo[axis]; c <= hi[axis] && !(truth && field); c += 0.1) {
                    vec3 p;
                    p[u] = a;
                    p[v] = b;
                    p[axis] = c;
                    truth = truth || s.inside(p);
                    field = field || f.at(p) > 0;
                }
                both += truth && field;
                either += truth || field;
            }
        return either ? double(both) / double(either) : 1.0;
    };
    m.iou_top = iou(2);
    m.iou_side = iou(0);
    return m;
}

}  // namespace isoink::test
