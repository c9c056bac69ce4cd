// Marching cubes (Lorensen & Cline 1987) over the macrocells whose range spans the isovalue,
// in parallel, with the output in a fixed block order so every run gives the same triangles.
// The case table is built at start-up from the faces: on each face the crossed edges are paired
// so that positive corners are kept apart (the same rule from both sides of a face, so the mesh
// is watertight), the pairs are chained into loops, and the loops fanned into triangles.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "volume/macrocells.h"
#include "volume/volume.h"

namespace isoink {

struct TriangleMesh {
    std::vector<vec3> vertices;               // world mm, three per triangle (a soup)
    std::vector<std::uint64_t> vertex_edges;  // lattice edge of each vertex: equal ids, same point
    std::size_t triangle_count() const { return vertices.size() / 3; }
};

struct MarchingCubesCounters {
    std::uint64_t blocks_total = 0, blocks_active = 0, cells_visited = 0;
};

// Triangles wind counter-clockwise seen from the side of lower values (their normal points
// along n = −∇φ).
TriangleMesh marching_cubes(const Volume& volume, const Macrocells& blocks, double isovalue,
                            MarchingCubesCounters* counters = nullptr);

// Surface area (mm²) and enclosed volume (mm³, by the divergence theorem; meaningful for a
// closed mesh) of a mesh.
double mesh_area(const TriangleMesh& mesh);
double mesh_enclosed_volume(const TriangleMesh& mesh);
// Number of lattice edges (welded vertex pairs) used by exactly one triangle edge: 0 when closed.
std::size_t mesh_boundary_edges(const TriangleMesh& mesh);

}  // namespace isoink
