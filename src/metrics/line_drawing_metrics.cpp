#include "metrics/line_drawing_metrics.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace isoink {
namespace {

double point_segment_distance(const vec3& p, const vec3& a, const vec3& b) {
    const vec3 ab = b - a;
    const double l2 = glm::dot(ab, ab);
    const double t = l2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
    return glm::length(p - (a + t * ab));
}

// Segments hashed into cubes of side `cell` over every cube their box (widened by r) meets.
class SegmentGrid {
public:
    SegmentGrid(const std::vector<std::pair<vec3, vec3>>& segs, double r)
        : segs_(segs), r_(r), cell_(std::max(r, 1e-9) * 2.0) {
        for (std::size_t i = 0; i < segs.size(); ++i) {
            const ivec3 lo = key(glm::min(segs[i].first, segs[i].second) - r);
            const ivec3 hi = key(glm::max(segs[i].first, segs[i].second) + r);
            // A segment much longer than the cells is rare (pieces are about a voxel); cap the
            // cubes visited all the same.
            if (std::int64_t(hi.x - lo.x + 1) * (hi.y - lo.y + 1) * (hi.z - lo.z + 1) > 4096) {
                long_.push_back(i);
                continue;
            }
            for (int z = lo.z; z <= hi.z; ++z)
                for (int y = lo.y; y <= hi.y; ++y)
                    for (int x = lo.x; x <= hi.x; ++x) cells_[hash(ivec3(x, y, z))].push_back(i);
        }
    }
    bool near(const vec3& p) const {
        const auto it = cells_.find(hash(key(p)));
        if (it != cells_.end())
            for (std::size_t i : it->second)
                if (point_segment_distance(p, segs_[i].first, segs_[i].second) <= r_) return true;
        for (std::size_t i : long_)
            if (point_segment_distance(p, segs_[i].first, segs_[i].second) <= r_) return true;
        return false;
    }

private:
    ivec3 key(const vec3& p) const { return ivec3(glm::floor(p / cell_)); }
    static std::uint64_t hash(const ivec3& k) {
        return (std::uint64_t(std::uint32_t(k.x)) * 73856093ull) ^
               (std::uint64_t(std::uint32_t(k.y)) * 19349663ull) ^
               (std::uint64_t(std::uint32_t(k.z)) * 83492791ull);
    }
    const std::vector<std::pair<vec3, vec3>>& segs_;
    double r_, cell_;
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
    std::vector<std::size_t> long_;
};

}  // namespace

DrawingMetrics drawing_metrics(const std::vector<Polyline>& lines, const LineStyle& style,
                               const Camera& camera, double short_px) {
    DrawingMetrics m;
    const Polyline* run_line = nullptr;
    std::size_t run_end = 0;
    double run_length = 0.0, short_length = 0.0;
    auto close_run = [&] {
        if (!run_line) return;
        ++m.runs;
        if (run_length < short_px) {
            ++m.short_runs;
            short_length += run_length;
        }
        run_line = nullptr;
        run_length = 0.0;
    };
    for_each_piece(lines, style, camera, [&](const StylePiece& p, const LineStroke& s) {
        if (s.omit) {
            close_run();
            return;
        }
        if (run_line != p.line || run_end != p.i) close_run();
        const auto& pts = p.line->points;
        const double len = glm::length(camera.project(pts[p.j]) - camera.project(pts[p.i]));
        run_line = p.line;
        run_end = p.j;
        run_length += len;
        m.drawn_length_px += len;
        m.ink += len * s.width_px * s.opacity;
    });
    close_run();
    m.ink /= double(camera.width()) * double(camera.height());
    m.short_share = m.drawn_length_px > 0.0 ? short_length / m.drawn_length_px : 0.0;
    return m;
}

std::vector<std::pair<vec3, vec3>> drawn_segments(const std::vector<Polyline>& lines,
                                                  const LineStyle& style, const Camera& camera) {
    std::vector<std::pair<vec3, vec3>> out;
    for_each_piece(lines, style, camera, [&](const StylePiece& p, const LineStroke& s) {
        if (!s.omit) out.emplace_back(p.line->points[p.i], p.line->points[p.j]);
    });
    return out;
}

double share_near(const std::vector<vec3>& points,
                  const std::vector<std::pair<vec3, vec3>>& segments, double radius_mm) {
    if (points.empty()) return 0.0;
    const SegmentGrid grid(segments, radius_mm);
    std::size_t near = 0;
    for (const vec3& p : points) near += grid.near(p) ? 1 : 0;
    return double(near) / double(points.size());
}

Coherence coherence(const std::vector<std::pair<vec3, vec3>>& a,
                    const std::vector<std::pair<vec3, vec3>>& b,
                    const std::vector<vec3>& surface_points, double radius_mm) {
    Coherence c;
    c.radius_mm = radius_mm;
    auto ends = [](const std::vector<std::pair<vec3, vec3>>& s) {
        std::vector<vec3> p;
        for (const auto& [x, y] : s) {
            p.push_back(x);
            p.push_back(y);
        }
        return p;
    };
    const std::vector<vec3> pa = ends(a), pb = ends(b);
    c.vertices = pa.size() + pb.size();
    if (c.vertices)
        c.share = (share_near(pa, b, radius_mm) * double(pa.size()) +
                   share_near(pb, a, radius_mm) * double(pb.size())) /
                  double(c.vertices);
    c.chance =
        0.5 * (share_near(surface_points, a, radius_mm) + share_near(surface_points, b, radius_mm));
    return c;
}

}  // namespace isoink
