// Empty-space skipping changes no answer: the chessboard distance against brute force, the cell
// masks against each cell's corners, and the exact walk with every combination of leaps and
// masks against the walk over every cell of the lattice — the same crossings to the bit — on
// volumes with wide empty regions, on an anisotropic rotated grid and along grid lines.
#include "core/simd.h"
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

// Each cell's mask bits against its corners; the macrocell words and the interleaved masks the
// SIMD lanes gather against the same.
// The largest r ≤ 3 such that no cell of the cube [l − r, l + r] ∩ [0, cells) of a mask is
// mixed (0 for a mixed cell), by looking at every cell of it.
int one_sided_radius(const SkipMap::CellMask& mask, const ivec3& l, const ivec3& cells) {
    for (int r = 0; r <= 3; ++r)
        for (int z = std::max(l.z - r, 0); z <= std::min(l.z + r, cells.z - 1); ++z)
            for (int y = std::max(l.y - r, 0); y <= std::min(l.y + r, cells.y - 1); ++y)
                for (int x = std::max(l.x - r, 0); x <= std::min(l.x + r, cells.x - 1); ++x)
                    if (mask.mixed(ivec3(x, y, z))) return std::max(r - 1, 0);
    return 3;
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
                    // The word the lanes gather: distance, side, mask index.
                    const std::uint64_t word = map.block_words()[std::size_t(
                        bx + blocks.blocks().x * (by + blocks.blocks().y * bz))];
                    ASSERT_EQ(int(word & 0xff), map.distance(b));
                    ASSERT_EQ((word >> 8) & 1, std::uint64_t(blocks.lo(b) > iso));
                    ASSERT_EQ(int(word >> 32), mask ? map.mask_index(b) : 0);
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
                                // The same two bits as the lanes gather them, and the
                                // radius of the cube of one-sided cells around it.
                                const std::uint64_t lane =
                                    map.lane_mask_words()[std::size_t(32 * map.mask_index(b) +
                                                                      4 * l.z + l.y / 2)] >>
                                    (4 * (8 * (l.y % 2) + l.x));
                                ASSERT_EQ(lane & 1, std::uint64_t(mask->mixed(l)));
                                ASSERT_EQ((lane >> 1) & 1, std::uint64_t(mask->positive(l)));
                                ASSERT_EQ(int(lane >> 2 & 3), one_sided_radius(*mask, l, hi - lo));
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

// The walk's counts of two runs equal: cells read, cells passed by mask, macrocells visited and
// skipped, leaps; the first that differs named.
::testing::AssertionResult same_counts(const CrossingCounters& a, const CrossingCounters& b) {
    const std::pair<const char*, std::uint64_t CrossingCounters::*> counts[] = {
        {"cells", &CrossingCounters::cells},
        {"cells_skipped", &CrossingCounters::cells_skipped},
        {"blocks", &CrossingCounters::blocks},
        {"blocks_skipped", &CrossingCounters::blocks_skipped},
        {"leaps", &CrossingCounters::leaps}};
    for (const auto& [name, member] : counts)
        if (a.*member != b.*member)
            return ::testing::AssertionFailure()
                   << name << ": " << a.*member << " one ray at a time, " << b.*member
                   << " in lanes";
    return ::testing::AssertionSuccess();
}

// A packet's queries walked in the lanes, then each ray walked alone (its hits into `want`, 64
// a ray, its capacity the query's): the same hits for every ray and the same counts, else the
// first that differs. `many` gets the lanes' counts; `crossings` and `met` add each ray's
// crossings and whether it had one.
::testing::AssertionResult lanes_match_one_ray(const IsoTracer& tracer,
                                               std::vector<RayQuery>& packet,
                                               std::vector<SurfaceHit>& want,
                                               CrossingCounters& many, std::uint64_t& crossings,
                                               std::uint64_t& met) {
    CrossingCounters one;
    tracer.find_crossings_packet(packet, many);
    for (std::size_t r = 0; r < packet.size(); ++r) {
        const RayQuery& q = packet[r];
        std::span<SurfaceHit> mine(want.data() + 64 * r, q.hits.size());
        const int k = tracer.find_crossings(q.ray, q.t_min, q.t_max, mine, one);
        if (!same_hits(mine.data(), k, q.hits.data(), q.found))
            return ::testing::AssertionFailure()
                   << "ray " << r << ": " << k << " crossings against " << q.found;
        crossings += std::uint64_t(k);
        met += k > 0;
    }
    return same_counts(one, many);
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

// The walk of a packet of rays in SIMD lanes gives every lane the one-ray walk's crossings to the
// bit (t, point, direction) and the same counts of cells, masks, macrocells and leaps, on every
// instruction set: coherent packets (neighbouring pixels of a camera) and incoherent ones
// (random rays), packets of every size from 1 to 8, hit capacities from 1 (an opaque surface)
// to 64, spans cut short, rays along cell and macrocell faces and through cell edges (two axes'
// exits at the same time), a rotated anisotropic grid, and
// a uint8 volume whose plateaus sit exactly at the isovalue.
TEST(PacketWalk, EveryLaneHasTheOneRayWalksCrossingsToTheBit) {
    const Grid odd = test::odd_grid();
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.0, 1.0);
    std::vector<Volume> volumes;
    volumes.push_back(blob_volume(ivec3(83, 61, 97), Grid{}, 4, 16.0));
    volumes.push_back(blob_volume(ivec3(50, 70, 45), odd, 5, 12.0));
    {
        const Volume& f = volumes[0];
        Volume q(f.grid(), SampleType::uint8);  // quantised: plateaus of equal samples
        for (int k = 0; k < f.dims().z; ++k)
            for (int j = 0; j < f.dims().y; ++j)
                for (int i = 0; i < f.dims().x; ++i)
                    q.set_value(i, j, k, std::round(std::clamp(4.0 * f.value(i, j, k), 0.0, 9.0)));
        volumes.push_back(std::move(q));
    }
    const double isos[3][2] = {{0.05, 0.6}, {0.3, 0.9}, {2.0, 3.5}};  // 2.0: exactly on plateaus
    std::uint64_t rays = 0, met = 0, crossings = 0, leaps = 0, masked = 0;
    for (const std::string& isa : simd_targets_available()) {
        SCOPED_TRACE(isa);
        limit_simd(isa);
        for (std::size_t vi = 0; vi < volumes.size(); ++vi) {
            const Volume& v = volumes[vi];
            const Macrocells blocks(v);
            const Box box = v.grid().world_bounds();
            for (const double iso : isos[vi]) {
                const IsoTracer tracer(v, blocks, iso);
                for (int trial = 0; trial < 400; ++trial) {
                    const int n = 1 + trial % packet_rays;
                    // 1: an opaque surface; 3, 4, 7: a lane's cells waiting for their roots
                    // meet the capacity (each may hold 3); 64: they never do.
                    static const int capacities[] = {1, 2, 64, 4, 7, 64, 3};
                    const int capacity = capacities[trial % 7];
                    std::vector<SurfaceHit> want(std::size_t(n) * 64), got(want.size());
                    std::vector<RayQuery> packet(static_cast<std::size_t>(n));
                    CrossingCounters many;
                    const vec3 eye =
                        box.center() +
                        2.0 * box.extent() * glm::normalize(vec3(u(rng), u(rng), u(rng)));
                    const vec3 aim =
                        box.center() + 0.3 * box.extent() * vec3(u(rng), u(rng), u(rng));
                    for (int r = 0; r < n; ++r) {
                        RayQuery& q = packet[std::size_t(r)];
                        if (trial % 4 == 3) {  // incoherent: any ray through the box
                            const vec3 dir = glm::normalize(vec3(u(rng), u(rng), u(rng)));
                            q.ray = Ray{box.center() +
                                            0.3 * box.extent() * vec3(u(rng), u(rng), u(rng)) -
                                            300.0 * dir,
                                        dir};
                        } else if (trial % 11 == 7) {  // through cell edges: exit-time ties
                            const vec3 dir =
                                v.grid().index_to_world(vec3(0.37, 1, 1)) - v.grid().origin;
                            const vec3 at = v.grid().index_to_world(
                                vec3(-2, int(w(rng) * 30) - 20 + r, int(w(rng) * 30) - 20));
                            q.ray = Ray{at, glm::normalize(dir)};
                        } else if (trial % 11 == 5) {  // along the faces of cells and macrocells
                            const vec3 dir = trial % 2 ? vec3(1, 0, 0) : vec3(0, 0, -1);
                            vec3 at = vec3(int(w(rng) * 40), 8 * int(w(rng) * 6), 8 * (r % 5));
                            at = v.grid().index_to_world(trial % 2 ? vec3(-3, at.y, at.z)
                                                                   : vec3(at.x, at.y, 110));
                            q.ray = Ray{at, v.grid().index_to_world(dir) - v.grid().origin};
                            q.ray.dir = glm::normalize(q.ray.dir);
                        } else {  // a 4 × 2 block of neighbouring pixels
                            const vec3 dir = glm::normalize(aim - eye);
                            const vec3 side = glm::normalize(glm::cross(dir, vec3(0.3, 1, 0.1)));
                            const vec3 up = glm::cross(side, dir);
                            const double pitch = 0.002;
                            q.ray = Ray{eye, glm::normalize(dir + pitch * (double(r % 4) * side +
                                                                           double(r / 4) * up))};
                        }
                        q.t_min = trial % 5 == 0 ? 150.0 * w(rng) : 0.0;
                        q.t_max = trial % 5 == 1 ? 100.0 + 300.0 * w(rng) : 1e9;
                        q.hits = std::span<SurfaceHit>(got.data() + 64 * r, std::size_t(capacity));
                    }
                    ASSERT_TRUE(lanes_match_one_ray(tracer, packet, want, many, crossings, met))
                        << "volume " << vi << " iso " << iso << " trial " << trial;
                    rays += std::uint64_t(n);
                    leaps += many.leaps;
                    masked += many.cells_skipped;
                }
            }
        }
    }
    limit_simd("best");
    EXPECT_GT(met, 5000u);              // thousands of rays met the surface
    EXPECT_GT(2 * crossings, 3 * met);  // often more than once
    EXPECT_GT(leaps, rays);
    EXPECT_GT(masked, rays);
}

// The leap over a cube of empty macrocells, in the lanes, against the one-ray walk's: rays from
// near the macrocell lattice's lines and corners (exactly on them and 1e-15 … 1e-9 off), along
// directions with two or three equal components, so the cube's far faces tie and the cell on
// the other axes is decided by the planes' times, the position's estimate corrected up or down.
// Every hit and every count — leaps, macrocells, cells — equal, on every instruction set.
TEST(PacketWalk, LeapsFromMacrocellEdgesAndCornersMatchTheOneRayWalk) {
    const Volume v = blob_volume(ivec3(65, 65, 65), Grid{}, 3, 5.0);  // small blobs, much empty
    const Macrocells blocks(v);
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<int> lattice(0, 8);
    std::uniform_real_distribution<double> sign(-1.0, 1.0);
    const double offsets[] = {0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9};
    const vec3 dirs[] = {vec3(1, 1, 0),   vec3(1, -1, 0),  vec3(1, 1, 1), vec3(-1, 1, 1),
                         vec3(1, 1, 0.5), vec3(0.5, 1, 1), vec3(1, 0, 1), vec3(-1, -1, -1)};
    std::uint64_t leaps = 0, met = 0, crossings = 0;
    for (const std::string& isa : simd_targets_available()) {
        SCOPED_TRACE(isa);
        limit_simd(isa);
        for (const double iso : {0.2, 0.8}) {
            const IsoTracer tracer(v, blocks, iso);
            for (int trial = 0; trial < 300; ++trial) {
                const int n = 1 + trial % packet_rays;
                std::vector<SurfaceHit> want(std::size_t(n) * 64), got(want.size());
                std::vector<RayQuery> packet(static_cast<std::size_t>(n));
                CrossingCounters many;
                for (int r = 0; r < n; ++r) {
                    RayQuery& q = packet[std::size_t(r)];
                    const vec3 d = glm::normalize(dirs[(trial + r) % 8]);
                    vec3 at(8 * lattice(rng), 8 * lattice(rng), 8 * lattice(rng));
                    for (int a = 0; a < 3; ++a)
                        at[a] +=
                            offsets[std::size_t(trial + 3 * r + a) % 7] * (sign(rng) < 0 ? 1 : 2);
                    q.ray = Ray{at - 200.0 * d, d};
                    q.t_min = 0.0;
                    q.t_max = 1e9;
                    q.hits = std::span<SurfaceHit>(got.data() + 64 * r, 64);
                }
                ASSERT_TRUE(lanes_match_one_ray(tracer, packet, want, many, crossings, met))
                    << "iso " << iso << " trial " << trial;
                leaps += many.leaps;
            }
        }
    }
    limit_simd("best");
    EXPECT_GT(leaps, 1000u);
    EXPECT_GT(met, 50u);
}

// The step over a cube of one-sided cells inside a spanning macrocell (leap_cells), against the
// one-ray walk's steps cell by cell: every macrocell holds one raised voxel (its 8 cells mixed,
// the rest of it one-sided, with cubes of radius up to 3), over a field below the isovalue, over
// a half-space above it, and over a plateau exactly at it (so lanes carry either side into the
// cubes, and cross into them at their faces). Rays from cell corners and edges (exactly and 1e-12
// off) along directions with equal components, so the cubes' far faces and the planes' times tie;
// spans that end inside a cube; hit capacities of 1 and 2, where a crossing into a cube ends the
// walk. Every hit and every count equal, on every instruction set.
TEST(PacketWalk, CubesOfOneSidedCellsAreCrossedAsTheOneCellStepsCrossThem) {
    Grid grid;
    grid.dims = ivec3(49);
    grid.spacing = vec3(1.0, 1.25, 0.8);  // anisotropic: unequal times along the axes
    std::vector<Volume> volumes;
    for (int kind = 0; kind < 3; ++kind) {
        Volume v(grid, SampleType::float32);
        for (int k = 0; k < 49; ++k)
            for (int j = 0; j < 49; ++j)
                for (int i = 0; i < 49; ++i) {
                    const bool raised = i % 8 == 1 + (j / 8) % 5 && j % 8 == 2 + (k / 8) % 4 &&
                                        k % 8 == 3 + (i / 8) % 3;
                    // 0: below the isovalue; 1: above it where i ≥ 21; 2: on it (a plateau
                    // at 0.5), the raised voxel above or below it by macrocell.
                    float ground = kind == 1 && i >= 21 ? 1.0f : 0.0f, spike = 1.0f - ground;
                    if (kind == 2) {
                        ground = 0.5f;
                        spike = (i / 8 + j / 8 + k / 8) % 2 ? 1.0f : 0.0f;
                    }
                    v.set_value(i, j, k, raised ? spike : ground);
                }
        volumes.push_back(std::move(v));
    }
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> w(0.0, 1.0);
    const vec3 dirs[] = {vec3(1, 1, 0),   vec3(1, -1, 1),  vec3(1, 1, 1),   vec3(-1, 2, 1),
                         vec3(2, 1, 0.5), vec3(0.3, 1, 1), vec3(1, 0, 0.2), vec3(-1, -1, -1)};
    const double offsets[] = {0.0, 1e-12, -1e-12, 0.5};
    std::uint64_t wide = 0, met = 0, crossings = 0;
    for (const Volume& v : volumes) {
        const Macrocells blocks(v);
        const IsoTracer tracer(v, blocks, 0.5);
        // Room to leap: cells with a cube of radius 2 or 3 around them.
        const SkipMap map(v, blocks, 0.5);
        ASSERT_EQ(map.spanning_blocks(), 6u * 6 * 6);
        for (std::size_t m = 0; m < 32 * map.spanning_blocks(); ++m)
            for (int c = 0; c < 16; ++c) wide += (map.lane_mask_words()[m] >> (4 * c + 2) & 3) >= 2;
        for (const std::string& isa : simd_targets_available()) {
            SCOPED_TRACE(isa);
            limit_simd(isa);
            for (int trial = 0; trial < 300; ++trial) {
                const int n = 1 + trial % packet_rays;
                const int capacity = trial % 3 == 0 ? 1 : trial % 3 == 1 ? 2 : 64;
                std::vector<SurfaceHit> want(std::size_t(n) * 64), got(want.size());
                std::vector<RayQuery> packet(static_cast<std::size_t>(n));
                CrossingCounters many;
                for (int r = 0; r < n; ++r) {
                    RayQuery& q = packet[std::size_t(r)];
                    const vec3 d =
                        glm::normalize(grid.index_to_world(dirs[(trial + r) % 8]) - grid.origin);
                    vec3 at(int(w(rng) * 48), int(w(rng) * 48), int(w(rng) * 48));
                    for (int a = 0; a < 3; ++a) at[a] += offsets[std::size_t(trial + r + a) % 4];
                    const vec3 p = grid.index_to_world(at);
                    q.ray = Ray{p - 100.0 * d, d};
                    q.t_min = trial % 4 == 1 ? 100.0 : 0.0;  // from inside a macrocell
                    q.t_max = trial % 2 ? 100.0 + 40.0 * w(rng) : 1e9;
                    q.hits = std::span<SurfaceHit>(got.data() + 64 * r, std::size_t(capacity));
                }
                ASSERT_TRUE(lanes_match_one_ray(tracer, packet, want, many, crossings, met))
                    << "trial " << trial;
            }
        }
    }
    limit_simd("best");
    EXPECT_GT(wide, 20000u);
    EXPECT_GT(met, 2000u);  // thousands of rays met a raised voxel or the half-space
}

// Cells with three crossings each: samples (p(i) − ½)(p(j) − ½)(p(k) − ½), p the parity, so every
// cell's interpolant is ±(x − ½)(y − ½)(z − ½) and a ray near the diagonal, off the cells'
// centres, crosses its three planes inside every cell. Hits fill at every capacity from 1 to 12
// in the middle of a cell, also in cells whose roots the lanes let wait (a lane may let a
// cell's roots wait only while its hits cannot fill in them): each lane's crossings and every
// count are the one-ray walk's, on every instruction set.
TEST(PacketWalk, HitsFillInCellsOfThreeCrossings) {
    Grid grid;
    grid.dims = ivec3(26);
    Volume v(grid, SampleType::float32);
    for (int k = 0; k < 26; ++k)
        for (int j = 0; j < 26; ++j)
            for (int i = 0; i < 26; ++i)
                v.set_value(i, j, k, ((i & 1) - 0.5) * ((j & 1) - 0.5) * ((k & 1) - 0.5));
    const Macrocells blocks(v);
    const IsoTracer tracer(v, blocks, 0.0);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int threes = 0;
    for (const std::string& isa : simd_targets_available()) {
        SCOPED_TRACE(isa);
        limit_simd(isa);
        for (int trial = 0; trial < 120; ++trial) {
            const int n = 1 + trial % packet_rays, capacity = 1 + trial % 12;
            std::vector<SurfaceHit> want(std::size_t(n) * 16), got(want.size());
            std::vector<RayQuery> packet(static_cast<std::size_t>(n));
            for (int r = 0; r < n; ++r) {
                RayQuery& q = packet[std::size_t(r)];
                const vec3 off = 0.05 * vec3(u(rng), u(rng), u(rng));
                const vec3 dir = glm::normalize(vec3(1.0) + 0.01 * vec3(u(rng), u(rng), u(rng)));
                q.ray = Ray{
                    vec3(0.5) + off + vec3(double(r % 3), double(r / 3 % 3), 0.0) - 3.0 * dir, dir};
                q.t_min = 0.0;
                q.t_max = 1e9;
                q.hits = std::span<SurfaceHit>(got.data() + 16 * r, std::size_t(capacity));
            }
            CrossingCounters one, many;
            tracer.find_crossings_packet(packet, many);
            for (int r = 0; r < n; ++r) {
                const RayQuery& q = packet[std::size_t(r)];
                std::span<SurfaceHit> mine(want.data() + 16 * r, std::size_t(capacity));
                const int k = tracer.find_crossings(q.ray, q.t_min, q.t_max, mine, one);
                ASSERT_TRUE(same_hits(mine.data(), k, q.hits.data(), q.found))
                    << "trial " << trial << " ray " << r << ": " << k << " crossings against "
                    << q.found;
                threes += k == capacity && capacity % 3 == 0;
            }
            ASSERT_TRUE(same_counts(one, many)) << "trial " << trial;
        }
    }
    limit_simd("best");
    EXPECT_GT(threes, 40);  // rays filled their hits with the third crossing of a cell
}

// The lanes' start, against the one-ray walk's, on the queries a render can give it: rays along
// an axis outside the lattice (missed) and inside it, a span that is empty (t_min > t_max), a
// query with no room for hits, rays starting inside the volume and on its faces, and lists
// longer than the lanes (the rest started as lanes free up) — each query's crossings and every
// count equal, on every instruction set; and a volume one sample thick, which has no cells.
TEST(PacketWalk, LanesStartAsTheOneRayWalkDoes) {
    Grid axes;  // anisotropic, off the origin, along the world axes: a ray along one stays on it
    axes.spacing = vec3(1.3, 0.7, 2.1);
    axes.origin = vec3(-5.0, 3.0, 2.0);
    const Volume v = blob_volume(ivec3(40, 33, 29), axes, 7, 7.0);
    const Macrocells blocks(v);
    const Box box = v.grid().world_bounds();
    const vec3 mid = box.center(), ext = box.extent();
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uint64_t met = 0;
    for (const std::string& isa : simd_targets_available()) {
        SCOPED_TRACE(isa);
        limit_simd(isa);
        const IsoTracer tracer(v, blocks, 0.05);
        for (int trial = 0; trial < 200; ++trial) {
            const int n = 1 + trial % 20;
            std::vector<SurfaceHit> want(std::size_t(n) * 16), got(want.size());
            std::vector<RayQuery> packet(static_cast<std::size_t>(n));
            for (int r = 0; r < n; ++r) {
                RayQuery& q = packet[std::size_t(r)];
                const int kind = (trial + r) % 6;
                const vec3 inside = mid + 0.45 * ext * vec3(u(rng), u(rng), u(rng));
                if (kind == 0) {  // along an index axis: missing the lattice, or through it
                    const vec3 axis = v.grid().index_to_world(vec3(0, 1, 0)) - v.grid().origin;
                    const vec3 off = r % 2 ? 3.0 * ext : vec3(0.0);
                    q.ray = Ray{inside + off - 200.0 * axis, glm::normalize(axis)};
                } else if (kind == 1) {  // from inside the volume
                    q.ray = Ray{inside, glm::normalize(vec3(u(rng), u(rng), u(rng)))};
                } else if (kind == 2) {  // from a corner of the lattice
                    q.ray = Ray{v.grid().index_to_world(vec3(0.0)), glm::normalize(mid - box.lo)};
                } else {
                    const vec3 dir = glm::normalize(vec3(u(rng), u(rng), u(rng)));
                    q.ray = Ray{inside - 300.0 * dir, dir};
                }
                q.t_min = kind == 3 ? 400.0 : 0.0;
                q.t_max = kind == 3 ? 350.0 : 1e9;  // kind 3: an empty span
                const std::size_t room = kind == 4 ? 0 : 1 + std::size_t(r % 16);
                q.hits = std::span<SurfaceHit>(got.data() + 16 * r, room);
            }
            CrossingCounters one, many;
            tracer.find_crossings_packet(packet, many);
            for (int r = 0; r < n; ++r) {
                const RayQuery& q = packet[std::size_t(r)];
                std::span<SurfaceHit> mine(want.data() + 16 * r, q.hits.size());
                const int k = tracer.find_crossings(q.ray, q.t_min, q.t_max, mine, one);
                ASSERT_TRUE(same_hits(mine.data(), k, q.hits.data(), q.found))
                    << "trial " << trial << " ray " << r << ": " << k << " against " << q.found;
                met += k > 0;
            }
            ASSERT_TRUE(same_counts(one, many)) << "trial " << trial;
        }
        // One sample thick: no cells, so no crossings either way.
        Grid thin;
        thin.dims = ivec3(12, 1, 9);
        Volume flat(thin, SampleType::float32);
        const Macrocells flat_blocks(flat);
        const IsoTracer flat_tracer(flat, flat_blocks, 0.5);
        std::vector<SurfaceHit> hits(4);
        std::vector<RayQuery> packet(3);
        for (RayQuery& q : packet) {
            q.ray = Ray{vec3(-5, 0, 4), glm::normalize(vec3(1, 0.01, 0.02))};
            q.t_min = 0.0;
            q.t_max = 1e9;
            q.hits = std::span<SurfaceHit>(hits);
            q.found = -1;
        }
        CrossingCounters c;
        flat_tracer.find_crossings_packet(packet, c);
        for (const RayQuery& q : packet) EXPECT_EQ(q.found, 0);
    }
    limit_simd("best");
    EXPECT_GT(met, 50 * simd_targets_available().size());  // rays that met the surface, per ISA
}

}  // namespace
}  // namespace isoink
