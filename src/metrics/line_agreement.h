// Lines against a reference search: the one definition of recall and precision that reports,
// animations, the study, tests and benchmarks use. Line vertices are compared by position:
// every search computes a vertex in a cell the same way, so a found vertex matches a reference
// one when their coordinates agree to 1e-6 mm. Recall = matched / distinct reference vertices,
// precision = matched / distinct found vertices; mislabelled = the share of matched vertices
// whose visibility differs.
#pragma once

#include "lines/line_types.h"

#include <cstdint>
#include <vector>

namespace isoink {

struct LineVertex {
    vec3 p{0.0};  // world mm
    bool visible = true;
};

struct LineAgreement {
    std::uint64_t found = 0, reference = 0, matched = 0, mislabelled = 0;
    double recall() const { return reference ? double(matched) / double(reference) : 1.0; }
    double precision() const { return found ? double(matched) / double(found) : 1.0; }
    double mislabelled_share() const {
        return matched ? double(mislabelled) / double(matched) : 0.0;
    }
    void add(const LineAgreement& o);
};

std::vector<LineVertex> polyline_vertices(const std::vector<Polyline>& lines);
// Both endpoints of every segment (visible: segments carry no visibility).
std::vector<LineVertex> segment_vertices(const std::vector<LineSegment>& segments);

LineAgreement compare_lines(const std::vector<LineVertex>& found,
                            const std::vector<LineVertex>& reference);
inline LineAgreement compare_lines(const std::vector<LineSegment>& found,
                                   const std::vector<LineSegment>& reference) {
    return compare_lines(segment_vertices(found), segment_vertices(reference));
}
inline LineAgreement compare_lines(const std::vector<Polyline>& found,
                                   const std::vector<Polyline>& reference) {
    return compare_lines(polyline_vertices(found), polyline_vertices(reference));
}

}  // namespace isoink
