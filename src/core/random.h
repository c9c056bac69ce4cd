// The project's seeded random numbers: splitmix64 (Steele, Lea, Flood 2014), the same sequence on
// every platform and compiler, so a scene with a seed gives the same bits everywhere.
#pragma once

#include <cstdint>

namespace isoink {

// One step of the generator: advances `state` and returns the next 64-bit value.
inline std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// A stateless hash of one value (one generator step from state z), for per-pixel sequences.
inline std::uint64_t hash64(std::uint64_t z) { return splitmix64(z); }

// A uniform double in [0, 1) from the top 53 bits.
inline double unit_double(std::uint64_t bits) { return double(bits >> 11) / 9007199254740992.0; }

}  // namespace isoink
