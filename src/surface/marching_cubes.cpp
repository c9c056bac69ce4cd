#include "surface/marching_cubes.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <map>

#include "volume/voxel_view.h"

namespace isoink {
namespace {

// Cube corners: bit 0 → +x, bit 1 → +y, bit 2 → +z. Edges: corner pairs differing in one bit.
struct CubeEdges {
    int a[12], b[12];
    CubeEdges() {
        int n = 0;
        for (int axis = 0; axis < 3; ++axis)
            for (int c = 0; c < 8; ++c)
                if (!(c & (1 << axis))) {
                    a[n] = c;
                    b[n] = c | (1 << axis);
                    ++n;
                }
    }
    int find(int c0, int c1) const {
        for (int e = 0; e < 12; ++e)
            if ((a[e] == c0 && b[e] == c1) || (a[e] == c1 && b[e] == c0)) return e;
        return -1;
    }
};
const CubeEdges cube_edges;

vec3 corner_pos(int c) { return vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1); }

struct CaseTable {
    // For each of the 256 sign patterns (bit c set: corner c ≥ isovalue), triangles as edge triples.
    std::array<std::vector<std::array<int, 3>>, 256> triangles;

    CaseTable() {
        for (int config = 0; config < 256; ++config) build(config);
    }

    void build(int config) {
        auto positive = [&](int c) { return bool(config & (1 << c)); };
        int next[12];  // directed segments: next[e] = the edge the loop goes to from e
        std::fill(next, next + 12, -1);
        for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2; ++side) {
                // The face's corners in cyclic order, and its outward normal.
                const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                const int base = side << axis;
                const int ring[4] = {base, base | (1 << u), base | (1 << u) | (1 << v), base | (1 << v)};
                vec3 outward(0.0);
                outward[axis] = side ? 1.0 : -1.0;
                int crossed[4], count = 0;  // ring edge k joins ring[k] and ring[k+1]
                for (int k = 0; k < 4; ++k)
                    if (positive(ring[k]) != positive(ring[(k + 1) % 4])) crossed[count++] = k;
                auto segment = [&](int k0, int k1, int pos_corner) {
                    const int e0 = cube_edges.find(ring[k0], ring[(k0 + 1) % 4]);
                    const int e1 = cube_edges.find(ring[k1], ring[(k1 + 1) % 4]);
                    const vec3 p0 = 0.5 * (corner_pos(cube_edges.a[e0]) + corner_pos(cube_edges.b[e0]));
                    const vec3 p1 = 0.5 * (corner_pos(cube_edges.a[e1]) + corner_pos(cube_edges.b[e1]));
                    // Direct it so the positive corner lies to its right, seen from outside the cube.
                    const bool right = glm::dot(glm::cross(p1 - p0, corner_pos(pos_corner) - p0), outward) < 0.0;
                    if (right) next[e0] = e1;
                    else next[e1] = e0;
                };
                if (count == 2) {
                    int pos = -1;
                    for (int k = 0; k < 4; ++k)
                        if (positive(ring[k])) pos = ring[k];
                    segment(crossed[0], crossed[1], pos);
                } else if (count == 4) {
                    // Two positive corners on a diagonal: cut each off on its own.
                    for (int k = 0; k < 4; ++k)
                        if (positive(ring[k])) segment((k + 3) % 4, k, ring[k]);
                }
            }
        bool used[12] = {};
        for (int start = 0; start < 12; ++start) {
            if (next[start] < 0 || used[start]) continue;
            std::vector<int> loop;
            for (int e = start; !used[e]; e = next[e]) {
                used[e] = true;
                loop.push_back(e);
            }
            for (std::size_t i = 1; i + 1 < loop.size(); ++i) triangles[config].push_back({loop[0], loop[i], loop[i + 1]});
        }
    }
};

const CaseTable& case_table() {
    static const CaseTable table;
    return table;
}

template <class T>
void march_block(const Volume& volume, const VoxelView<T>& view, const ivec3& b, double iso, TriangleMesh& out,
                 std::uint64_t& cells) {
    const CaseTable& table = case_table();
    const ivec3 d = volume.dims();
    const ivec3 lo = b * Macrocells::block_cells, hi = glm::min(lo + Macrocells::block_cells, d - 1);
    const Grid& grid = volume.grid();
    const mat3 m = grid.index_to_world_linear();
    // Lattice edge id: 3 · (voxel index of the edge's lower corner) + axis.
    auto edge_id = [&](const ivec3& c, int e) {
        const ivec3 p = c + ivec3(corner_pos(cube_edges.a[e]));
        const int axis = cube_edges.a[e] ^ cube_edges.b[e];
        return 3 * volume.linear_index(p.x, p.y, p.z) + std::uint64_t(axis == 1 ? 0 : axis == 2 ? 1 : 2);
    };
    double v[8];
    for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y)
            for (int x = lo.x; x < hi.x; ++x) {
                ++cells;
                const ivec3 c(x, y, z);
                view.cell(c, v);
                int config = 0;
                for (int n = 0; n < 8; ++n)
                    if (v[n] >= iso) config |= 1 << n;
                if (config == 0 || config == 255) continue;
                for (const auto& tri : table.triangles[config]) {
                    // The loops keep positive corners on their right seen from outside the cube,
                    // so the triangles wind counter-clockwise seen from the negative side.
                    for (int k = 0; k < 3; ++k) {
                        const int e = tri[k];
                        const int ca = cube_edges.a[e], cb = cube_edges.b[e];
                        const double t = (iso - v[ca]) / (v[cb] - v[ca]);
                        const vec3 p_index = vec3(c) + corner_pos(ca) + t * (corner_pos(cb) - corner_pos(ca));
                        out.vertices.push_back(grid.origin + m * p_index);
                        out.vertex_edges.push_back(edge_id(c, e));
                    }
                }
            }
}

}  // namespace

TriangleMesh marching_cubes(const Volume& volume, const Macrocells& blocks, double iso,
                            MarchingCubesCounters* counters) {
    const ivec3 nb = blocks.blocks();
    std::vector<ivec3> active;
    for (int z = 0; z < nb.z; ++z)
        for (int y = 0; y < nb.y; ++y)
            for (int x = 0; x < nb.x; ++x)
                if (blocks.spans(ivec3(x, y, z), iso)) active.emplace_back(x, y, z);
    std::vector<TriangleMesh> parts(active.size());
    std::vector<std::uint64_t> cells(active.size(), 0);
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const VoxelView<T> view(volume);
        tbb::parallel_for(std::size_t(0), active.size(), [&](std::size_t i) {
            march_block(volume, view, active[i], iso, parts[i], cells[i]);
        });
        return 0;
    });
    TriangleMesh mesh;
    std::size_t total = 0;
    for (const TriangleMesh& p : parts) total += p.vertices.size();
    mesh.vertices.reserve(total);
    mesh.vertex_edges.reserve(total);
    for (const TriangleMesh& p : parts) {
        mesh.vertices.insert(mesh.vertices.end(), p.vertices.begin(), p.vertices.end());
        mesh.vertex_edges.insert(mesh.vertex_edges.end(), p.vertex_edges.begin(), p.vertex_edges.end());
    }
    if (counters) {
        counters->blocks_total = std::uint64_t(nb.x) * nb.y * nb.z;
        counters->blocks_active = active.size();
        counters->cells_visited = 0;
        for (auto c : cells) counters->cells_visited += c;
    }
    return mesh;
}

double mesh_area(const TriangleMesh& m) {
    double a = 0.0;
    for (std::size_t i = 0; i + 2 < m.vertices.size(); i += 3)
        a += 0.5 * glm::length(glm::cross(m.vertices[i + 1] - m.vertices[i], m.vertices[i + 2] - m.vertices[i]));
    return a;
}

double mesh_enclosed_volume(const TriangleMesh& m) {
    // Triangles face outward (toward lower values), so Σ p0 · (p1 × p2) / 6 is the volume inside.
    double v = 0.0;
    for (std::size_t i = 0; i + 2 < m.vertices.size(); i += 3)
        v += glm::dot(m.vertices[i], glm::cross(m.vertices[i + 1], m.vertices[i + 2])) / 6.0;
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
