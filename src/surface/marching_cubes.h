// Marching cubes (Lorensen & Cline 1987) over the macrocells whose range spans the isovalue,
// in parallel, with the output in a fixed block order so every run gives the same triangles.
// The case table is built at start-up from the faces: on each face the crossed edges are paired
// so that positive corners are kept apart (the same rule from both sides of a face, so the mesh
// is watertight), the pairs are chained into loops, and the loops fanned into triangles.
#pragma once

#include "core/cancel.h"
#include "core/math.h"
#include "volume/macrocells.h"
#include "volume/volume.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace isoink {

// Leaves new elements uninitialised: the mesh is sized once and every element then written.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    using std::allocator<T>::allocator;
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

struct TriangleMesh {
    // World mm, three per triangle (a soup), in single precision: 1e-7 of the volume's extent is
    // far below any feature a mesh here is used for (stroke centres, areas).
    std::vector<fvec3, DefaultInitAllocator<fvec3>> vertices;
    std::vector<std::uint64_t> vertex_edges;  // lattice edge of each vertex (when asked for)
    std::size_t triangle_count() const { return vertices.size() / 3; }
};

struct MarchingCubesCounters {
    std::uint64_t blocks_total = 0, blocks_active = 0, cells_visited = 0;
};

// Triangles wind counter-clockwise seen from the side of lower values (their normal points
// along n = −∇φ). `edge_ids` also fills vertex_edges (for welding and closedness checks).
// `cancel` is checked for every active macrocell.
TriangleMesh marching_cubes(const Volume& volume, const Macrocells& blocks, double isovalue,
                            MarchingCubesCounters* counters = nullptr, bool edge_ids = false,
                            const CancelToken* cancel = nullptr);

// Surface area (mm²) and enclosed volume (mm³, by the divergence theorem; meaningful for a
// closed mesh) of a mesh.
double mesh_area(const TriangleMesh& mesh);
double mesh_enclosed_volume(const TriangleMesh& mesh);
// Number of lattice edges (welded vertex pairs) used by exactly one triangle edge: 0 when closed.
std::size_t mesh_boundary_edges(const TriangleMesh& mesh);

}  // namespace isoink
