#include "volume/macrocells.h"

#include "core/memory.h"

#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

namespace isoink {

Macrocells::Macrocells(const Volume& volume) {
    const ivec3 cells = glm::max(volume.dims() - 1, ivec3(0));
    blocks_ = (cells + block_cells - 1) / block_cells;
    const std::size_t count = std::size_t(blocks_.x) * blocks_.y * blocks_.z;
    check_allocation(count * 2 * sizeof(double), volume.source + " macrocells");
    lo_.assign(count, 0.0);
    hi_.assign(count, 0.0);
    if (count == 0) return;
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        const ivec3 d = volume.dims();
        tbb::parallel_for(0, blocks_.z, [&](int bz) {
            for (int by = 0; by < blocks_.y; ++by)
                for (int bx = 0; bx < blocks_.x; ++bx) {
                    const ivec3 b(bx, by, bz);
                    const ivec3 a = b * block_cells;
                    const ivec3 e = glm::min(a + block_cells, d - 1);
                    // In the samples' own type, each row's range first (no conversions and
                    // no dependency between a row's samples, so the loop vectorises).
                    T lo = s[volume.linear_index(a.x, a.y, a.z)], hi = lo;
                    for (int k = a.z; k <= e.z; ++k)
                        for (int j = a.y; j <= e.y; ++j) {
                            const T* row = s + volume.linear_index(0, j, k);
                            T rlo = row[a.x], rhi = row[a.x];
                            for (int i = a.x + 1; i <= e.x; ++i) {
                                rlo = row[i] < rlo ? row[i] : rlo;
                                rhi = row[i] > rhi ? row[i] : rhi;
                            }
                            lo = rlo < lo ? rlo : lo;
                            hi = rhi > hi ? rhi : hi;
                        }
                    lo_[index(b)] = double(lo);
                    hi_[index(b)] = double(hi);
                }
        });
        return 0;
    });
}

}  // namespace isoink

namespace isoink {

std::vector<ivec3> Macrocells::spanning(double iso) const {
    std::vector<ivec3> out;
    for (int z = 0; z < blocks_.z; ++z)
        for (int y = 0; y < blocks_.y; ++y)
            for (int x = 0; x < blocks_.x; ++x)
                if (spans(ivec3(x, y, z), iso)) out.emplace_back(x, y, z);
    return out;
}

namespace {

// The index box [lo, hi] of the lattice edges in block b that cross `iso` (an edge to a
// neighbour on the other side); false when none does.
template <class T>
bool crossed_in_block(const T* s, const Volume& volume, const ivec3& b, double iso, ivec3& lo,
                      ivec3& hi) {
    const ivec3 d = volume.dims();
    const ivec3 a = b * Macrocells::block_cells, e = glm::min(a + Macrocells::block_cells, d - 1);
    bool any = false;
    for (int k = a.z; k <= e.z; ++k)
        for (int j = a.y; j <= e.y; ++j)
            for (int i = a.x; i <= e.x; ++i) {
                const bool above = double(s[volume.linear_index(i, j, k)]) >= iso;
                const bool crossed =
                    (i < e.x && (double(s[volume.linear_index(i + 1, j, k)]) >= iso) != above) ||
                    (j < e.y && (double(s[volume.linear_index(i, j + 1, k)]) >= iso) != above) ||
                    (k < e.z && (double(s[volume.linear_index(i, j, k + 1)]) >= iso) != above);
                if (!crossed) continue;
                lo = any ? glm::min(lo, ivec3(i, j, k)) : ivec3(i, j, k);
                hi = any ? glm::max(hi, ivec3(i, j, k) + 1) : ivec3(i, j, k) + 1;
                any = true;
            }
    return any;
}

// The world box of the index box [lo, hi] (hi clamped to the lattice).
Box world_box(const Volume& volume, const ivec3& lo, const ivec3& hi) {
    const vec3 a = vec3(lo), b = glm::min(vec3(hi), vec3(volume.dims() - 1));
    Box world{vec3(1e300), vec3(-1e300)};
    for (int c = 0; c < 8; ++c) {
        const vec3 w = volume.grid().index_to_world(
            vec3((c & 1) ? b.x : a.x, (c & 2) ? b.y : a.y, (c & 4) ? b.z : a.z));
        world.lo = glm::min(world.lo, w);
        world.hi = glm::max(world.hi, w);
    }
    return world;
}

}  // namespace

bool Macrocells::surface_bounds(const Volume& volume, double iso, Box& world) const {
    // Slabs of macrocells in parallel; the box is their union (min and max: the same at any
    // thread count).
    struct Bounds {
        ivec3 lo{std::numeric_limits<int>::max()}, hi{-1};
    };
    tbb::combinable<Bounds> slabs;
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        tbb::parallel_for(0, blocks_.z, [&](int bz) {
            Bounds& box = slabs.local();
            for (int by = 0; by < blocks_.y; ++by)
                for (int bx = 0; bx < blocks_.x; ++bx) {
                    const ivec3 b(bx, by, bz);
                    ivec3 lo, hi;
                    if (!spans(b, iso) || !crossed_in_block(s, volume, b, iso, lo, hi)) continue;
                    box.lo = glm::min(box.lo, lo);
                    box.hi = glm::max(box.hi, hi);
                }
        });
        return 0;
    });
    ivec3 lo(std::numeric_limits<int>::max()), hi(-1);
    slabs.combine_each([&](const Bounds& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    });
    if (hi.x < 0) return false;
    world = world_box(volume, lo, hi);
    return true;
}

bool Macrocells::surface_extent(const Volume& volume, double iso, const vec3& origin, const vec3& u,
                                const vec3& v, vec2& lo, vec2& hi) const {
    const ivec3 d = volume.dims();
    struct Extent {
        vec2 lo{1e300}, hi{-1e300};
    };
    tbb::combinable<Extent> slabs;
    const Grid& g = volume.grid();
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        tbb::parallel_for(0, blocks_.z, [&](int bz) {
            Extent& ext = slabs.local();
            for (int by = 0; by < blocks_.y; ++by)
                for (int bx = 0; bx < blocks_.x; ++bx) {
                    const ivec3 b(bx, by, bz);
                    if (!spans(b, iso)) continue;
                    const ivec3 a = b * block_cells, e = glm::min(a + block_cells, d - 1);
                    for (int k = a.z; k <= e.z; ++k)
                        for (int j = a.y; j <= e.y; ++j)
                            for (int i = a.x; i <= e.x; ++i) {
                                const bool above = double(s[volume.linear_index(i, j, k)]) >= iso;
                                const ivec3 p(i, j, k);
                                for (int axis = 0; axis < 3; ++axis) {
                                    ivec3 q = p;
                                    ++q[axis];
                                    if (q[axis] > e[axis]) continue;
                                    if ((double(s[volume.linear_index(q.x, q.y, q.z)]) >= iso) ==
                                        above)
                                        continue;
                                    for (const ivec3& end : {p, q}) {
                                        const vec3 w = g.index_to_world(vec3(end)) - origin;
                                        const vec2 at(glm::dot(w, u), glm::dot(w, v));
                                        ext.lo = glm::min(ext.lo, at);
                                        ext.hi = glm::max(ext.hi, at);
                                    }
                                }
                            }
                }
        });
        return 0;
    });
    lo = vec2(1e300);
    hi = vec2(-1e300);
    slabs.combine_each([&](const Extent& x) {
        lo = glm::min(lo, x.lo);
        hi = glm::max(hi, x.hi);
    });
    return hi.x >= lo.x;
}

}  // namespace isoink
