// The marching-cubes case table, built at start-up from the cube's faces (see marching_cubes.h),
// shared by marching cubes and by the line extraction that walks the same triangles.
#pragma once

#include "core/math.h"

#include <array>
#include <vector>

namespace isoink {

// Cube corners: bit 0 → +x, bit 1 → +y, bit 2 → +z. Edge e joins corners a[e] and b[e].
struct CubeEdges {
    int a[12], b[12];
    CubeEdges();
    int find(int c0, int c1) const;
};
const CubeEdges& cube_edges();

inline vec3 corner_pos(int c) { return vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1); }

struct CaseTable {
    // For each of the 256 sign patterns (bit c set: corner c ≥ isovalue), triangles as edge
    // triples, counter-clockwise seen from the negative side.
    std::array<std::vector<std::array<int, 3>>, 256> triangles;
    CaseTable();

private:
    void build(int config);
};
const CaseTable& case_table();

}  // namespace isoink
