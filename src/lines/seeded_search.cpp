#include "lines/seeded_search.h"

#include "core/random.h"
#include "lines/cell_lines.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_set>

namespace isoink {
namespace {

// The largest Newton step a probe takes, in cells: a near-zero gradient would throw it far
// from anything its linearisation describes.
constexpr double max_step_cells = 4.0;

class Tracer {
public:
    Tracer(const CellLines& cells, const ivec3& dims) : cells_(cells), dims_(dims) {}

    ivec3 cell_of(std::uint64_t id) const {
        const std::uint64_t sx = std::uint64_t(dims_.x), sy = std::uint64_t(dims_.y);
        return ivec3(int(id % sx), int((id / sx) % sy), int(id / (sx * sy)));
    }
    std::uint64_t id_of(const ivec3& c) const {
        return std::uint64_t(c.x) +
               std::uint64_t(dims_.x) *
                   (std::uint64_t(c.y) + std::uint64_t(dims_.y) * std::uint64_t(c.z));
    }

    // Tests one cell; if it holds line, traces everything connected to it. True when it did.
    bool seed(std::uint64_t id) {
        if (!visited_.insert(id).second) return false;
        const std::size_t before = found_.size();
        if (cells_.segments(cell_of(id), found_, true) == 0) return false;
        std::deque<std::size_t> pending;
        for (std::size_t i = before; i < found_.size(); ++i) pending.push_back(i);
        while (!pending.empty()) {
            const std::size_t i = pending.front();
            pending.pop_front();
            // Copies: extracting the next cells appends to found_, which may move its elements.
            const LineSegment seg = found_[i];
            for (const std::uint64_t* k : {seg.key_a, seg.key_b}) {
                std::uint64_t next[2];
                const int n = cells_sharing(k, dims_, seg.cell, next);
                for (int j = 0; j < n; ++j) {
                    if (!visited_.insert(next[j]).second) continue;
                    const std::size_t at = found_.size();
                    cells_.segments(cell_of(next[j]), found_, true);
                    for (std::size_t m = at; m < found_.size(); ++m) pending.push_back(m);
                }
            }
        }
        return true;
    }

    // The cell holding an index-space point, or false when the point left the volume.
    bool cell_at(const vec3& p, std::uint64_t& id) const {
        ivec3 c;
        for (int a = 0; a < 3; ++a) {
            if (!(p[a] >= 0.0 && p[a] <= double(dims_[a] - 1))) return false;
            c[a] = std::min(int(p[a]), dims_[a] - 2);
        }
        id = id_of(c);
        return true;
    }

    // Walks a probe from p: a Newton step on f, a step on g, test the cell; at most `rounds` times.
    bool descend(vec3 p, int rounds) {
        std::uint64_t id;
        for (int r = 0; r < rounds; ++r) {
            for (int which = 0; which < 2; ++which) {
                vec3 grad;
                const double value = which == 0 ? cells_.f_at(p, grad) : cells_.g_at(p, grad);
                const double g2 = glm::dot(grad, grad);
                if (!(g2 > 0.0) || !std::isfinite(value)) return false;
                vec3 step = -value * grad / g2;
                const double len = glm::length(step);
                if (!std::isfinite(len)) return false;
                if (len > max_step_cells) step *= max_step_cells / len;
                p += step;
                if (!cell_at(p, id)) return false;
                // The paper tests the cell after each (f, g) pair; a cell reached by the f step
                // alone rarely holds the line and costs a full extraction to rule out.
                if (which == 1 && seed(id)) return true;
            }
        }
        return false;
    }

    std::vector<LineSegment>& found() { return found_; }
    std::size_t visited() const { return visited_.size(); }

private:
    const CellLines& cells_;
    ivec3 dims_;
    std::unordered_set<std::uint64_t> visited_;
    std::vector<LineSegment> found_;
};

}  // namespace

std::vector<LineSegment> find_segments_seeded(const Volume& volume, const Macrocells& blocks,
                                              double iso, const LineFunction& fn,
                                              const SeedingOptions& options,
                                              LineCounters* counters) {
    LineCounters c;
    const ivec3 d = volume.dims();
    if (d.x < 2 || d.y < 2 || d.z < 2) {
        if (counters) *counters = c;
        return {};
    }
    const CellLines cells(volume, iso, fn);
    Tracer tracer(cells, d);
    if (options.previous_cells) {
        const std::uint64_t cell_count = std::uint64_t(d.x - 1) * (d.y - 1) * (d.z - 1);
        std::size_t lost = 0;
        std::size_t tried = 0;
        for (std::uint64_t id : *options.previous_cells) {
            if ((tried++ & 255) == 0) check_cancel(options.cancel);
            const ivec3 q = tracer.cell_of(id);
            if (q.x > d.x - 2 || q.y > d.y - 2 || q.z > d.z - 2 || cell_count == 0) continue;
            if (tracer.seed(id)) {
                ++c.seed_cells;
            } else if (options.previous_descent_stride > 0 &&
                       lost++ % std::size_t(options.previous_descent_stride) == 0) {
                // The line moved off this cell (a new view or isovalue): walk toward where it went.
                ++c.probes;
                if (tracer.descend(vec3(q) + 0.5, options.descent_iterations)) ++c.probe_hits;
            }
        }
    }
    if (options.probes > 0) {
        // Probes start in macrocells that span τ, chosen uniformly, at uniform points inside.
        const std::vector<ivec3> active = blocks.spanning(iso);
        std::uint64_t state = options.seed ^ 0x5EEDED11E5ull;
        for (int i = 0; i < options.probes && !active.empty(); ++i) {
            check_cancel(options.cancel);
            const ivec3 b = active[splitmix64(state) % active.size()];
            vec3 p;
            for (int a = 0; a < 3; ++a) {
                const double lo = b[a] * Macrocells::block_cells;
                const double hi = std::min(lo + Macrocells::block_cells, double(d[a] - 1));
                p[a] = lo + unit_double(splitmix64(state)) * (hi - lo);
            }
            ++c.probes;
            std::uint64_t id;
            if (tracer.cell_at(p, id) && tracer.seed(id))
                ++c.probe_hits;
            else if (tracer.descend(p, options.descent_iterations))
                ++c.probe_hits;
        }
    }
    std::vector<LineSegment>& found = tracer.found();
    found.erase(
        std::remove_if(found.begin(), found.end(), [](const LineSegment& s) { return s.rejected; }),
        found.end());
    c.cells_visited = tracer.visited();
    c.segments = found.size();
    if (counters) *counters = c;
    return std::move(found);
}

std::vector<std::uint64_t> segment_cells(const std::vector<LineSegment>& segments) {
    std::vector<std::uint64_t> cells;
    cells.reserve(segments.size());
    for (const LineSegment& s : segments) cells.push_back(s.cell);
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    return cells;
}

}  // namespace isoink
