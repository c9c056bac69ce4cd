#include "lines/contours.h"

#include <algorithm>
#include <map>

#include "surface/cube_cases.h"
#include "volume/voxel_view.h"

namespace isoink {
namespace {

struct Key {
    std::uint64_t a, b;
    bool operator<(const Key& o) const { return a != o.a ? a < o.a : b < o.b; }
    bool operator==(const Key& o) const { return a == o.a && b == o.b; }
};

template <class T>
void cell_segments(const Volume& volume, const VoxelView<T>& view, const ivec3& c, double iso, const LineFunction& fn,
                   const mat3& m, const mat3& g_to_world, std::vector<LineSegment>& out) {
    double v[8];
    view.cell(c, v);
    int config = 0;
    for (int n = 0; n < 8; ++n)
        if (v[n] >= iso) config |= 1 << n;
    if (config == 0 || config == 255) return;
    const CubeEdges& edges = cube_edges();
    const Grid& grid = volume.grid();
    // The triangle vertices on this cell's crossed lattice edges: position, c = n·v, key.
    struct Vertex {
        vec3 p;
        double c;
        std::uint64_t key;
        bool done = false;
    } vert[12];
    for (const auto& tri : case_table().triangles[config])
        for (int e : tri) {
            Vertex& x = vert[e];
            if (x.done) continue;
            x.done = true;
            const int ca = edges.a[e], cb = edges.b[e];
            const double t = (iso - v[ca]) / (v[cb] - v[ca]);
            const ivec3 qa = c + ivec3(corner_pos(ca)), qb = c + ivec3(corner_pos(cb));
            x.p = grid.origin + m * (vec3(qa) + t * vec3(qb - qa));
            if (fn.kind == LineFunction::Kind::plane) {
                x.c = glm::dot(x.p, fn.normal) - fn.offset_mm;
            } else {
                // The gradient depends on the lattice edge alone, so both cells sharing it agree.
                const vec3 g = g_to_world * glm::mix(view.voxel_gradient(qa.x, qa.y, qa.z), view.voxel_gradient(qb.x, qb.y, qb.z), t);
                const double len = glm::length(g);
                x.c = len > 0.0 ? glm::dot(-g / len, fn.camera->view_vector(x.p)) : 0.0;
            }
            const int bit = ca ^ cb;
            x.key = 3 * volume.linear_index(qa.x, qa.y, qa.z) + std::uint64_t(bit == 1 ? 0 : bit == 2 ? 1 : 2);
        }
    for (const auto& tri : case_table().triangles[config]) {
        // The zero crossings of c on the triangle's edges (c ≥ 0 counts as positive).
        vec3 p[2];
        std::uint64_t k[2][2];
        int n = 0;
        for (int i = 0; i < 3; ++i) {
            const Vertex& x = vert[tri[i]];
            const Vertex& y = vert[tri[(i + 1) % 3]];
            if ((x.c >= 0.0) == (y.c >= 0.0) || n == 2) continue;
            const double s = x.c / (x.c - y.c);
            p[n] = glm::mix(x.p, y.p, s);
            k[n][0] = std::min(x.key, y.key);
            k[n][1] = std::max(x.key, y.key);
            ++n;
        }
        if (n == 2 && !(k[0][0] == k[1][0] && k[0][1] == k[1][1]))
            out.push_back(LineSegment{{k[0][0], k[0][1]}, {k[1][0], k[1][1]}, p[0], p[1]});
    }
}

}  // namespace

std::vector<Polyline> chain_segments(const std::vector<LineSegment>& segs, std::uint64_t* open_ends) {
    std::map<Key, std::vector<std::size_t>> at;  // endpoint → segments touching it
    for (std::size_t i = 0; i < segs.size(); ++i) {
        at[Key{segs[i].key_a[0], segs[i].key_a[1]}].push_back(i);
        at[Key{segs[i].key_b[0], segs[i].key_b[1]}].push_back(i);
    }
    std::vector<bool> used(segs.size(), false);
    std::vector<Polyline> lines;
    std::uint64_t ends = 0;
    auto other = [&](std::size_t s, const Key& k) {
        const Key a{segs[s].key_a[0], segs[s].key_a[1]};
        return a == k ? Key{segs[s].key_b[0], segs[s].key_b[1]} : a;
    };
    auto point = [&](std::size_t s, const Key& k) {
        return Key{segs[s].key_a[0], segs[s].key_a[1]} == k ? segs[s].a : segs[s].b;
    };
    // Walks from segment s out of endpoint k, appending points, until the line ends or closes.
    auto walk = [&](std::size_t s, Key k, std::vector<vec3>& pts, const Key& start) {
        for (std::size_t steps = 0; steps <= segs.size(); ++steps) {
            const auto& list = at[k];
            std::size_t next = segs.size();
            for (std::size_t t : list)
                if (t != s && !used[t]) next = t;
            if (next == segs.size()) return k == start;
            used[next] = true;
            s = next;
            k = other(s, k);
            if (k == start) return true;
            pts.push_back(point(s, k));
        }
        return false;
    };
    for (std::size_t i = 0; i < segs.size(); ++i) {
        if (used[i]) continue;
        used[i] = true;
        const Key a{segs[i].key_a[0], segs[i].key_a[1]}, b{segs[i].key_b[0], segs[i].key_b[1]};
        std::vector<vec3> forward{segs[i].a, segs[i].b};
        Polyline line;
        line.closed = walk(i, b, forward, a);
        if (!line.closed) {
            // Open: extend backwards from the first endpoint too.
            std::vector<vec3> back;
            walk(i, a, back, b);
            std::reverse(back.begin(), back.end());
            back.insert(back.end(), forward.begin(), forward.end());
            forward.swap(back);
            ends += 2;
        }
        line.points = std::move(forward);
        line.visible.assign(line.points.size(), true);
        lines.push_back(std::move(line));
    }
    if (open_ends) *open_ends = ends;
    return lines;
}

std::vector<Polyline> extract_contours(const Volume& volume, const Macrocells& blocks, double iso, const Camera& camera,
                                       LineCounters* counters) {
    LineFunction fn;
    fn.camera = &camera;
    return extract_lines(volume, blocks, iso, fn, counters);
}

std::vector<Polyline> extract_lines(const Volume& volume, const Macrocells& blocks, double iso, const LineFunction& fn,
                                    LineCounters* counters) {
    std::vector<LineSegment> segs;
    std::uint64_t cells = 0;
    const ivec3 d = volume.dims();
    if (d.x < 2 || d.y < 2 || d.z < 2) return {};
    const mat3 m = volume.grid().index_to_world_linear();
    const mat3 g_to_world = glm::transpose(glm::inverse(m));
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const VoxelView<T> view(volume);
        const ivec3 nb = blocks.blocks();
        for (int bz = 0; bz < nb.z; ++bz)
            for (int by = 0; by < nb.y; ++by)
                for (int bx = 0; bx < nb.x; ++bx) {
                    const ivec3 b(bx, by, bz);
                    if (!blocks.spans(b, iso)) continue;
                    const ivec3 lo = b * Macrocells::block_cells, hi = glm::min(lo + Macrocells::block_cells, d - 1);
                    for (int z = lo.z; z < hi.z; ++z)
                        for (int y = lo.y; y < hi.y; ++y)
                            for (int x = lo.x; x < hi.x; ++x, ++cells)
                                cell_segments(volume, view, ivec3(x, y, z), iso, fn, m, g_to_world, segs);
                }
        return 0;
    });
    LineCounters c;
    c.cells_visited = cells;
    c.segments = segs.size();
    std::vector<Polyline> lines = chain_segments(segs, &c.open_ends);
    if (counters) *counters = c;
    return lines;
}

}  // namespace isoink
