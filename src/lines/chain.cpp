#include "lines/line_types.h"

#include <algorithm>
#include <map>

namespace isoink {
namespace {

struct Key {
    std::uint64_t a, b;
    bool operator<(const Key& o) const { return a != o.a ? a < o.a : b < o.b; }
    bool operator==(const Key& o) const { return a == o.a && b == o.b; }
};

}  // namespace

std::vector<Polyline> chain_segments(const std::vector<LineSegment>& segs,
                                     std::uint64_t* open_ends) {
    std::map<Key, std::vector<std::size_t>> at;  // endpoint → segments touching it
    for (std::size_t i = 0; i < segs.size(); ++i) {
        at[Key{segs[i].key_a[0], segs[i].key_a[1]}].push_back(i);
        at[Key{segs[i].key_b[0], segs[i].key_b[1]}].push_back(i);
    }
    std::vector<bool> used(segs.size(), false);
    std::vector<Polyline> lines;
    std::uint64_t ends = 0;
    auto key_a = [&](std::size_t s) { return Key{segs[s].key_a[0], segs[s].key_a[1]}; };
    auto other = [&](std::size_t s, const Key& k) {
        return key_a(s) == k ? Key{segs[s].key_b[0], segs[s].key_b[1]} : key_a(s);
    };
    // The point of segment s at endpoint k, and its s value.
    auto append = [&](std::size_t s, const Key& k, std::vector<vec3>& pts,
                      std::vector<float>& radial) {
        const bool a = key_a(s) == k;
        pts.push_back(a ? segs[s].a : segs[s].b);
        radial.push_back(a ? segs[s].s_a : segs[s].s_b);
    };
    // Walks from segment s out of endpoint k, appending points, until the line ends or closes.
    auto walk = [&](std::size_t s, Key k, std::vector<vec3>& pts, std::vector<float>& radial,
                    const Key& start) {
        for (std::size_t steps = 0; steps <= segs.size(); ++steps) {
            const auto& list = at[k];
            std::size_t next = segs.size();
            for (std::size_t t : list)
                if (t != s && !used[t]) next = t;
            if (next == segs.size()) return k == start;
            used[next] = true;
            s = next;
            k = other(s, k);
            if (k == start) return true;
            append(s, k, pts, radial);
        }
        return false;
    };
    for (std::size_t i = 0; i < segs.size(); ++i) {
        if (used[i]) continue;
        used[i] = true;
        const Key a = key_a(i), b{segs[i].key_b[0], segs[i].key_b[1]};
        Polyline line;
        std::vector<vec3> pts{segs[i].a, segs[i].b};
        std::vector<float> radial{segs[i].s_a, segs[i].s_b};
        line.closed = walk(i, b, pts, radial, a);
        if (!line.closed) {
            // Open: extend backwards from the first endpoint too.
            std::vector<vec3> back;
            std::vector<float> back_radial;
            walk(i, a, back, back_radial, b);
            std::reverse(back.begin(), back.end());
            std::reverse(back_radial.begin(), back_radial.end());
            back.insert(back.end(), pts.begin(), pts.end());
            back_radial.insert(back_radial.end(), radial.begin(), radial.end());
            pts.swap(back);
            radial.swap(back_radial);
            ends += 2;
        }
        line.points = std::move(pts);
        line.radial = std::move(radial);
        line.visible.assign(line.points.size(), true);
        lines.push_back(std::move(line));
    }
    if (open_ends) *open_ends = ends;
    return lines;
}

}  // namespace isoink
