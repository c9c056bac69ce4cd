// Empty-space skipping changes no answer: the chessboard distance against brute force, the cell
// masks against each cell's corners, and the exact walk with every combination of leaps and
// masks against the walk over every cell of the lattice — the same crossings to the bit — on
// volumes with wide empty regions, on an anisotropic rotated grid and along grid lines.
#include "surface/crossings.h"
#include "surface/skip_map.h"
#include "test_util.h"
#include "volume/voxel_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace isoink {
namespace {

TEST(SkipMap, ChessboardDistanceMatchesBruteForce) {
    std::mt19937_64 rng(3);
    for (const ivec3 n : {ivec3(7, 5, 9), ivec3(1, 12, 3), ivec3(16, 16, 16)}) {
        std::vector<bool> on(std::size_t(n.x) * n.y * n.z);
        for (std::size_t i = 0; i < on.size(); ++i) on[i] = rng() % 23 == 0;
        const std::vector<std::uint8_t> d = chessboard_distance(on, n);
        for (int z = 0; z < n.z; ++z)
            for (int y = 0; y < n.y; ++y)
                for (int x = 0; x < n.x; ++x) {
                    int best = 255;
                    for (int c = 0; c < n.z; ++c)
                        for (int b = 0; b < n.y; ++b)
                            for (int a = 0; a < n.x; ++a)
                                if (on[std::size_t(a) + n.x * (b + std::size_t(n.y) * c)])
                                    best =
                                        std::min(best, std::max({std::abs(a - x), std::abs(b - y),
                                                                 std::abs(c - z)}));
                    ASSERT_EQ(int(d[std::size_t(x) + n.x * (y + std::size_t(n.y) * z)]), best)
                        << x << "," << y << "," << z << " in " << n.x << "×" << n.y << "×" << n.z;
                }
    }
}

// Three smooth blobs in a wide empty (zero) field, with ripples inside them so cells have 0–3
// roots: most macrocells are empty and far from the surface.
Volume blob_volume(const ivec3& dims, const Grid& base, std::uint64_t seed, double radius = 6.0) {
    Grid g = base;
    g.dims = dims;
    Volume v(g, SampleType::float32);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    vec3 centre[3];
    for (vec3& c : centre) c = vec3(u(rng), u(rng), u(rng)) * vec3(dims - 1);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) {
                double s = 0.0;
                for (const vec3& c : centre) {
                    const double r = glm::length(vec3(i, j, k) - c) / radius;
                    if (r < 1.0) s += (1.0 - r * r) * (1.0 + 0.3 * std::sin(1.7 * i + 0.9 * j));
                }
                v.set_value(i, j, k, s);
            }
    return v;
}

TEST(SkipMap, MasksAgreeWithEachCellsCorners) {
    const Volume v = blob_volume(ivec3(37, 29, 41), Grid{}, 1);
    const Macrocells blocks(v);
    const VoxelView<float> view(v);
    for (const double iso : {0.3, 0.7}) {
        const SkipMap map(v, blocks, iso);
        int mixed = 0;
        for (int bz = 0; bz < blocks.blocks().z; ++bz)
            for (int by = 0; by < blocks.blocks().y; ++by)
                for (int bx = 0; bx < blocks.blocks().x; ++bx) {
                    const ivec3 b(bx, by, bz);
                    const auto* mask = map.cell_mask(b);
                    ASSERT_EQ(mask != nullptr, blocks.spans(b, iso));
                    ASSERT_EQ(map.distance(b) == 0, blocks.spans(b, iso));
                    if (!mask) continue;
                    const ivec3 lo = b * 8, hi = glm::min(lo + 8, v.dims() - 1);
                    for (int z = lo.z; z < hi.z; ++z)
                        for (int y = lo.y; y < hi.y; ++y)
                            for (int x = lo.x; x < hi.x; ++x) {
                                double c[8];
                                view.cell(ivec3(x, y, z), c);
                                int up = 0;
                                for (double s : c) up += s - iso >= 0.0;
                                const ivec3 l = ivec3(x, y, z) - lo;
                                ASSERT_EQ(mask->mixed(l), up != 0 && up != 8);
                                if (up == 0 || up == 8) ASSERT_EQ(mask->positive(l), up == 8);
                                mixed += up != 0 && up != 8;
                            }
                }
        EXPECT_GT(mixed, 100);
    }
}

bool same_hits(const SurfaceHit* a, int na, const SurfaceHit* b, int nb) {
    if (na != nb) return false;
    for (int i = 0; i < na; ++i)
        if (std::memcmp(&a[i].t_world, &b[i].t_world, sizeof(double)) != 0 ||
            a[i].rising != b[i].rising || a[i].p_index != b[i].p_index)
            return false;
    return true;
}

TEST(SkipMap, EverySkipGivesTheCrossingsOfTheWalkOverEveryCell) {
    const Grid odd = test::odd_grid();  // anisotropic and rotated
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    CrossingCounters leapt, masked;
    int total = 0, rays = 0;
    const Grid* bases[] = {nullptr, &odd};
    for (const Grid* base : bases) {
        const Volume v = blob_volume(ivec3(83, 61, 97), base ? *base : Grid{}, base ? 5 : 4, 16.0);
        const Macrocells blocks(v);
        const Box box = v.grid().world_bounds();
        for (const double iso : {0.05, 0.4, 0.9}) {
            const IsoTracer reference(v, blocks, iso, WalkOptions{false, false, false});
            std::vector<IsoTracer> skipping;
            for (int m = 0; m < 4; ++m)
                skipping.emplace_back(v, blocks, iso, WalkOptions{true, bool(m & 1), bool(m & 2)});
            for (int trial = 0; trial < 400; ++trial) {
                const vec3 target =
                    box.center() + 0.3 * box.extent() * vec3(u(rng), u(rng), u(rng));
                vec3 dir = glm::normalize(vec3(u(rng), u(rng), u(rng)));
                if (trial % 7 == 0) dir = vec3(0.0, trial % 2 ? 1.0 : -1.0, 0.0);
                const Ray ray{target - 300.0 * dir, dir};
                SurfaceHit want[64], got[64];
                CrossingCounters cc;
                const int n = reference.find_crossings(ray, 0.0, 1e9, want, cc);
                for (int m = 0; m < 4; ++m) {
                    CrossingCounters& k = m == 3 ? masked : m == 1 ? leapt : cc;
                    const int g = skipping[std::size_t(m)].find_crossings(ray, 0.0, 1e9, got, k);
                    ASSERT_TRUE(same_hits(want, n, got, g))
                        << "iso " << iso << " trial " << trial << " options " << m << ": " << n
                        << " crossings against " << g;
                }
                total += n;
                ++rays;
            }
        }
    }
    EXPECT_GT(total, rays / 3);                         // many rays met the surface
    EXPECT_GT(leapt.leaps, std::uint64_t(rays));        // and many leapt over empty macrocells
    EXPECT_GT(masked.cells_skipped, masked.cells / 4);  // and many cells passed by their mask
}

TEST(SkipMap, RaysAlongGridLinesAndMacrocellFaces) {
    const Volume v = blob_volume(ivec3(49, 49, 49), Grid{}, 9);
    const Macrocells blocks(v);
    const IsoTracer reference(v, blocks, 0.3, WalkOptions{false, false, false});
    const IsoTracer skipping(v, blocks, 0.3);
    int total = 0;
    for (int j = 0; j <= 48; j += 4)
        for (int k = 0; k <= 48; k += 8)
            for (const vec3 d : {vec3(1, 0, 0), vec3(-1, 0, 0), glm::normalize(vec3(1, 1, 0))}) {
                const Ray ray{vec3(24, j, k) - 60.0 * d, d};  // on faces of cells and macrocells
                SurfaceHit want[64], got[64];
                CrossingCounters cc;
                const int n = reference.find_crossings(ray, 0.0, 1e9, want, cc);
                const int g = skipping.find_crossings(ray, 0.0, 1e9, got, cc);
                ASSERT_TRUE(same_hits(want, n, got, g)) << j << "," << k;
                total += n;
            }
    EXPECT_GT(total, 10);
}

}  // namespace
}  // namespace isoink
