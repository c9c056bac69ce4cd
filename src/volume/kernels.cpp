#include "volume/kernels.h"

#include "core/memory.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace isoink {
namespace {

// Weights of the N samples at offsets 1 − N/2 … N/2 for a point t ∈ [0, 1) past sample 0,
// with their first and second derivatives in t.
template <int N>
struct TapWeights {
    double w[N], d1[N], d2[N];
};
using CubicWeights = TapWeights<4>;

CubicWeights catmull_rom(double t) {
    const double t2 = t * t, t3 = t2 * t;
    return {{0.5 * (-t3 + 2 * t2 - t), 0.5 * (3 * t3 - 5 * t2 + 2), 0.5 * (-3 * t3 + 4 * t2 + t),
             0.5 * (t3 - t2)},
            {0.5 * (-3 * t2 + 4 * t - 1), 0.5 * (9 * t2 - 10 * t), 0.5 * (-9 * t2 + 8 * t + 1),
             0.5 * (3 * t2 - 2 * t)},
            {0.5 * (-6 * t + 4), 0.5 * (18 * t - 10), 0.5 * (-18 * t + 8), 0.5 * (6 * t - 2)}};
}

CubicWeights bspline(double t) {
    const double t2 = t * t, t3 = t2 * t, s = 1.0 - t;
    return {{s * s * s / 6, (3 * t3 - 6 * t2 + 4) / 6, (-3 * t3 + 3 * t2 + 3 * t + 1) / 6, t3 / 6},
            {-0.5 * s * s, 0.5 * (3 * t2 - 4 * t), 0.5 * (-3 * t2 + 2 * t + 1), 0.5 * t2},
            {s, 3 * t - 2, -3 * t + 1, t}};
}

// An even kernel of support [−3, 3] made of three degree-6 pieces, piece p on |x| ∈ [p, p + 1]
// written in the local u = |x| − p: k(|x|) = Σ_j c[p][j] u^j.
using HexPieces = double[3][7];

// The quintic B-spline β5: (3 − |x|)⁵ / 120 on [2, 3], C4, approximating (β5(0) = 11/20).
constexpr HexPieces bspline5_pieces = {
    {11.0 / 20, 0, -1.0 / 2, 0, 1.0 / 4, -1.0 / 12, 0},
    {13.0 / 60, -5.0 / 12, 1.0 / 6, 1.0 / 6, -1.0 / 6, 1.0 / 24, 0},
    {1.0 / 120, -1.0 / 24, 1.0 / 12, -1.0 / 12, 1.0 / 24, -1.0 / 120, 0}};

// Teem's C4 hexic: the unique even piecewise hexic on [−3, 3] that is C4 everywhere (with its
// derivatives 0 … 4 vanishing at ±3) and reproduces polynomials up to degree 3; approximating
// (k(0) = 69/80). Solved from those conditions and checked against nrrdKernelC4Hexic.
constexpr HexPieces c4hexic_pieces = {
    {69.0 / 80, 0, -23.0 / 16, 0, 19.0 / 16, -7.0 / 12, 1.0 / 16},
    {11.0 / 120, -2.0 / 3, 19.0 / 24, 1.0 / 6, -19.0 / 24, 23.0 / 48, -3.0 / 32},
    {-11.0 / 480, 1.0 / 12, -7.0 / 96, -1.0 / 12, 19.0 / 96, -2.0 / 15, 1.0 / 32}};

// k, k', k'' of one piece at local u (Horner).
inline void piece_at(const double* c, double u, double& k, double& dk, double& ddk) {
    k = c[6];
    dk = 6 * c[6];
    ddk = 30 * c[6];
    for (int j = 5; j >= 0; --j) {
        k = k * u + c[j];
        if (j >= 1) dk = dk * u + j * c[j];
        if (j >= 2) ddk = ddk * u + j * (j - 1) * c[j];
    }
}

// Taps at offsets −2 … 3: |x| = t + 2, t + 1, t (increasing with t) and 1 − t, 2 − t, 3 − t
// (decreasing, so the first derivative changes sign).
TapWeights<6> hex_weights(const HexPieces& pieces, double t) {
    TapWeights<6> w;
    for (int o = 0; o < 6; ++o) {
        const int offset = o - 2;
        const bool rising = offset <= 0;
        const int piece = rising ? -offset : offset - 1;
        double k, dk, ddk;
        piece_at(pieces[piece], rising ? t : 1.0 - t, k, dk, ddk);
        w.w[o] = k;
        w.d1[o] = rising ? dk : -dk;
        w.d2[o] = ddk;
    }
    return w;
}

// The cell and the offset in it of one coordinate, clamped to the lattice.
inline void split(double x, int n, int& i, double& t) {
    x = std::fmin(std::fmax(x, 0.0), double(n - 1));
    i = std::min(int(x), std::max(n - 2, 0));
    t = x - i;
}

// A tap's sample index on a lattice of n: the edge sample repeats (samples), or the lattice
// mirrors about its edge samples (prefiltered coefficients, which assume that extension).
inline int clamp_tap(int i, int n) { return std::clamp(i, 0, n - 1); }
inline int mirror_tap(int i, int n) {
    if (n == 1) return 0;
    while (i < 0 || i > n - 1) i = i < 0 ? -i : 2 * (n - 1) - i;
    return i;
}

// The tensor product of one N-tap kernel; `weights(t)` gives its TapWeights<N>, `tap(i, n)` the
// index read for a tap outside the lattice (taken once per axis). With `hessian` false the
// Hessian is left zero and its sums are skipped (half the work).
template <int N, class Sample, class Weights>
Derivatives separable_at(const Sample& sample, const ivec3& dims, const vec3& p,
                         const Weights& weights, bool hessian, int (*tap)(int, int)) {
    constexpr int first = 1 - N / 2;
    int at[3][N];
    TapWeights<N> w[3];
    for (int a = 0; a < 3; ++a) {
        int i;
        double t;
        split(p[a], dims[a], i, t);
        w[a] = weights(t);
        for (int k = 0; k < N; ++k) at[a][k] = tap(i + k + first, dims[a]);
    }
    Derivatives d;
    double h[6] = {0, 0, 0, 0, 0, 0};  // xx yy zz xy xz yz
    for (int c = 0; c < N; ++c) {
        const int z = at[2][c];
        for (int b = 0; b < N; ++b) {
            const int y = at[1][b];
            // Sums over x of v·w, v·w', v·w'' for this row.
            double r0 = 0, r1 = 0, r2 = 0;
            for (int a = 0; a < N; ++a) {
                const double v = sample(at[0][a], y, z);
                r0 += v * w[0].w[a];
                r1 += v * w[0].d1[a];
                if (hessian) r2 += v * w[0].d2[a];
            }
            const double wy = w[1].w[b], dy = w[1].d1[b], ddy = w[1].d2[b];
            const double wz = w[2].w[c], dz = w[2].d1[c], ddz = w[2].d2[c];
            d.value += r0 * wy * wz;
            d.gradient.x += r1 * wy * wz;
            d.gradient.y += r0 * dy * wz;
            d.gradient.z += r0 * wy * dz;
            if (!hessian) continue;
            h[0] += r2 * wy * wz;
            h[1] += r0 * ddy * wz;
            h[2] += r0 * wy * ddz;
            h[3] += r1 * dy * wz;
            h[4] += r1 * wy * dz;
            h[5] += r0 * dy * dz;
        }
    }
    d.hessian = mat3(h[0], h[3], h[4], h[3], h[1], h[5], h[4], h[5], h[2]);
    return d;
}

// Every kernel but trilinear.
template <class Sample>
Derivatives smooth_at(const Sample& sample, const ivec3& dims, const vec3& p, Kernel kernel,
                      bool hessian, int (*tap)(int, int) = clamp_tap) {
    switch (kernel) {
        case Kernel::catmull_rom:
            return separable_at<4>(sample, dims, p, catmull_rom, hessian, tap);
        case Kernel::bspline5:
            return separable_at<6>(
                sample, dims, p, [](double t) { return hex_weights(bspline5_pieces, t); }, hessian,
                tap);
        case Kernel::c4hexic:
            return separable_at<6>(
                sample, dims, p, [](double t) { return hex_weights(c4hexic_pieces, t); }, hessian,
                tap);
        default:
            return separable_at<4>(sample, dims, p, bspline, hessian, tap);
    }
}

// Trilinear interpolation of central-difference gradients; the Hessian is the derivative of that
// interpolated gradient field, symmetrised (piecewise linear, discontinuous across cells).
template <class Sample>
Derivatives trilinear_at(const Sample& sample, const ivec3& dims, const vec3& p) {
    int i[3];
    double t[3];
    for (int a = 0; a < 3; ++a) split(p[a], dims[a], i[a], t[a]);
    auto grad = [&](int x, int y, int z) {
        const ivec3 q(x, y, z);
        vec3 g;
        for (int a = 0; a < 3; ++a) {
            ivec3 lo = q, hi = q;
            lo[a] = std::max(q[a] - 1, 0);
            hi[a] = std::min(q[a] + 1, dims[a] - 1);
            g[a] = hi[a] == lo[a]
                       ? 0.0
                       : (sample(hi.x, hi.y, hi.z) - sample(lo.x, lo.y, lo.z)) / (hi[a] - lo[a]);
        }
        return g;
    };
    Derivatives d;
    mat3 dg(0.0);  // column a: ∂g/∂x_a
    for (int n = 0; n < 8; ++n) {
        const int o[3] = {n & 1, (n >> 1) & 1, (n >> 2) & 1};
        const int x = std::min(i[0] + o[0], dims.x - 1), y = std::min(i[1] + o[1], dims.y - 1),
                  z = std::min(i[2] + o[2], dims.z - 1);
        double w[3], dw[3];
        for (int a = 0; a < 3; ++a) {
            w[a] = o[a] ? t[a] : 1.0 - t[a];
            dw[a] = o[a] ? 1.0 : -1.0;
        }
        const double weight = w[0] * w[1] * w[2];
        const vec3 g = grad(x, y, z);
        d.value += weight * sample(x, y, z);
        d.gradient += weight * g;
        dg[0] += dw[0] * w[1] * w[2] * g;
        dg[1] += w[0] * dw[1] * w[2] * g;
        dg[2] += w[0] * w[1] * dw[2] * g;
    }
    d.hessian = 0.5 * (dg + glm::transpose(dg));
    return d;
}

}  // namespace

const char* kernel_name(Kernel k) {
    switch (k) {
        case Kernel::trilinear:
            return "trilinear";
        case Kernel::catmull_rom:
            return "catmull-rom";
        case Kernel::bspline3:
            return "bspline3";
        case Kernel::bspline5:
            return "bspline5";
        case Kernel::c4hexic:
            return "c4hexic";
    }
    return "?";
}

std::string kernel_names() {
    std::string out;
    for (Kernel k : all_kernels()) out += (out.empty() ? "" : ", ") + std::string(kernel_name(k));
    return out;
}

bool parse_kernel(const std::string& text, Kernel& out) {
    for (Kernel k : all_kernels())
        if (text == kernel_name(k)) {
            out = k;
            return true;
        }
    if (text != "catmull_rom") return false;
    out = Kernel::catmull_rom;
    return true;
}

int kernel_radius(Kernel k) {
    return k == Kernel::trilinear ? 1 : k == Kernel::bspline5 || k == Kernel::c4hexic ? 3 : 2;
}

std::vector<double> prefilter_poles(Kernel k) {
    // The kernel's samples at the integers, Σ_n k(n) zⁿ, are symmetric; with w = z + 1/z their
    // roots come from a quadratic in w, and each pole is the root of z² − w z + 1 inside |z| < 1.
    auto pole = [](double w) { return 0.5 * w - std::copysign(std::sqrt(0.25 * w * w - 1.0), w); };
    switch (k) {
        case Kernel::bspline3:  // (z + 4 + 1/z) / 6
            return {pole(-4.0)};
        case Kernel::bspline5:  // (z² + 26 z + 66 + 26/z + 1/z²) / 120: w² + 26 w + 64 = 0
            return {pole(-13.0 + std::sqrt(105.0)), pole(-13.0 - std::sqrt(105.0))};
        case Kernel::c4hexic:  // (−11 z² + 44 z + 414 + 44/z − 11/z²) / 480: w² − 4 w − 436/11 = 0
            return {pole(2.0 - std::sqrt(480.0 / 11.0)), pole(2.0 + std::sqrt(480.0 / 11.0))};
        default:
            return {};
    }
}

namespace {

// One line of n samples, `stride` apart, filtered in place by every pole.
void prefilter_line(double* base, std::size_t stride, int n, const std::vector<double>& poles,
                    double gain, std::vector<double>& line) {
    line.resize(std::size_t(n));
    for (int k = 0; k < n; ++k) line[k] = base[k * stride] * gain;
    for (double z : poles) {
        // Causal initialisation for mirror boundaries: the sum over the mirrored line,
        // truncated where z^k is negligible, or in closed form for a line shorter than that.
        const int horizon = int(std::ceil(std::log(1e-15) / std::log(std::abs(z))));
        double sum = line[0], zk = z;
        if (horizon < n) {
            for (int k = 1; k < horizon; ++k, zk *= z) sum += zk * line[k];
        } else {
            const double z2n = std::pow(z, 2 * n - 2);
            double zback = z2n / z;  // z^(2n−3)
            for (int k = 1; k < n - 1; ++k, zk *= z, zback /= z) sum += (zk + zback) * line[k];
            sum = (sum + zk * line[n - 1]) / (1.0 - z2n);
        }
        line[0] = sum;
        for (int k = 1; k < n; ++k) line[k] += z * line[k - 1];
        line[n - 1] = z / (z * z - 1.0) * (z * line[n - 2] + line[n - 1]);
        for (int k = n - 2; k >= 0; --k) line[k] = z * (line[k + 1] - line[k]);
    }
    for (int k = 0; k < n; ++k) base[k * stride] = line[k];
}

}  // namespace

void interpolation_prefilter(double* data, const ivec3& dims, const std::vector<double>& poles) {
    double gain = 1.0;
    for (double z : poles) gain *= (1.0 - z) * (1.0 - 1.0 / z);
    for (int axis = 0; axis < 3; ++axis) {
        const int n = dims[axis];
        if (n < 2) continue;
        const std::size_t stride = axis == 0   ? 1
                                   : axis == 1 ? std::size_t(dims.x)
                                               : std::size_t(dims.x) * dims.y;
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        // Lines are independent: each slab of lines in parallel, the same result at any count.
        tbb::parallel_for(0, dims[v], [&](int b) {
            std::vector<double> line;
            for (int a = 0; a < dims[u]; ++a) {
                ivec3 q(0);
                q[u] = a;
                q[v] = b;
                prefilter_line(data + q.x + std::size_t(dims.x) * (q.y + std::size_t(dims.y) * q.z),
                               stride, n, poles, gain, line);
            }
        });
    }
}

void bspline_prefilter(double* data, const ivec3& dims) {
    interpolation_prefilter(data, dims, prefilter_poles(Kernel::bspline3));
}

FieldProbe::FieldProbe(const Volume& volume, Kernel kernel, bool prefilter)
    : volume_(volume),
      kernel_(kernel),
      world_to_index_(glm::inverse(volume.grid().index_to_world_linear())) {
    if (!prefilter || prefilter_poles(kernel).empty()) return;
    const std::uint64_t n = volume.grid().voxel_count();
    check_allocation(n * sizeof(double),
                     volume.source + " " + kernel_name(kernel) + " coefficients");
    coefficients_.reset(new double[n]);
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        for (std::uint64_t i = 0; i < n; ++i) coefficients_[i] = double(s[i]);
        return 0;
    });
    interpolation_prefilter(coefficients_.get(), volume.dims(), prefilter_poles(kernel));
}

FieldProbe::~FieldProbe() = default;
FieldProbe::FieldProbe(FieldProbe&&) noexcept = default;

Derivatives FieldProbe::at_index(const vec3& p, bool hessian) const {
    const ivec3 dims = volume_.dims();
    const std::size_t sy = std::size_t(dims.x), sz = std::size_t(dims.x) * dims.y;
    if (coefficients_) {
        const double* c = coefficients_.get();
        auto sample = [&](int x, int y, int z) { return c[x + sy * y + sz * z]; };
        return smooth_at(sample, dims, p, kernel_, hessian, mirror_tap);
    }
    return dispatch_sample_type(volume_.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume_.samples<T>();
        auto sample = [&](int x, int y, int z) { return double(s[x + sy * y + sz * z]); };
        return kernel_ == Kernel::trilinear ? trilinear_at(sample, dims, p)
                                            : smooth_at(sample, dims, p, kernel_, hessian);
    });
}

Derivatives FieldProbe::at_world(const vec3& p_world) const {
    const Derivatives d = at_index(world_to_index_ * (p_world - volume_.grid().origin));
    // With x_index = M⁻¹ (x − o): ∇_world = M⁻ᵀ ∇_index, H_world = M⁻ᵀ H_index M⁻¹.
    const mat3 mt = glm::transpose(world_to_index_);
    return Derivatives{d.value, mt * d.gradient, mt * d.hessian * world_to_index_};
}

}  // namespace isoink
