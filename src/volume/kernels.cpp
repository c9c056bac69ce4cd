#include "volume/kernels.h"

#include "core/memory.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace isoink {
namespace {

// Weights of the four samples at offsets −1, 0, 1, 2 for a point t ∈ [0, 1) past the second,
// with their first and second derivatives in t.
struct CubicWeights {
    double w[4], d1[4], d2[4];
};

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

// The cell and the offset in it of one coordinate, clamped to the lattice.
inline void split(double x, int n, int& i, double& t) {
    x = std::fmin(std::fmax(x, 0.0), double(n - 1));
    i = std::min(int(x), std::max(n - 2, 0));
    t = x - i;
}

// With `hessian` false the Hessian is left zero and its sums are skipped (half the work).
template <class Sample>
Derivatives cubic_at(const Sample& sample, const ivec3& dims, const vec3& p, Kernel kernel,
                     bool hessian = true) {
    int i[3];
    double t[3];
    CubicWeights w[3];
    for (int a = 0; a < 3; ++a) {
        split(p[a], dims[a], i[a], t[a]);
        w[a] = kernel == Kernel::catmull_rom ? catmull_rom(t[a]) : bspline(t[a]);
    }
    Derivatives d;
    double h[6] = {0, 0, 0, 0, 0, 0};  // xx yy zz xy xz yz
    for (int c = 0; c < 4; ++c) {
        const int z = std::clamp(i[2] + c - 1, 0, dims.z - 1);
        for (int b = 0; b < 4; ++b) {
            const int y = std::clamp(i[1] + b - 1, 0, dims.y - 1);
            // Sums over x of v·w, v·w', v·w'' for this row.
            double r0 = 0, r1 = 0, r2 = 0;
            for (int a = 0; a < 4; ++a) {
                const double v = sample(std::clamp(i[0] + a - 1, 0, dims.x - 1), y, z);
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
    }
    return "?";
}

std::string kernel_names() {
    std::string out;
    for (Kernel k : {Kernel::trilinear, Kernel::catmull_rom, Kernel::bspline3})
        out += (out.empty() ? "" : ", ") + std::string(kernel_name(k));
    return out;
}

bool parse_kernel(const std::string& text, Kernel& out) {
    if (text == "trilinear")
        out = Kernel::trilinear;
    else if (text == "catmull-rom" || text == "catmull_rom")
        out = Kernel::catmull_rom;
    else if (text == "bspline3")
        out = Kernel::bspline3;
    else
        return false;
    return true;
}

void bspline_prefilter(double* data, const ivec3& dims) {
    const double z = std::sqrt(3.0) - 2.0, gain = (1.0 - z) * (1.0 - 1.0 / z);
    std::vector<double> line;
    for (int axis = 0; axis < 3; ++axis) {
        const int n = dims[axis];
        if (n < 2) continue;
        const std::size_t stride = axis == 0   ? 1
                                   : axis == 1 ? std::size_t(dims.x)
                                               : std::size_t(dims.x) * dims.y;
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        line.resize(std::size_t(n));
        for (int b = 0; b < dims[v]; ++b)
            for (int a = 0; a < dims[u]; ++a) {
                ivec3 q(0);
                q[u] = a;
                q[v] = b;
                double* base = data + q.x + std::size_t(dims.x) * (q.y + std::size_t(dims.y) * q.z);
                for (int k = 0; k < n; ++k) line[k] = base[k * stride] * gain;
                // Causal initialisation for mirror boundaries, truncated where z^k is negligible.
                const int horizon =
                    std::min(n, int(std::ceil(std::log(1e-15) / std::log(std::abs(z)))));
                double sum = line[0], zk = z;
                for (int k = 1; k < horizon; ++k, zk *= z) sum += zk * line[k];
                line[0] = sum;
                for (int k = 1; k < n; ++k) line[k] += z * line[k - 1];
                line[n - 1] = z / (z * z - 1.0) * (z * line[n - 2] + line[n - 1]);
                for (int k = n - 2; k >= 0; --k) line[k] = z * (line[k + 1] - line[k]);
                for (int k = 0; k < n; ++k) base[k * stride] = line[k];
            }
    }
}

FieldProbe::FieldProbe(const Volume& volume, Kernel kernel, bool prefilter)
    : volume_(volume),
      kernel_(kernel),
      world_to_index_(glm::inverse(volume.grid().index_to_world_linear())) {
    if (!(prefilter && kernel == Kernel::bspline3)) return;
    const std::uint64_t n = volume.grid().voxel_count();
    check_allocation(n * sizeof(double), volume.source + " B-spline coefficients");
    coefficients_.reset(new double[n]);
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        for (std::uint64_t i = 0; i < n; ++i) coefficients_[i] = double(s[i]);
        return 0;
    });
    bspline_prefilter(coefficients_.get(), volume.dims());
}

FieldProbe::~FieldProbe() = default;
FieldProbe::FieldProbe(FieldProbe&&) noexcept = default;

Derivatives FieldProbe::at_index(const vec3& p, bool hessian) const {
    const ivec3 dims = volume_.dims();
    const std::size_t sy = std::size_t(dims.x), sz = std::size_t(dims.x) * dims.y;
    if (coefficients_) {
        const double* c = coefficients_.get();
        auto sample = [&](int x, int y, int z) { return c[x + sy * y + sz * z]; };
        return cubic_at(sample, dims, p, kernel_, hessian);
    }
    return dispatch_sample_type(volume_.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume_.samples<T>();
        auto sample = [&](int x, int y, int z) { return double(s[x + sy * y + sz * z]); };
        return kernel_ == Kernel::trilinear ? trilinear_at(sample, dims, p)
                                            : cubic_at(sample, dims, p, kernel_, hessian);
    });
}

Derivatives FieldProbe::at_world(const vec3& p_world) const {
    const Derivatives d = at_index(world_to_index_ * (p_world - volume_.grid().origin));
    // With x_index = M⁻¹ (x − o): ∇_world = M⁻ᵀ ∇_index, H_world = M⁻ᵀ H_index M⁻¹.
    const mat3 mt = glm::transpose(world_to_index_);
    return Derivatives{d.value, mt * d.gradient, mt * d.hessian * world_to_index_};
}

}  // namespace isoink
