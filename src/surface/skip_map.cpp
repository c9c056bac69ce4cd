#include "surface/skip_map.h"

#include "core/memory.h"

#include <tbb/parallel_for.h>

#include <algorithm>

namespace isoink {

std::vector<std::uint8_t> chessboard_distance(const std::vector<bool>& on, const ivec3& n) {
    const std::size_t count = std::size_t(n.x) * n.y * n.z;
    std::vector<std::uint8_t> d(count, 255);
    for (std::size_t i = 0; i < count; ++i)
        if (on[i]) d[i] = 0;
    auto at = [&](int x, int y, int z) -> std::uint8_t& {
        return d[std::size_t(x) + std::size_t(n.x) * (std::size_t(y) + std::size_t(n.y) * z)];
    };
    // Forward: the 13 neighbours met before a cell in x-fastest order; backward: the other 13.
    for (int pass = 0; pass < 2; ++pass) {
        const int s = pass == 0 ? -1 : 1;
        for (int zi = 0; zi < n.z; ++zi)
            for (int yi = 0; yi < n.y; ++yi)
                for (int xi = 0; xi < n.x; ++xi) {
                    const int x = pass == 0 ? xi : n.x - 1 - xi;
                    const int y = pass == 0 ? yi : n.y - 1 - yi;
                    const int z = pass == 0 ? zi : n.z - 1 - zi;
                    int best = at(x, y, z);
                    if (best == 0) continue;
                    for (int dz = -1; dz <= 1; ++dz)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                                // Only neighbours already visited in this pass's order.
                                const int key = dz * 9 + dy * 3 + dx;
                                if (key == 0 || (key < 0) != (s < 0)) continue;
                                const int a = x + dx, b = y + dy, c = z + dz;
                                if (a < 0 || b < 0 || c < 0 || a >= n.x || b >= n.y || c >= n.z)
                                    continue;
                                best = std::min(best, at(a, b, c) + 1);
                            }
                    at(x, y, z) = std::uint8_t(std::min(best, 255));
                }
    }
    return d;
}

SkipMap::SkipMap(const Volume& volume, const Macrocells& blocks, double iso)
    : blocks_(blocks.blocks()) {
    const std::size_t count = std::size_t(blocks_.x) * blocks_.y * blocks_.z;
    std::vector<bool> spans(count, false);
    std::vector<ivec3> spanning;
    mask_of_.assign(count, -1);
    for (int z = 0; z < blocks_.z; ++z)
        for (int y = 0; y < blocks_.y; ++y)
            for (int x = 0; x < blocks_.x; ++x)
                if (blocks.spans(ivec3(x, y, z), iso)) {
                    mask_of_[index(ivec3(x, y, z))] = std::int32_t(spanning.size());
                    spans[index(ivec3(x, y, z))] = true;
                    spanning.emplace_back(x, y, z);
                }
    distance_ = chessboard_distance(spans, blocks_);
    block_words_.resize(count);
    for (int z = 0; z < blocks_.z; ++z)
        for (int y = 0; y < blocks_.y; ++y)
            for (int x = 0; x < blocks_.x; ++x) {
                const std::size_t n = index(ivec3(x, y, z));
                const std::uint64_t above = blocks.lo(ivec3(x, y, z)) > iso ? 1 : 0;
                const std::uint64_t mask = mask_of_[n] < 0 ? 0 : std::uint64_t(mask_of_[n]);
                block_words_[n] = std::uint64_t(distance_[n]) | above << 8 | mask << 32;
            }
    check_allocation(spanning.size() * sizeof(CellMask), volume.source + " cell masks");
    masks_.assign(spanning.size(), CellMask{});
    const ivec3 cells = volume.dims() - 1;
    dispatch_sample_type(volume.type(), [&](auto tag) {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        const T* s = volume.samples<T>();
        tbb::parallel_for(std::size_t(0), spanning.size(), [&](std::size_t m) {
            const ivec3 lo = spanning[m] * B;
            const ivec3 hi = glm::min(lo + B, cells);  // last sample index of the block
            // Sign of each of the block's (B + 1)³ samples, then of each cell's 8 corners.
            bool sign[B + 1][B + 1][B + 1] = {};
            for (int k = lo.z; k <= hi.z; ++k)
                for (int j = lo.y; j <= hi.y; ++j) {
                    const T* row = s + volume.linear_index(0, j, k);
                    for (int i = lo.x; i <= hi.x; ++i)
                        sign[k - lo.z][j - lo.y][i - lo.x] = double(row[i]) - iso >= 0.0;
                }
            CellMask& mask = masks_[m];
            for (int z = 0; z < hi.z - lo.z; ++z)
                for (int y = 0; y < hi.y - lo.y; ++y)
                    for (int x = 0; x < hi.x - lo.x; ++x) {
                        int up = 0;
                        for (int n = 0; n < 8; ++n)
                            up += sign[z + (n >> 2)][y + ((n >> 1) & 1)][x + (n & 1)];
                        const std::uint64_t b = std::uint64_t(1) << (x + B * y);
                        if (up != 0 && up != 8) mask.mixed_bits[z] |= b;
                        if (up == 8) mask.positive_bits[z] |= b;
                    }
        });
        return 0;
    });
    lane_masks_.assign(masks_.size() * 4 * B, 0);
    tbb::parallel_for(std::size_t(0), masks_.size(), [&](std::size_t m) {
        // The cells within chessboard distance 1, 2, 3 of a mixed one: the mixed bits dilated
        // by one cell at a time (x: bit ± 1 within a row, y: bit ± 8, z: the neighbouring words).
        const std::uint64_t not_first = 0xfefefefefefefefeull, not_last = 0x7f7f7f7f7f7f7f7full;
        std::uint64_t near[4][B];
        for (int z = 0; z < B; ++z) near[0][z] = masks_[m].mixed_bits[z];
        for (int k = 1; k < 4; ++k) {
            std::uint64_t row[B];
            for (int z = 0; z < B; ++z) {
                const std::uint64_t w = near[k - 1][z];
                const std::uint64_t x = w | (w << 1 & not_first) | (w >> 1 & not_last);
                row[z] = x | x << B | x >> B;
            }
            for (int z = 0; z < B; ++z)
                near[k][z] = row[z] | (z > 0 ? row[z - 1] : 0) | (z + 1 < B ? row[z + 1] : 0);
        }
        for (int z = 0; z < B; ++z)
            for (int y = 0; y < B; ++y)
                for (int x = 0; x < B; ++x) {
                    const ivec3 l(x, y, z);
                    const int bit = x + B * y;
                    // The largest r ≤ 3 whose cube [l − r, l + r] holds no mixed cell.
                    int r = 3;
                    while (r > 0 && (near[r][z] >> bit & 1)) --r;
                    const std::uint64_t bits = std::uint64_t(masks_[m].mixed(l)) |
                                               std::uint64_t(masks_[m].positive(l)) << 1 |
                                               std::uint64_t(r) << 2;
                    lane_masks_[m * 4 * B + std::size_t(4 * z + y / 2)] |=
                        bits << (4 * (8 * (y % 2) + x));
                }
    });
}

}  // namespace isoink
