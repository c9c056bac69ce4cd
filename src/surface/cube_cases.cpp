// Builds the marching-cubes case table from the faces: on each face the crossed edges are paired
// so positive corners stay apart, segments are directed with positive corners on their right
// seen from outside the cube, chained into loops and fanned into triangles.
#include "surface/cube_cases.h"

#include <algorithm>

namespace isoink {

CubeEdges::CubeEdges() {
    int n = 0;
    for (int axis = 0; axis < 3; ++axis)
        for (int c = 0; c < 8; ++c)
            if (!(c & (1 << axis))) {
                a[n] = c;
                b[n] = c | (1 << axis);
                ++n;
            }
}

int CubeEdges::find(int c0, int c1) const {
    for (int e = 0; e < 12; ++e)
        if ((a[e] == c0 && b[e] == c1) || (a[e] == c1 && b[e] == c0)) return e;
    return -1;
}

const CubeEdges& cube_edges() {
    static const CubeEdges edges;
    return edges;
}

CaseTable::CaseTable() {
    for (int config = 0; config < 256; ++config) build(config);
}

void CaseTable::build(int config) {
    auto positive = [&](int c) { return bool(config & (1 << c)); };
    int next[12];  // directed segments: next[e] = the edge the loop goes to from e
    std::fill(next, next + 12, -1);
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            // The face's corners in cyclic order, and its outward normal.
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            const int base = side << axis;
            const int ring[4] = {base, base | (1 << u), base | (1 << u) | (1 << v),
                                 base | (1 << v)};
            vec3 outward(0.0);
            outward[axis] = side ? 1.0 : -1.0;
            int crossed[4], count = 0;  // ring edge k joins ring[k] and ring[k+1]
            for (int k = 0; k < 4; ++k)
                if (positive(ring[k]) != positive(ring[(k + 1) % 4])) crossed[count++] = k;
            auto segment = [&](int k0, int k1, int pos_corner) {
                const int e0 = cube_edges().find(ring[k0], ring[(k0 + 1) % 4]);
                const int e1 = cube_edges().find(ring[k1], ring[(k1 + 1) % 4]);
                const vec3 p0 =
                    0.5 * (corner_pos(cube_edges().a[e0]) + corner_pos(cube_edges().b[e0]));
                const vec3 p1 =
                    0.5 * (corner_pos(cube_edges().a[e1]) + corner_pos(cube_edges().b[e1]));
                // Direct it so the positive corner lies to its right, seen from outside the cube.
                const bool right =
                    glm::dot(glm::cross(p1 - p0, corner_pos(pos_corner) - p0), outward) < 0.0;
                if (right)
                    next[e0] = e1;
                else
                    next[e1] = e0;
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
        for (std::size_t i = 1; i + 1 < loop.size(); ++i)
            triangles[config].push_back({loop[0], loop[i], loop[i + 1]});
    }
}

const CaseTable& case_table() {
    static const CaseTable table;
    return table;
}

}  // namespace isoink
