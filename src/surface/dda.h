// The 3D DDA of the exact walk (Amanatides & Woo) and the step that leaves a cube of empty
// macrocells at once, shared by the walk of one ray (crossings.cpp) and the walk of a packet of
// rays in SIMD lanes (packet_walk.cpp), so both meet every plane at the same time to the bit.
#pragma once

#include "core/math.h"
#include "volume/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace isoink::walk {

constexpr double inf = std::numeric_limits<double>::infinity();

// A 3D DDA over cells of edge `size` (index units) along o + t d. The time of every boundary
// plane is computed from the plane itself, (k·size − o)·(1/d), never accumulated, so a walk over
// macrocells and a walk over cells agree on every shared plane to the bit, and a walk that leaps
// over many cells at once meets the same times as one that steps through them.
struct Dda {
    // Plain arrays: glm's operator[] is a switch, and the axis changes at every step.
    double o[3], d[3], inv[3];
    int size = 1;
    int c[3], step[3];
    double t_next[3];

    Dda() = default;
    Dda(const vec3& origin, const vec3& dir, int cell_size) : size(cell_size) {
        for (int a = 0; a < 3; ++a) {
            o[a] = origin[a];
            d[a] = dir[a];
            inv[a] = 1.0 / dir[a];
            step[a] = d[a] > 0.0 ? 1 : d[a] < 0.0 ? -1 : 0;
        }
    }
    ivec3 cell() const { return ivec3(c[0], c[1], c[2]); }
    double plane_time(int a, int k) const { return (double(k) * size - o[a]) * inv[a]; }
    // The time the ray leaves cell index k along axis a.
    double exit_time(int a, int k) const {
        return step[a] == 0 ? inf : plane_time(a, step[a] > 0 ? k + 1 : k);
    }
    // Starts in the cell holding o + t0 d, clamped to [lo, hi], so a segment that begins exactly
    // on a shared face starts in the cell it runs into.
    void start(double t0, const ivec3& lo, const ivec3& hi) {
        const int l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
        for (int a = 0; a < 3; ++a) {
            const double p = o[a] + t0 * d[a];
            c[a] = int(std::floor(p / size));
            if (d[a] < 0.0 && c[a] * size == p) --c[a];  // on a face, moving toward lower cells
            c[a] = std::clamp(c[a], l[a], h[a]);
            t_next[a] = exit_time(a, c[a]);
        }
    }
    int axis() const {
        return t_next[0] <= t_next[1] ? (t_next[0] <= t_next[2] ? 0 : 2)
                                      : (t_next[1] <= t_next[2] ? 1 : 2);
    }
};

// Leaves the cube of cells within chessboard distance r ≥ 1 of g's cell (it holds nothing to
// visit) in one step: through the nearest of its far faces, at time t (updated), into the cell
// whose planes bracket that time on every axis. False when the walk ends there: the face is at or
// past t1, or the next cell is outside [l, h].
inline bool leap_cube(Dda& g, int r, double& t, double t1, const int l[3], const int h[3]) {
    // The cube's far faces; the ray leaves through the nearest.
    double far[3];
    for (int a = 0; a < 3; ++a) far[a] = g.exit_time(a, g.c[a] + g.step[a] * r);
    const int out = far[0] <= far[1] ? (far[0] <= far[2] ? 0 : 2) : (far[1] <= far[2] ? 1 : 2);
    if (far[out] >= t1) return false;
    const double t_exit = std::max(t, far[out]);
    // On the other axes: the cell whose planes bracket t_exit, between here and the cube's face
    // (an estimate from the position, corrected by the planes' times).
    for (int a = 0; a < 3; ++a) {
        if (a == out || g.step[a] == 0) continue;
        const int first = g.c[a], last = g.c[a] + g.step[a] * r;
        int k = int(std::floor((g.o[a] + t_exit * g.d[a]) / g.size));
        k = g.step[a] > 0 ? std::clamp(k, first, last) : std::clamp(k, last, first);
        while (k != last && g.exit_time(a, k) < t_exit) k += g.step[a];
        while (k != first && g.exit_time(a, k - g.step[a]) >= t_exit) k -= g.step[a];
        g.c[a] = k;
    }
    g.c[out] += g.step[out] * (r + 1);
    // Past the grid on any axis (within rounding of where the ray was clipped): done.
    for (int a = 0; a < 3; ++a)
        if (g.c[a] < l[a] || g.c[a] > h[a]) return false;
    for (int a = 0; a < 3; ++a) g.t_next[a] = g.exit_time(a, g.c[a]);
    t = t_exit;
    return true;
}

struct IndexRay {
    vec3 o, d;
    double t0, t1;
};

// The ray in index space (same parameter t), clipped to the sample lattice and [t_min, t_max].
inline bool to_index_ray(const Volume& volume, const mat3& w2i, const Ray& ray, double t_min,
                         double t_max, IndexRay& out) {
    const ivec3 dims = volume.dims();
    if (dims.x < 2 || dims.y < 2 || dims.z < 2) return false;
    out.o = w2i * (ray.origin - volume.grid().origin);
    out.d = w2i * ray.dir;
    out.t0 = t_min;
    out.t1 = t_max;
    const Box box{vec3(0.0), vec3(dims - 1)};
    return clip_ray_to_box(Ray{out.o, out.d}, box, out.t0, out.t1);
}

}  // namespace isoink::walk
