#include "volume/gaussian_crop.h"

#include "core/error.h"
#include "core/memory.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace isoink {
namespace {

std::vector<float> gaussian_weights(double sigma_voxels) {
    if (!(sigma_voxels > 0.0)) return {1.0f};
    const int r = std::max(1, int(std::ceil(3.0 * sigma_voxels)));
    std::vector<double> w(std::size_t(2 * r + 1));
    double sum = 0.0;
    for (int k = -r; k <= r; ++k)
        sum += w[std::size_t(k + r)] = std::exp(-0.5 * k * k / (sigma_voxels * sigma_voxels));
    std::vector<float> out;
    for (double x : w) out.push_back(float(x / sum));
    return out;
}

}  // namespace

Volume gaussian_crop(const Volume& volume, ivec3 lo, ivec3 hi, const vec3& sigma_mm) {
    const ivec3 d = volume.dims();
    const Grid& g = volume.grid();
    const mat3 m = g.index_to_world_linear();
    std::vector<float> w[3];
    ivec3 r;
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::clamp(lo[a], 0, d[a] - 1);
        hi[a] = std::clamp(hi[a], lo[a], d[a] - 1);
        w[a] = gaussian_weights(sigma_mm[a] / glm::length(m[a]));
        r[a] = int(w[a].size() / 2);
    }
    // The widened box: the box plus the kernel's radius, clamped to the lattice.
    ivec3 wlo, wd;
    for (int a = 0; a < 3; ++a) {
        wlo[a] = std::max(lo[a] - r[a], 0);
        wd[a] = std::min(hi[a] + r[a], d[a] - 1) - wlo[a] + 1;
    }
    const std::uint64_t n = std::uint64_t(wd.x) * wd.y * wd.z;
    check_allocation(2 * n * sizeof(float), volume.source + " smoothed for the lines");
    std::vector<float> a(n), b(n);
    const std::size_t sy = std::size_t(wd.x), sz = sy * std::size_t(wd.y);
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        tbb::parallel_for(0, wd.z, [&](int z) {
            for (int y = 0; y < wd.y; ++y) {
                const T* row = s + volume.linear_index(wlo.x, wlo.y + y, wlo.z + z);
                float* out = a.data() + sy * y + sz * z;
                for (int x = 0; x < wd.x; ++x) out[x] = float(row[x]);
            }
        });
        return 0;
    });
    // Axis by axis: b = a convolved along the axis, then swap. Beyond the lattice the edge sample
    // repeats; the widened box's own edges lie r inside it or on the lattice's edge.
    for (int axis = 0; axis < 3; ++axis) {
        const std::vector<float>& k = w[axis];
        const int ra = r[axis], len = wd[axis];
        const std::size_t stride = axis == 0 ? 1 : axis == 1 ? sy : sz;
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        // Lattice nodes of the widened box along this axis: wlo … wlo + len − 1; samples beyond
        // the lattice clamp to its edge, which is the box's edge there.
        tbb::parallel_for(0, wd[v], [&](int bv) {
            std::vector<float> line(static_cast<std::size_t>(len));
            for (int bu = 0; bu < wd[u]; ++bu) {
                ivec3 q(0);
                q[u] = bu;
                q[v] = bv;
                const std::size_t base = std::size_t(q.x) + sy * q.y + sz * q.z;
                for (int i = 0; i < len; ++i) line[std::size_t(i)] = a[base + stride * i];
                for (int i = 0; i < len; ++i) {
                    double sum = 0.0;
                    for (int j = -ra; j <= ra; ++j)
                        sum += double(k[std::size_t(j + ra)]) *
                               line[std::size_t(std::clamp(i + j, 0, len - 1))];
                    b[base + stride * i] = float(sum);
                }
            }
        });
        a.swap(b);
    }
    Grid cg = g;
    cg.dims = hi - lo + 1;
    cg.origin = g.index_to_world(vec3(lo));
    Volume out(cg, SampleType::float32, volume.source + " smoothed for the lines");
    out.source = volume.source;
    float* o = out.samples<float>();
    const ivec3 off = lo - wlo;
    for (int z = 0; z < cg.dims.z; ++z)
        for (int y = 0; y < cg.dims.y; ++y)
            std::copy_n(a.data() + std::size_t(off.x) + sy * (off.y + y) + sz * (off.z + z),
                        cg.dims.x, o + std::size_t(cg.dims.x) * (y + std::size_t(cg.dims.y) * z));
    return out;
}

}  // namespace isoink
