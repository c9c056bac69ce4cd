#include "metrics/line_agreement.h"

#include "core/random.h"

#include <cmath>
#include <unordered_map>

namespace isoink {
namespace {

struct VertexKey {
    std::int64_t x, y, z;
    bool operator==(const VertexKey&) const = default;
};
struct VertexHash {
    std::size_t operator()(const VertexKey& k) const {
        return std::size_t(
            hash64(hash64(hash64(std::uint64_t(k.x)) ^ std::uint64_t(k.y)) ^ std::uint64_t(k.z)));
    }
};
VertexKey key_of(const vec3& p) {
    return VertexKey{std::llround(p.x * 1e6), std::llround(p.y * 1e6), std::llround(p.z * 1e6)};
}

}  // namespace

void LineAgreement::add(const LineAgreement& o) {
    found += o.found;
    reference += o.reference;
    matched += o.matched;
    mislabelled += o.mislabelled;
}

std::vector<LineVertex> polyline_vertices(const std::vector<Polyline>& lines) {
    std::vector<LineVertex> out;
    for (const Polyline& l : lines)
        for (std::size_t i = 0; i < l.points.size(); ++i)
            out.push_back(
                LineVertex{l.points[i], i < l.visible.size() ? bool(l.visible[i]) : true});
    return out;
}

std::vector<LineVertex> segment_vertices(const std::vector<LineSegment>& segments) {
    std::vector<LineVertex> out;
    out.reserve(2 * segments.size());
    for (const LineSegment& s : segments) {
        out.push_back(LineVertex{s.a, true});
        out.push_back(LineVertex{s.b, true});
    }
    return out;
}

LineAgreement compare_lines(const std::vector<LineVertex>& found,
                            const std::vector<LineVertex>& reference) {
    std::unordered_map<VertexKey, bool, VertexHash> ref;
    ref.reserve(reference.size());
    for (const LineVertex& v : reference) ref.emplace(key_of(v.p), v.visible);
    LineAgreement a;
    a.reference = ref.size();
    std::unordered_map<VertexKey, bool, VertexHash> seen;
    seen.reserve(found.size());
    for (const LineVertex& v : found) {
        const VertexKey k = key_of(v.p);
        if (!seen.emplace(k, true).second) continue;
        ++a.found;
        const auto it = ref.find(k);
        if (it == ref.end()) continue;
        ++a.matched;
        a.mislabelled += it->second != v.visible;
    }
    return a;
}

}  // namespace isoink
