// Chaining: segments that share a cell-edge key joined into polylines (chain_segments,
// line_types.h).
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
    struct Points {
        std::vector<vec3> p;
        std::vector<float> radial, strength;
        void push(const LineSegment& s, bool a) {
            p.push_back(a ? s.a : s.b);
            radial.push_back(a ? s.s_a : s.s_b);
            strength.push_back(s.strength);
        }
        void reverse() {
            std::reverse(p.begin(), p.end());
            std::reverse(radial.begin(), radial.end());
            std::reverse(strength.begin(), strength.end());
        }
        void append(const Points& o) {
            p.insert(p.end(), o.p.begin(), o.p.end());
            radial.insert(radial.end(), o.radial.begin(), o.radial.end());
            strength.insert(strength.end(), o.strength.begin(), o.strength.end());
        }
    };
    // Walks from segment s out of endpoint k, appending points, until the line ends or closes.
    auto walk = [&](std::size_t s, Key k, Points& pts, const Key& start) {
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
            pts.push(segs[s], key_a(s) == k);
        }
        return false;
    };
    for (std::size_t i = 0; i < segs.size(); ++i) {
        if (used[i]) continue;
        used[i] = true;
        const Key a = key_a(i), b{segs[i].key_b[0], segs[i].key_b[1]};
        Polyline line;
        Points pts;
        pts.push(segs[i], true);
        pts.push(segs[i], false);
        line.closed = walk(i, b, pts, a);
        if (!line.closed) {
            // Open: extend backwards from the first endpoint too.
            Points back;
            walk(i, a, back, b);
            back.reverse();
            back.append(pts);
            pts = std::move(back);
            ends += 2;
        }
        line.points = std::move(pts.p);
        line.radial = std::move(pts.radial);
        line.strength = std::move(pts.strength);
        line.visible.assign(line.points.size(), true);
        lines.push_back(std::move(line));
    }
    if (open_ends) *open_ends = ends;
    return lines;
}

}  // namespace isoink
