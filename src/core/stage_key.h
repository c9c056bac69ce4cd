// Stage keys (DESIGN.md "Stage keys, caches and batches"): a 64-bit FNV-1a hash of everything a
// stage's product depends on, so a stage whose key did not change is not rerun. Values are
// hashed by their bytes (doubles by their bit patterns: 0.1 + 0.2 is not 0.3 here either).
#pragma once

#include <cstdint>
#include <cstring>
#include <string_view>

namespace isoink {

class StageKey {
public:
    StageKey& add(std::string_view text) {
        add_bytes(text.data(), text.size());
        return add(std::uint64_t(text.size()));  // "ab"+"c" differs from "a"+"bc"
    }
    StageKey& add(double x) {
        if (x == 0.0) x = 0.0;  // −0 and +0 give the same products
        std::uint64_t bits;
        std::memcpy(&bits, &x, sizeof bits);
        return add(bits);
    }
    StageKey& add(std::uint64_t x) {
        add_bytes(&x, sizeof x);
        return *this;
    }
    StageKey& add(bool b) { return add(std::uint64_t(b ? 1 : 0)); }
    std::uint64_t value() const { return h_; }

private:
    void add_bytes(const void* p, std::size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ b[i]) * 0x100000001B3ull;
    }
    std::uint64_t h_ = 0xCBF29CE484222325ull;
};

}  // namespace isoink
