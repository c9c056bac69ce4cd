#include "contours/plane_distance.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace isoink {
namespace {

struct Edge {
    vec2 a, b;
    bool parts = true;  // false: run along twice, in opposite directions (a keyhole's cut)
};

using PointKey = std::pair<long long, long long>;
PointKey key_of(const vec2& p) { return {std::llround(p.x * 1e4), std::llround(p.y * 1e4)}; }

std::vector<Edge> edges_of(const ContourPlane& plane) {
    std::vector<Edge> edges;
    for (const auto& poly : plane.polygons)
        for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
            edges.push_back(Edge{poly[j], poly[i]});
    // Pair each edge with one running the other way between the same points (to 0.1 µm).
    std::map<std::pair<PointKey, PointKey>, std::vector<std::size_t>> by_ends;
    for (std::size_t e = 0; e < edges.size(); ++e)
        by_ends[{key_of(edges[e].a), key_of(edges[e].b)}].push_back(e);
    for (auto& [ends, list] : by_ends) {
        auto back = by_ends.find({ends.second, ends.first});
        if (back == by_ends.end() || ends.first == ends.second) continue;
        while (!list.empty() && !back->second.empty()) {
            edges[list.back()].parts = edges[back->second.back()].parts = false;
            list.pop_back();
            back->second.pop_back();
        }
    }
    return edges;
}

}  // namespace

std::vector<float> plane_distance_image(const ContourPlane& plane, int nx, int ny, double sx,
                                        double sy, double band) {
    const std::vector<Edge> edges = edges_of(plane);
    std::vector<float> image(std::size_t(nx) * ny);
    tbb::parallel_for(0, ny, [&](int row) {
        const double y = row * sy;
        std::vector<double> crossings, dist(std::size_t(nx), band);
        for (const Edge& e : edges) {
            if ((e.b.y > y) != (e.a.y > y))
                crossings.push_back((e.a.x - e.b.x) * (y - e.b.y) / (e.a.y - e.b.y) + e.b.x);
            if (!e.parts) continue;
            if (std::min(e.a.y, e.b.y) - band > y || std::max(e.a.y, e.b.y) + band < y) continue;
            const int i0 = std::max(0, int(std::floor((std::min(e.a.x, e.b.x) - band) / sx)));
            const int i1 = std::min(nx - 1, int(std::ceil((std::max(e.a.x, e.b.x) + band) / sx)));
            const vec2 ab = e.b - e.a;
            const double len2 = glm::dot(ab, ab);
            for (int i = i0; i <= i1; ++i) {
                const vec2 p(i * sx, y);
                const double t =
                    len2 > 0 ? std::clamp(glm::dot(p - e.a, ab) / len2, 0.0, 1.0) : 0.0;
                dist[std::size_t(i)] =
                    std::min(dist[std::size_t(i)], glm::length(p - (e.a + t * ab)));
            }
        }
        std::sort(crossings.begin(), crossings.end());
        float* out = image.data() + std::size_t(row) * nx;
        std::size_t next = 0;
        bool inside = false;
        for (int i = 0; i < nx; ++i) {
            const double x = i * sx;
            // Even–odd: inside after an odd number of crossings left of the point.
            while (next < crossings.size() && crossings[next] < x) {
                inside = !inside;
                ++next;
            }
            out[i] = float(inside ? dist[std::size_t(i)] : -dist[std::size_t(i)]);
        }
    });
    return image;
}

}  // namespace isoink
