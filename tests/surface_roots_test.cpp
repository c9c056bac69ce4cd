// Exact trilinear roots against a dense brute-force search, on random cells and on the cases
// that break naive code: grazing rays, axis-parallel rays, rays along faces and edges, roots on
// corners and faces, isovalues equal to sample values.
#include "core/simd.h"
#include "surface/crossings.h"
#include "surface/packet_roots.h"
#include "surface/trilinear_roots.h"
#include "volume/voxel_view.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace isoink {
namespace {

double eval(const CellSegment& s, double t) {
    return VoxelView<float>::trilinear(s.v, glm::clamp(s.entry + t * s.dir, vec3(0.0), vec3(1.0)));
}

// Sign changes of f ≥ 0 on a dense grid of the segment, each bisected to machine precision.
std::vector<double> brute_roots(const CellSegment& s, int n = 200000) {
    std::vector<double> roots;
    double prev_t = 0.0;
    bool prev = eval(s, 0.0) >= 0.0;
    for (int i = 1; i <= n; ++i) {
        const double t = s.s_max * i / n;
        const bool pos = eval(s, t) >= 0.0;
        if (pos != prev) {
            double lo = prev_t, hi = t;
            for (int k = 0; k < 80; ++k) {
                const double mid = 0.5 * (lo + hi);
                ((eval(s, mid) >= 0.0) == prev ? lo : hi) = mid;
            }
            roots.push_back(0.5 * (lo + hi));
        }
        prev = pos;
        prev_t = t;
    }
    return roots;
}

void expect_roots_match(const CellSegment& s, const std::string& what) {
    bool positive = eval(s, 0.0) >= 0.0;
    double roots[3];
    const int n = cell_roots(s, positive, roots);
    const std::vector<double> truth = brute_roots(s);
    ASSERT_EQ(std::size_t(n), truth.size()) << what;
    // The segment is within one cell, so 1e-6 of s_max · |dir| is below 1e-6 of the cell size.
    const double tol = 1e-6 / std::max(1.0, glm::length(s.dir));
    for (int i = 0; i < n; ++i) EXPECT_NEAR(roots[i], truth[i], tol) << what << " root " << i;
    EXPECT_EQ(positive, eval(s, s.s_max) >= 0.0) << what;
}

// The segment of the line p + t d inside the unit cube, or false.
bool clip_to_cell(const vec3& p, const vec3& d, CellSegment& s) {
    double t0 = -1e9, t1 = 1e9;
    if (!clip_ray_to_box(Ray{p, d}, Box{vec3(0), vec3(1)}, t0, t1) || t1 - t0 < 1e-9) return false;
    s.entry = p + t0 * d;
    s.dir = d;
    s.s_max = t1 - t0;
    return true;
}

// The cubic along the ray, as the sum over corners of v · (a_x + b_x s)(a_y + b_y s)(a_z + b_z s)
// written out one coefficient at a time: the SSE2 lanes of cell_cubic must give these bits (the
// crossings, and so the images, depend on them), and the cubic must equal the interpolant.
TEST(TrilinearRoots, CellCubicLanesGiveTheScalarSumsBits) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 20000; ++trial) {
        CellSegment s;
        for (double& v : s.v) v = trial % 4 == 0 ? std::round(8.0 * u(rng)) : u(rng);
        s.entry = 0.5 * (vec3(u(rng), u(rng), u(rng)) + 1.0);
        s.dir = vec3(u(rng), u(rng), u(rng)) * (trial % 3 == 0 ? 1e-3 : 2.0);
        s.s_max = 0.25 + 0.5 * (u(rng) + 1.0);
        double want[4] = {0.0, 0.0, 0.0, 0.0};
        for (int n = 0; n < 8; ++n) {
            const vec3& e = s.entry;
            const vec3& d = s.dir;
            const double ax = (n & 1) ? e.x : 1.0 - e.x, bx = (n & 1) ? d.x : -d.x;
            const double ay = (n & 2) ? e.y : 1.0 - e.y, by = (n & 2) ? d.y : -d.y;
            const double az = (n & 4) ? e.z : 1.0 - e.z, bz = (n & 4) ? d.z : -d.z;
            const double v = s.v[n];
            want[0] += v * ax * ay * az;
            want[1] += v * (bx * ay * az + ax * by * az + ax * ay * bz);
            want[2] += v * (ax * by * bz + bx * ay * bz + bx * by * az);
            want[3] += v * bx * by * bz;
        }
        double c[4];
        cell_cubic(s, c);
        for (int k = 0; k < 4; ++k) ASSERT_EQ(c[k], want[k]) << "trial " << trial << " c" << k;
        const double t = 0.3 * s.s_max;
        const vec3 p = s.entry + t * s.dir;
        if (glm::all(glm::greaterThanEqual(p, vec3(0.0))) &&
            glm::all(glm::lessThanEqual(p, vec3(1.0))))
            EXPECT_NEAR(((c[3] * t + c[2]) * t + c[1]) * t + c[0], eval(s, t), 1e-12);
    }
}

TEST(TrilinearRoots, MatchBruteForceOnRandomCells) {
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.0, 1.0);
    int tested = 0, with_roots = 0, multi = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        CellSegment s;
        for (double& v : s.v) v = u(rng);
        const vec3 p(w(rng), w(rng), w(rng));
        const vec3 d = glm::normalize(vec3(u(rng), u(rng), u(rng)));
        if (!clip_to_cell(p - 2.0 * d, d, s)) continue;
        expect_roots_match(s, "trial " + std::to_string(trial));
        ++tested;
        const auto r = brute_roots(s, 20000);
        with_roots += !r.empty();
        multi += r.size() > 1;
    }
    EXPECT_GT(tested, 2500);
    EXPECT_GT(with_roots, 500);
    EXPECT_GT(multi, 10);  // the two- and three-root cases are exercised
}

TEST(TrilinearRoots, AxisParallelFaceAndEdgeRays) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.0, 1.0);
    for (int trial = 0; trial < 600; ++trial) {
        CellSegment s;
        for (double& v : s.v) v = u(rng);
        const int axis = trial % 3;
        vec3 p(w(rng), w(rng), w(rng));
        // A third of the rays run along a face (one other coordinate 0 or 1), a third along an
        // edge.
        const int kind = (trial / 3) % 3;
        if (kind >= 1) p[(axis + 1) % 3] = double(trial & 1);
        if (kind == 2) p[(axis + 2) % 3] = double((trial >> 1) & 1);
        vec3 d(0.0);
        d[axis] = (trial & 4) ? 1.0 : -1.0;
        p[axis] = d[axis] > 0 ? 0.0 : 1.0;
        s.entry = p;
        s.dir = d;
        s.s_max = 1.0;
        expect_roots_match(s, "axis trial " + std::to_string(trial));
    }
}

TEST(TrilinearRoots, GrazingRaysFindBothNearbyRoots) {
    // The saddle f = 4 (x − ½)(y − ½) + ε along the diagonal y = 1 − x is −4 (x − ½)² + ε: a ray
    // grazing the surface, with two roots at x = ½ ± √ε / 2, closer together as ε shrinks.
    for (double eps : {1e-2, 1e-4, 1e-6, 1e-8}) {
        CellSegment s;
        for (int n = 0; n < 8; ++n) {
            const double x = n & 1, y = (n >> 1) & 1;
            s.v[n] = 4.0 * (x - 0.5) * (y - 0.5) + eps;
        }
        s.entry = vec3(0, 1, 0.3);
        s.dir = glm::normalize(vec3(1, -1, 0));
        s.s_max = std::sqrt(2.0);
        bool positive = eval(s, 0.0) >= 0.0;
        double roots[3];
        ASSERT_EQ(cell_roots(s, positive, roots), 2) << "eps " << eps;
        const double half = std::sqrt(2.0) * std::sqrt(eps) / 2.0;  // arc length along the ray
        EXPECT_NEAR(roots[0], std::sqrt(2.0) / 2 - half, 1e-9) << eps;
        EXPECT_NEAR(roots[1], std::sqrt(2.0) / 2 + half, 1e-9) << eps;
    }
}

TEST(TrilinearRoots, RootsAtCornersAndIsovaluesEqualToSamples) {
    // Corner 0 exactly at the isovalue; the ray starts on it.
    CellSegment s;
    const double v[8] = {0.0, 1.0, -1.0, 0.5, 0.25, -0.5, 1.0, -2.0};
    std::copy(v, v + 8, s.v);
    s.entry = vec3(0.0);
    s.dir = glm::normalize(vec3(1, 1, 1));
    s.s_max = std::sqrt(3.0);
    expect_roots_match(s, "from corner");
    // A ray through the far corner whose value is exactly the isovalue.
    s.v[7] = 0.0;
    expect_roots_match(s, "to corner");
    // One-signed cells report nothing, even with zeros on corners.
    for (double& x : s.v) x = std::abs(x);
    bool positive = true;
    double roots[3];
    EXPECT_EQ(cell_roots(s, positive, roots), 0);
    EXPECT_TRUE(positive);
}

// Where the field is linear along the ray the cubic is a line, Newton's first step lands on the
// root, and the next step is zero: the search stops there. Its answer is the root to the
// rounding of the arithmetic (a few ulps), not somewhere in a 1e-12 bracket that bisection
// would leave — which is what a search that only accepts steps strictly inside the bracket did,
// every time the root lay on the bracket's end (forty bisections).
TEST(TrilinearRoots, NewtonStopsOnTheRootOfALinearField) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.05, 0.95), w(-1.0, 1.0);
    int checked = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        // f = g · (p − p0): linear in the cell, so the trilinear interpolant of its corners.
        const vec3 g = glm::normalize(vec3(w(rng), w(rng), w(rng)));
        const vec3 p0(u(rng), u(rng), u(rng));
        CellSegment s;
        for (int n = 0; n < 8; ++n)
            s.v[n] = glm::dot(g, vec3(n & 1, (n >> 1) & 1, (n >> 2) & 1) - p0);
        const vec3 d = glm::normalize(vec3(w(rng), w(rng), w(rng)));
        if (!clip_to_cell(p0 - 2.0 * d, d, s)) continue;
        const double along = glm::dot(g, d);
        if (std::abs(along) < 0.2) continue;  // well conditioned: the field changes along the ray
        const double truth = -glm::dot(g, s.entry - p0) / along;
        if (truth < 0.05 * s.s_max || truth > 0.95 * s.s_max) continue;
        bool positive = eval(s, 0.0) >= 0.0;
        double roots[3];
        ASSERT_EQ(cell_roots(s, positive, roots), 1) << trial;
        EXPECT_NEAR(roots[0], truth, 1e-14 * s.s_max) << trial;
        ++checked;
    }
    EXPECT_GT(checked, 500);
}

// Cell segments with a carried side for the packet tests: three roots near the diagonal,
// grazing saddles, rays along an axis on a face, corners at the isovalue, plateaus, one-sided
// cells, tiny and huge values, and short pieces of segments.
struct RootsCorpus {
    std::vector<CellSegment> cells;
    std::vector<bool> carried;
};
RootsCorpus roots_corpus() {
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.0, 1.0);
    RootsCorpus c;
    std::vector<CellSegment>& cells = c.cells;
    std::vector<bool>& carried = c.carried;
    while (cells.size() < 20000) {
        CellSegment s;
        const int kind = int(cells.size() % 8);
        for (double& v : s.v) v = u(rng);
        vec3 p(w(rng), w(rng), w(rng));
        vec3 d = glm::normalize(vec3(u(rng), u(rng), u(rng)));
        if (kind == 0) {  // (x − a)(y − b)(z − c) near the diagonal: three roots
            const double a = 0.1 + 0.8 * w(rng), b = 0.1 + 0.8 * w(rng), c = 0.1 + 0.8 * w(rng);
            for (int n = 0; n < 8; ++n)
                s.v[n] = ((n & 1) - a) * (((n >> 1) & 1) - b) * ((n >> 2) - c);
            p = vec3(0.5) + 0.02 * vec3(u(rng), u(rng), u(rng));
            d = glm::normalize(vec3(1.0) + 0.05 * vec3(u(rng), u(rng), u(rng)));
        } else if (kind == 1) {  // grazing the saddle 4 (x − ½)(y − ½) + ε
            const double eps = std::pow(10.0, -2.0 - 6.0 * w(rng));
            for (int n = 0; n < 8; ++n)
                s.v[n] = 4.0 * ((n & 1) - 0.5) * (((n >> 1) & 1) - 0.5) + eps;
            p = vec3(0.0, 1.0, w(rng));
            d = glm::normalize(vec3(1.0, -1.0, 0.1 * u(rng)));
        } else if (kind == 2) {  // along an axis, on a face
            const int a = int(rng() % 3);
            d = vec3(0.0);
            d[a] = (rng() & 1) ? 1.0 : -1.0;
            p[(a + 1) % 3] = double(rng() & 1);
        } else if (kind == 3) {  // corners exactly at the isovalue
            for (int n = 0; n < 8; n += 1 + int(rng() % 3)) s.v[n] = 0.0;
        } else if (kind == 4) {  // a plateau: every corner at the isovalue, or all but one
            for (double& v : s.v) v = 0.0;
            if (rng() & 1) s.v[rng() % 8] = u(rng);
        } else if (kind == 5) {  // one-sided
            const double sign = (rng() & 1) ? 1.0 : -1.0;
            for (double& v : s.v) v = sign * std::abs(v);
        } else if (kind == 6) {  // tiny values (a field scaled by 1e-30) and huge ones
            const double scale = (rng() & 1) ? 1e-30 : 1e30;
            for (double& v : s.v) v *= scale;
        }
        if (!clip_to_cell(p - 2.0 * d, d, s)) continue;
        if (kind == 7) s.s_max *= std::pow(10.0, -12.0 * w(rng));  // a short piece of the segment
        cells.push_back(s);
        // Mostly the sign at the entry, sometimes the other (a face the last cell rounded).
        carried.push_back((rng() % 5 == 0) != (eval(s, 0.0) >= 0.0));
    }
    return c;
}

// Up to `fill` cells of the corpus from `next` into a packet, with their carried sides.
void fill_packet(const RootsCorpus& corpus, std::size_t next, int fill, CellPacket& packet,
                 std::uint8_t* positive) {
    packet.count = int(std::min<std::size_t>(std::size_t(fill), corpus.cells.size() - next));
    for (int l = 0; l < packet.count; ++l) {
        const CellSegment& c = corpus.cells[next + std::size_t(l)];
        for (int n = 0; n < 8; ++n) packet.v[n][l] = c.v[n];
        for (int a = 0; a < 3; ++a) {
            packet.entry[a][l] = c.entry[a];
            packet.dir[a][l] = c.dir[a];
        }
        packet.s_max[l] = c.s_max;
        positive[l] = corpus.carried[next + std::size_t(l)];
    }
}

// A packet of cells in SIMD lanes gives cell_roots' answers to the bit in every lane, on every
// instruction set the CPU has, for packets of every fill: random cells and rays, three roots
// ((x − a)(y − b)(z − c) near the diagonal), grazing rays (two roots 1e-4 apart), axis-parallel
// rays along faces, cells with corners exactly at the isovalue, plateaus of zeros, one-sided cells
// with either carried sign (the entry crossing), and segments from a full diagonal down to 1e-12.
TEST(PacketRoots, EveryLaneIsTheScalarRootsToTheBitOnEveryInstructionSet) {
    const RootsCorpus corpus = roots_corpus();
    const std::vector<CellSegment>& cells = corpus.cells;
    const std::vector<bool>& carried = corpus.carried;
    // The scalar answers.
    std::vector<int> count(cells.size());
    std::vector<std::array<double, 3>> roots(cells.size());
    std::vector<std::array<bool, 3>> rising(cells.size());
    std::vector<bool> side_out(cells.size());
    int with[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < cells.size(); ++i) {
        bool positive = carried[i];
        count[i] = cell_roots(cells[i], positive, roots[i].data(), rising[i].data());
        side_out[i] = positive;
        ++with[count[i]];
    }
    EXPECT_GT(with[1], 2000);
    EXPECT_GT(with[2], 500);
    EXPECT_GT(with[3], 1000);
    const std::vector<std::string> isas = simd_targets_available();
    for (const std::string& isa : isas) {
        SCOPED_TRACE(isa);
        limit_simd(isa);
        std::size_t next = 0, mismatches = 0;
        for (int fill = 1; next < cells.size(); fill = fill % packet_cells + 1) {
            CellPacket packet;
            std::uint8_t positive[packet_cells] = {};
            fill_packet(corpus, next, fill, packet, positive);
            PacketRoots out;
            packet_cell_roots(packet, positive, out);
            for (int l = 0; l < packet.count; ++l) {
                const std::size_t i = next + std::size_t(l);
                bool same = out.count[l] == count[i] && bool(positive[l]) == side_out[i];
                for (int r = 0; same && r < count[i]; ++r)
                    same = out.roots[r][l] == roots[i][r] && bool(out.rising[r][l]) == rising[i][r];
                if (!same && mismatches++ < 5)
                    ADD_FAILURE() << "cell " << i << ": " << int(out.count[l]) << " roots, scalar "
                                  << count[i] << "; first " << out.roots[0][l] << " vs "
                                  << roots[i][0];
            }
            for (int l = packet.count; l < packet_cells; ++l) EXPECT_EQ(out.count[l], 0);
            next += std::size_t(packet.count);
        }
        EXPECT_EQ(mismatches, 0u);
    }
    limit_simd("best");
}

// For a cell whose corners are on both sides, the side cell_roots returns at the exit is the
// interpolant's at s_max, whichever side is carried in: what lets a packet's walk go on before
// a cell's roots are found (packet_cell_brackets). Every mixed cell of the corpus, both sides.
TEST(PacketRoots, AMixedCellIsLeftByTheSideAtItsEndWhateverSideComesIn) {
    const RootsCorpus corpus = roots_corpus();
    int mixed = 0, against = 0;
    for (const CellSegment& cell : corpus.cells) {
        bool pos = false, neg = false;
        for (const double v : cell.v) (v >= 0.0 ? pos : neg) = true;
        if (!pos || !neg) continue;
        ++mixed;
        const bool end = eval(cell, cell.s_max) >= 0.0;
        for (const bool carried : {false, true}) {
            bool side = carried;
            double roots[3];
            cell_roots(cell, side, roots);
            EXPECT_EQ(side, end) << "a mixed cell carrying " << carried;
            against += carried != end;
        }
    }
    EXPECT_GT(mixed, 10000);
    EXPECT_GT(against, 10000);  // half the cases carry the side the cell does not end on
}

// packet_cell_roots in two halves — the brackets of a packet, then the brackets of many packets
// refined together in other packets — gives its counts, rising flags, exit sides and roots to
// the bit, on every instruction set, for packets of every fill and brackets from any cells.
TEST(PacketRoots, BracketsRefinedLaterAreTheRootsToTheBit) {
    const RootsCorpus corpus = roots_corpus();
    const std::vector<CellSegment>& cells = corpus.cells;
    for (const std::string& isa : simd_targets_available()) {
        SCOPED_TRACE(isa);
        limit_simd(isa);
        std::size_t next = 0, mismatches = 0, refined = 0;
        // Brackets waiting to be refined, with the root packet_cell_roots gave each.
        BracketPacket waiting;
        double want[packet_room];
        auto refine = [&] {
            double got[packet_cells];
            packet_refine(waiting, got);
            for (int l = 0; l < waiting.cells.count; ++l)
                if (got[l] != want[l] && mismatches++ < 5)
                    ADD_FAILURE() << "refined " << got[l] << " against " << want[l];
            refined += std::size_t(waiting.cells.count);
            waiting.cells.count = 0;
        };
        for (int fill = 1; next < cells.size(); fill = fill % packet_cells + 1) {
            CellPacket packet;
            std::uint8_t side_roots[packet_cells] = {}, side_brackets[packet_cells] = {};
            fill_packet(corpus, next, fill, packet, side_roots);
            std::copy(side_roots, side_roots + packet_cells, side_brackets);
            PacketRoots roots;
            packet_cell_roots(packet, side_roots, roots);
            PacketBrackets b;
            packet_cell_brackets(packet, side_brackets, b);
            for (int l = 0; l < packet.count; ++l) {
                bool same = b.count[l] == roots.count[l] && side_brackets[l] == side_roots[l];
                for (int r = 0; same && r < roots.count[l]; ++r)
                    same = b.rising[r][l] == roots.rising[r][l];
                if (!same && mismatches++ < 5)
                    ADD_FAILURE() << "cell " << next + std::size_t(l) << ": " << int(b.count[l])
                                  << " brackets against " << int(roots.count[l]) << " roots";
                for (int r = 0; r < roots.count[l]; ++r) {
                    const int k = waiting.cells.count++;
                    for (int n = 0; n < 8; ++n) waiting.cells.v[n][k] = packet.v[n][l];
                    for (int a = 0; a < 3; ++a) {
                        waiting.cells.entry[a][k] = packet.entry[a][l];
                        waiting.cells.dir[a][k] = packet.dir[a][l];
                    }
                    waiting.cells.s_max[k] = packet.s_max[l];
                    for (int n = 0; n < 4; ++n) waiting.c[n][k] = b.c[n][l];
                    waiting.lo[k] = b.lo[r][l];
                    waiting.hi[k] = b.hi[r][l];
                    waiting.lo_positive[k] = b.lo_positive[r][l];
                    want[k] = roots.roots[r][l];
                    // Refined in packets of every fill, from one to eight.
                    if (waiting.cells.count == 1 + int(refined % packet_cells)) refine();
                }
            }
            next += std::size_t(packet.count);
        }
        if (waiting.cells.count > 0) refine();
        EXPECT_EQ(mismatches, 0u);
        EXPECT_GT(refined, 15000u);
    }
    limit_simd("best");
}

}  // namespace
}  // namespace isoink
