#include "lines/brute_force.h"

#include "lines/cell_lines.h"

#include <tbb/parallel_for.h>

#include <atomic>

namespace isoink {
namespace {

// Whether a cutting plane passes through block b (its world corners fall on both sides).
bool plane_crosses_block(const Volume& volume, const ivec3& lo, const ivec3& hi,
                         const LineFunction& fn) {
    if (fn.kind != LineType::plane) return true;
    bool below = false, above = false;
    for (int n = 0; n < 8; ++n) {
        const ivec3 q((n & 1) ? hi.x : lo.x, (n & 2) ? hi.y : lo.y, (n & 4) ? hi.z : lo.z);
        const double d = glm::dot(volume.grid().index_to_world(vec3(q)), fn.normal) - fn.offset_mm;
        below = below || d < 0.0;
        above = above || d >= 0.0;
    }
    return below && above;
}

}  // namespace

std::vector<LineSegment> find_segments_brute(const Volume& volume, const Macrocells& blocks,
                                             double iso, const LineFunction& fn,
                                             LineCounters* counters, const CancelToken* cancel) {
    const ivec3 d = volume.dims();
    if (d.x < 2 || d.y < 2 || d.z < 2) {
        if (counters) *counters = LineCounters{};
        return {};
    }
    const CellLines cells(volume, iso, fn);
    const ivec3 nb = blocks.blocks();
    const std::size_t count = std::size_t(nb.x) * nb.y * nb.z;
    std::vector<std::vector<LineSegment>> per_block(count);
    std::atomic<std::uint64_t> visited{0};
    tbb::parallel_for(std::size_t(0), count, [&](std::size_t n) {
        const ivec3 b(int(n % nb.x), int((n / nb.x) % nb.y), int(n / (std::size_t(nb.x) * nb.y)));
        if (!blocks.spans(b, iso)) return;
        check_cancel(cancel);
        const ivec3 lo = b * Macrocells::block_cells,
                    hi = glm::min(lo + Macrocells::block_cells, d - 1);
        if (!plane_crosses_block(volume, lo, hi, fn)) return;
        std::uint64_t local = 0;
        for (int z = lo.z; z < hi.z; ++z)
            for (int y = lo.y; y < hi.y; ++y)
                for (int x = lo.x; x < hi.x; ++x, ++local)
                    cells.segments(ivec3(x, y, z), per_block[n]);
        visited += local;
    });
    std::vector<LineSegment> segs;
    for (auto& v : per_block) segs.insert(segs.end(), v.begin(), v.end());
    if (counters) {
        *counters = LineCounters{};
        counters->cells_visited = visited.load();
        counters->segments = segs.size();
    }
    return segs;
}

std::vector<Polyline> make_polylines(const std::vector<LineSegment>& segments,
                                     const LineFunction& fn, LineCounters* counters) {
    std::uint64_t ends = 0;
    std::vector<Polyline> lines = chain_segments(segments, &ends);
    const bool radial = fn.radial;
    for (Polyline& l : lines) {
        l.type = fn.kind;
        l.plane = fn.plane;
        if (!radial) l.radial.clear();
    }
    if (counters) counters->open_ends = ends;
    return lines;
}

std::vector<Polyline> extract_lines(const Volume& volume, const Macrocells& blocks, double iso,
                                    const LineFunction& fn, LineCounters* counters) {
    LineCounters c;
    const std::vector<LineSegment> segs = find_segments_brute(volume, blocks, iso, fn, &c);
    std::vector<Polyline> lines = make_polylines(segs, fn, &c);
    if (counters) *counters = c;
    return lines;
}

std::vector<Polyline> extract_contours(const Volume& volume, const Macrocells& blocks, double iso,
                                       const Camera& camera, LineCounters* counters) {
    LineFunction fn;
    fn.camera = &camera;
    return extract_lines(volume, blocks, iso, fn, counters);
}

}  // namespace isoink
