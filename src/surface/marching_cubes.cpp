#include "surface/marching_cubes.h"

#include "surface/cube_cases.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <map>

namespace isoink {
namespace {

// Walks the cells of block b row by row, sliding the corner values along x, and calls
// emit(cell, corner values, config) for every cell the surface crosses.
template <class T, class Emit>
void for_crossed_cells(const Volume& volume, const ivec3& b, double iso, std::uint64_t& cells,
                       Emit&& emit) {
    const T* s = volume.samples<T>();
    const ivec3 d = volume.dims();
    const std::size_t sy = std::size_t(d.x), sz = std::size_t(d.x) * d.y;
    const ivec3 lo = b * Macrocells::block_cells,
                hi = glm::min(lo + Macrocells::block_cells, d - 1);
    double v[8];
    for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y) {
            const T* r00 = s + sy * y + sz * z;  // rows at (y, z), (y+1, z), (y, z+1), (y+1, z+1)
            const T* r10 = r00 + sy;
            const T* r01 = r00 + sz;
            const T* r11 = r01 + sy;
            double a0 = double(r00[lo.x]), a1 = double(r10[lo.x]), a2 = double(r01[lo.x]),
                   a3 = double(r11[lo.x]);
            int low =
                int(a0 >= iso) | int(a1 >= iso) << 2 | int(a2 >= iso) << 4 | int(a3 >= iso) << 6;
            for (int x = lo.x; x < hi.x; ++x) {
                const double b0 = double(r00[x + 1]), b1 = double(r10[x + 1]),
                             b2 = double(r01[x + 1]), b3 = double(r11[x + 1]);
                const int high = int(b0 >= iso) << 1 | int(b1 >= iso) << 3 | int(b2 >= iso) << 5 |
                                 int(b3 >= iso) << 7;
                const int config = low | high;
                if (config != 0 && config != 255) {
                    v[0] = a0, v[1] = b0, v[2] = a1, v[3] = b1, v[4] = a2, v[5] = b2, v[6] = a3,
                    v[7] = b3;
                    emit(ivec3(x, y, z), v, config);
                }
                a0 = b0, a1 = b1, a2 = b2, a3 = b3;
                low = high >> 1;
            }
            cells += std::uint64_t(hi.x - lo.x);
        }
}

}  // namespace

TriangleMesh marching_cubes(const Volume& volume, const Macrocells& blocks, double iso,
                            MarchingCubesCounters* counters, bool edge_ids,
                            const CancelToken* cancel) {
    const CaseTable& table = case_table();
    const CubeEdges& edges = cube_edges();
    const ivec3 nb = blocks.blocks();
    std::vector<ivec3> active;
    for (int z = 0; z < nb.z; ++z)
        for (int y = 0; y < nb.y; ++y)
            for (int x = 0; x < nb.x; ++x)
                if (blocks.spans(ivec3(x, y, z), iso)) active.emplace_back(x, y, z);
    // Two passes: count each block's triangles, then write them straight to their place, so the
    // output is in block order whatever the threads do, with one allocation.
    std::vector<std::size_t> first(active.size() + 1, 0);
    std::vector<std::uint64_t> cells(active.size(), 0);
    TriangleMesh mesh;
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        tbb::parallel_for(std::size_t(0), active.size(), [&](std::size_t i) {
            check_cancel(cancel);
            std::size_t n = 0;
            for_crossed_cells<T>(volume, active[i], iso, cells[i],
                                 [&](const ivec3&, const double*, int config) {
                                     n += table.triangles[config].size();
                                 });
            first[i + 1] = n;
        });
        for (std::size_t i = 0; i < active.size(); ++i) first[i + 1] += first[i];
        mesh.vertices.resize(3 * first.back());
        if (edge_ids) mesh.vertex_edges.resize(3 * first.back());
        const Grid& grid = volume.grid();
        const mat3 m = grid.index_to_world_linear();
        tbb::parallel_for(std::size_t(0), active.size(), [&](std::size_t i) {
            check_cancel(cancel);
            std::size_t out = 3 * first[i];
            std::uint64_t unused = 0;
            for_crossed_cells<T>(
                volume, active[i], iso, unused, [&](const ivec3& c, const double* v, int config) {
                    for (const auto& tri : table.triangles[config])
                        for (int k = 0; k < 3; ++k, ++out) {
                            // The loops keep positive corners on their right seen from outside the
                            // cube, so triangles wind counter-clockwise seen from the negative
                            // side.
                            const int e = tri[k], ca = edges.a[e], cb = edges.b[e];
                            const double t = (iso - v[ca]) / (v[cb] - v[ca]);
                            const vec3 pa = corner_pos(ca);
                            const vec3 p_index = vec3(c) + pa + t * (corner_pos(cb) - pa);
                            mesh.vertices[out] = fvec3(grid.origin + m * p_index);
                            if (edge_ids) {
                                // Lattice edge id: 3 · (voxel index of the edge's lower corner) +
                                // axis.
                                const ivec3 q = c + ivec3(pa);
                                const int bit = ca ^ cb;
                                mesh.vertex_edges[out] = 3 * volume.linear_index(q.x, q.y, q.z) +
                                                         std::uint64_t(bit == 1   ? 0
                                                                       : bit == 2 ? 1
                                                                                  : 2);
                            }
                        }
                });
        });
        return 0;
    });
    if (counters) {
        counters->blocks_total = std::uint64_t(nb.x) * nb.y * nb.z;
        counters->blocks_active = active.size();
        counters->cells_visited = 0;
        for (auto n : cells) counters->cells_visited += n;
    }
    return mesh;
}

double mesh_area(const TriangleMesh& m) {
    double a = 0.0;
    for (std::size_t i = 0; i + 2 < m.vertices.size(); i += 3) {
        const vec3 p0(m.vertices[i]), p1(m.vertices[i + 1]), p2(m.vertices[i + 2]);
        a += 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
    }
    return a;
}

double mesh_enclosed_volume(const TriangleMesh& m) {
    // Triangles face outward (toward lower values), so Σ p0 · (p1 × p2) / 6 is the volume inside.
    double v = 0.0;
    for (std::size_t i = 0; i + 2 < m.vertices.size(); i += 3)
        v += glm::dot(vec3(m.vertices[i]),
                      glm::cross(vec3(m.vertices[i + 1]), vec3(m.vertices[i + 2]))) /
             6.0;
    return v;
}

std::size_t mesh_boundary_edges(const TriangleMesh& m) {
    // A directed edge (a, b) of a closed, consistently wound mesh meets its twin (b, a) once.
    std::map<std::pair<std::uint64_t, std::uint64_t>, int> count;
    for (std::size_t i = 0; i + 2 < m.vertex_edges.size(); i += 3)
        for (int k = 0; k < 3; ++k) {
            const std::uint64_t a = m.vertex_edges[i + k], b = m.vertex_edges[i + (k + 1) % 3];
            if (a == b) continue;  // a degenerate triangle (a vertex on a corner)
            count[{std::min(a, b), std::max(a, b)}] += a < b ? 1 : -1;
        }
    std::size_t open = 0;
    for (const auto& [k, c] : count) open += c != 0;
    return open;
}

}  // namespace isoink
