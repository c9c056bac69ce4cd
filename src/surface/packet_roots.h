// The exact crossings of a packet of cells at once: cell_roots (trilinear_roots.h) for up to
// packet_cells cell segments in SIMD lanes — the cubic's coefficients, the one-sided and
// Bernstein tests, the derivative's roots, the signs at the breaks, and Newton steps inside
// shrinking brackets, each lane stopping when its own scalar loop would (masked steps, at most
// 60). Every lane does the scalar function's operations in its order, with no fused
// multiply-adds, so its roots, sides and counts are cell_roots' to the bit, on every instruction
// set (Highway's dynamic dispatch: 2 lanes of double on SSE4, 4 on AVX2, 8 on AVX-512).
#pragma once

#include <cstdint>

namespace isoink {

constexpr int packet_cells = 8;

// Structure of arrays: lane i is cell segment i (see CellSegment); count ≤ packet_cells. Lanes
// past `count` are ignored (their outputs are zero). The columns are twice as long, so that a
// queue being filled can store a whole vector of lanes past its count.
constexpr int packet_room = 2 * packet_cells;
struct CellPacket {
    alignas(64) double v[8][packet_room];  // corner values less the isovalue
    alignas(64) double entry[3][packet_room];
    alignas(64) double dir[3][packet_room];
    alignas(64) double s_max[packet_room];
    int count = 0;
};

struct PacketRoots {
    alignas(64) double roots[3][packet_cells];  // s values, nearest first
    alignas(64) std::uint8_t rising[3][packet_cells];
    alignas(64) std::uint8_t count[packet_cells];
};

// What packet_cell_roots finds before it refines: each cell's count of roots and, for each root,
// the bracket [lo, hi] it is refined in, the side at lo, and whether the field rises through
// it; and the cell's cubic.
struct PacketBrackets {
    alignas(64) double lo[3][packet_cells], hi[3][packet_cells];
    alignas(64) double c[4][packet_cells];
    alignas(64) double lo_positive[3][packet_cells];  // 1: the field at lo is ≥ the isovalue
    alignas(64) std::uint8_t rising[3][packet_cells];
    alignas(64) std::uint8_t count[packet_cells];
};

// Brackets to refine, one per lane, each with its cell and cubic (from PacketBrackets);
// cells.count says how many.
struct BracketPacket {
    CellPacket cells;
    alignas(64) double c[4][packet_room];
    alignas(64) double lo[packet_room], hi[packet_room];
    alignas(64) double lo_positive[packet_room];  // 1: the field at lo is ≥ the isovalue
};

// `positive[i]`: the carried sign at lane i's entry on the way in, at its exit on the way out.
// Fewer than four cells go through cell_roots one by one (faster than half-empty lanes).
void packet_cell_roots(const CellPacket& cells, std::uint8_t positive[packet_cells],
                       PacketRoots& out);

// packet_cell_roots in two halves, so that roots from many packets are refined together: the
// brackets (the counts, the rising flags and the sides at the exit as packet_cell_roots gives
// them), then up to packet_cells brackets refined at once, each root packet_cell_roots' to the
// bit. For a cell whose corners are on both sides the side it is left by is the interpolant's
// at s_max whatever side is carried in (the last break is s_max, and where the Bernstein bound
// ends the search early, its margin puts s_max on the carried side).
void packet_cell_brackets(const CellPacket& cells, std::uint8_t positive[packet_cells],
                          PacketBrackets& out);
void packet_refine(const BracketPacket& brackets, double roots[packet_cells]);

}  // namespace isoink
