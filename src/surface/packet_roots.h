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

// Structure of arrays: lane i is cell segment i (see CellSegment). Lanes past `count` are
// ignored (their outputs are zero).
struct CellPacket {
    alignas(64) double v[8][packet_cells];  // corner values less the isovalue
    alignas(64) double entry[3][packet_cells];
    alignas(64) double dir[3][packet_cells];
    alignas(64) double s_max[packet_cells];
    int count = 0;
};

struct PacketRoots {
    alignas(64) double roots[3][packet_cells];  // s values, nearest first
    alignas(64) std::uint8_t rising[3][packet_cells];
    alignas(64) std::uint8_t count[packet_cells];
};

// `positive[i]`: the carried sign at lane i's entry on the way in, at its exit on the way out.
// Fewer than four cells go through cell_roots one by one (faster than half-empty lanes).
void packet_cell_roots(const CellPacket& cells, std::uint8_t positive[packet_cells],
                       PacketRoots& out);

}  // namespace isoink
