#include "surface/trilinear_roots.h"

#include "volume/voxel_view.h"

#include <algorithm>
#include <cmath>

namespace isoink {
namespace {

double value_at(const CellSegment& seg, double s) {
    vec3 u = seg.entry + s * seg.dir;
    u = glm::clamp(u, vec3(0.0), vec3(1.0));
    return VoxelView<float>::trilinear(seg.v, u);
}

double cubic(const double c[4], double s) { return ((c[3] * s + c[2]) * s + c[1]) * s + c[0]; }
double cubic_slope(const double c[4], double s) { return (3.0 * c[3] * s + 2.0 * c[2]) * s + c[1]; }

// Roots of the derivative 3 c3 s² + 2 c2 s + c1 strictly inside (0, s_max), ascending.
int derivative_roots(const double c[4], double s_max, double out[2]) {
    const double a = 3.0 * c[3], b = 2.0 * c[2], cc = c[1];
    double r[2];
    int n = 0;
    const double scale = std::abs(a) * s_max + std::abs(b);
    if (std::abs(a) * s_max <= 1e-14 * (scale + std::abs(cc) / s_max)) {
        if (b != 0.0) r[n++] = -cc / b;
    } else {
        const double disc = b * b - 4.0 * a * cc;
        if (disc >= 0.0) {
            // The stable pair: q = −(b + sign(b)√disc)/2, roots q/a and cc/q.
            const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
            r[n++] = q / a;
            if (q != 0.0) r[n++] = cc / q;
        }
    }
    int m = 0;
    for (int i = 0; i < n; ++i)
        if (r[i] > 0.0 && r[i] < s_max && std::isfinite(r[i])) out[m++] = r[i];
    if (m == 2 && out[0] > out[1]) std::swap(out[0], out[1]);
    return m;
}

// The root in (lo, hi], where sign(lo) = lo_positive ≠ sign(hi). Newton steps on the cubic
// (monotone on the bracket), kept inside a bracket that the robust sign shrinks at every step;
// a step that would leave the bracket becomes a bisection. A step within the tolerance is the
// answer wherever it lands: at the root the step rounds onto s, which the bracket has just been
// moved to, so "strictly inside" would turn a converged search into forty bisections. At most
// 60 steps.
double refine(const CellSegment& seg, const double c[4], double lo, double hi, bool lo_positive) {
    const double tol = 1e-12 * std::max(seg.s_max, 1e-300);
    double s = 0.5 * (lo + hi);
    for (int it = 0; it < 60 && hi - lo > tol; ++it) {
        if ((value_at(seg, s) >= 0.0) == lo_positive)
            lo = s;
        else
            hi = s;
        const double slope = cubic_slope(c, s);
        if (slope != 0.0) {
            const double next = s - cubic(c, s) / slope;
            if (std::abs(next - s) <= tol) {
                s = next;
                break;
            }
            if (next > lo && next < hi) {
                s = next;
                continue;
            }
        }
        s = 0.5 * (lo + hi);
    }
    return std::clamp(s, lo, hi);
}

}  // namespace

void cell_cubic(const CellSegment& seg, double c[4]) {
    // Each corner weight is a product of three linear factors (a + b s) along the ray. The four
    // sums run as two pairs of SSE2 lanes, (c0, c3) and (c1, c2), each lane with the operations
    // of the scalar sum in the same order, so the coefficients are those bits.
    using pair = double __attribute__((vector_size(16)));
    const vec3& e = seg.entry;
    const vec3& d = seg.dir;
    const pair lo_x = {1.0 - e.x, -d.x}, hi_x = {e.x, d.x};
    const pair lo_y = {1.0 - e.y, -d.y}, hi_y = {e.y, d.y};
    const pair lo_z = {1.0 - e.z, -d.z}, hi_z = {e.z, d.z};
    pair c03 = {0.0, 0.0}, c12 = {0.0, 0.0};
    for (int n = 0; n < 8; ++n) {
        const pair x = (n & 1) ? hi_x : lo_x;  // (a_x, b_x)
        const pair y = (n & 2) ? hi_y : lo_y;
        const pair z = (n & 4) ? hi_z : lo_z;
        const pair xs = {x[1], x[0]}, ys = {y[1], y[0]}, zs = {z[1], z[0]};
        const double v = seg.v[n];
        // c0 += v·ax·ay·az, c3 += v·bx·by·bz
        c03 += v * x * y * z;
        // c1 += v·(bx·ay·az + ax·by·az + ax·ay·bz), c2 += v·(ax·by·bz + bx·ay·bz + bx·by·az)
        c12 += v * (xs * y * z + x * ys * z + x * y * zs);
    }
    c[0] = c03[0];
    c[1] = c12[0];
    c[2] = c12[1];
    c[3] = c03[1];
}

int cell_roots(const CellSegment& seg, bool& positive, double roots[3], bool rising[3]) {
    bool any_pos = false, any_neg = false;
    for (int n = 0; n < 8; ++n) {
        any_pos |= seg.v[n] >= 0.0;
        any_neg |= seg.v[n] < 0.0;
    }
    if (!any_neg || !any_pos) {
        // No root inside, but the side carried in may be the other one: it was evaluated in the
        // previous cell at the shared face, and where that face's samples are exactly the
        // isovalue (a face of zeros in a structure's field) its rounding decides the side. The
        // face's samples are this cell's, all on one side, so the crossing is at the entry
        // face: reported here, once, instead of lost between the two cells.
        if (positive == any_pos) return 0;
        positive = any_pos;
        roots[0] = 0.0;
        if (rising) rising[0] = any_pos;
        return 1;
    }
    double c[4];
    cell_cubic(seg, c);
    // The cubic's Bernstein coefficients on [0, s_max] bound it: when all four lie clearly on
    // the carried side, the convex-combination signs at the breaks below would all agree with it
    // too, so the answer (no root, the sign unchanged) is known without them. The margin, far
    // above the rounding of either form, keeps that exact.
    {
        const double h = seg.s_max, a1 = c[1] * h, a2 = c[2] * h * h, a3 = c[3] * h * h * h;
        const double b1 = c[0] + a1 / 3.0, b2 = c[0] + (2.0 * a1 + a2) / 3.0;
        const double b3 = c[0] + a1 + a2 + a3;
        double scale = 0.0;
        for (int n = 0; n < 8; ++n) scale = std::max(scale, std::abs(seg.v[n]));
        const double m = 1e-9 * scale;
        const double lo = std::min({c[0], b1, b2, b3}), hi = std::max({c[0], b1, b2, b3});
        if (positive ? lo > m : hi < -m) return 0;
    }
    double breaks[4];
    int nb = derivative_roots(c, seg.s_max, breaks);
    breaks[nb++] = seg.s_max;
    int count = 0;
    double a = 0.0;
    for (int i = 0; i < nb; ++i) {
        const double b = breaks[i];
        const bool b_positive = value_at(seg, b) >= 0.0;
        if (b_positive != positive) {
            roots[count] = refine(seg, c, a, b, positive);
            if (rising) rising[count] = b_positive;
            ++count;
            positive = b_positive;
        }
        a = b;
    }
    return count;
}

}  // namespace isoink
