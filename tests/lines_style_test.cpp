// Style rules, known answers: which stroke a piece of line gets from the visible/hidden strokes
// and the rules (each matching rule overrides the keys it sets, so the last one wins a key),
// every `when` condition alone, and omission.
#include "lines/line_families.h"
#include "lines/style.h"

#include <gtest/gtest.h>

namespace isoink {
namespace {

// A contour of surface 1 along x from 0 to 3 mm: visible, visible, hidden, hidden; s < 0 on the
// last two points.
Polyline line_of(LineType type, int surface = 1, int plane = -1) {
    Polyline l;
    l.points = {vec3(0, 0, 0), vec3(1, 0, 0), vec3(2, 0, 0), vec3(3, 0, 0)};
    l.visible = {true, true, false, false};
    l.radial = {0.5f, 0.1f, -0.2f, -0.3f};
    l.type = type;
    l.surface = surface;
    l.plane = plane;
    return l;
}

StylePiece piece(const Polyline& l, std::size_t i, double length_px = 100.0) {
    return StylePiece{&l, i, i + 1, length_px};
}

LineStyle two_strokes() {
    LineStyle s;
    s.visible = LineStroke{false, 2.0, vec3(0.0), {}};
    s.hidden = LineStroke{false, 1.0, vec3(0.5), {4.0, 2.0}};
    return s;
}

TEST(LineStyle, VisibleAndHiddenStrokesFollowThePiecesVisibility) {
    const Polyline l = line_of(LineType::contour);
    const LineStyle s = two_strokes();
    EXPECT_EQ(stroke_for(piece(l, 0), s), s.visible);
    // Ends that disagree count as visible: the line is not cut short at the change.
    EXPECT_EQ(stroke_for(piece(l, 1), s), s.visible);
    EXPECT_EQ(stroke_for(piece(l, 2), s), s.hidden);
    EXPECT_TRUE(s.uses_visibility());
    LineStyle same;
    same.hidden = same.visible;
    EXPECT_FALSE(same.uses_visibility());
}

TEST(LineStyle, EachMatchingRuleOverridesTheKeysItSetsInOrder) {
    const Polyline l = line_of(LineType::contour);
    LineStyle s = two_strokes();
    StyleRule wide;
    wide.width_px = 5.0;
    StyleRule red_contours;
    red_contours.type = LineType::contour;
    red_contours.color = vec3(1, 0, 0);
    red_contours.width_px = 3.0;
    StyleRule suggestive_only;  // does not match a contour: changes nothing
    suggestive_only.type = LineType::suggestive;
    suggestive_only.width_px = 9.0;
    s.rules = {wide, red_contours, suggestive_only};
    const LineStroke k = stroke_for(piece(l, 0), s);
    EXPECT_EQ(k.width_px, 3.0);  // the later matching rule wins the key
    EXPECT_EQ(k.color, vec3(1, 0, 0));
    EXPECT_TRUE(k.dash_px.empty());  // no rule set it: the visible stroke's
    s.rules = {red_contours, wide};
    EXPECT_EQ(stroke_for(piece(l, 0), s).width_px, 5.0);
    EXPECT_EQ(stroke_for(piece(l, 0), s).color, vec3(1, 0, 0));
}

TEST(LineStyle, EveryConditionAloneSelectsItsPieces) {
    const Polyline contour = line_of(LineType::contour, 1);
    const Polyline plane = line_of(LineType::plane, 0, 2);
    LineStyle s = two_strokes();
    s.planes = {{vec3(1, 0, 0), 1.2}, {vec3(0, 1, 0), 0.0}, {vec3(0, 0, 1), 5.0}};
    auto match = [&](const StyleRule& r, const Polyline& l, std::size_t i, double len = 100.0) {
        return rule_matches(r, piece(l, i, len), s);
    };
    StyleRule r;
    EXPECT_TRUE(match(r, contour, 0));  // no condition: everything
    r = {};
    r.type = LineType::plane;
    EXPECT_FALSE(match(r, contour, 0));
    EXPECT_TRUE(match(r, plane, 0));
    r = {};
    r.surface = 1;
    EXPECT_TRUE(match(r, contour, 0));
    EXPECT_FALSE(match(r, plane, 0));
    r = {};
    r.visible = false;
    EXPECT_FALSE(match(r, contour, 1));
    EXPECT_TRUE(match(r, contour, 2));
    r = {};
    r.interior = true;  // s < 0 at both ends, and only contours
    EXPECT_FALSE(match(r, contour, 1));
    EXPECT_TRUE(match(r, contour, 2));
    EXPECT_FALSE(match(r, plane, 2));
    r.interior = false;
    EXPECT_TRUE(match(r, contour, 1));
    r = {};
    r.plane = 2;
    EXPECT_TRUE(match(r, plane, 0));
    EXPECT_FALSE(match(r, contour, 0));
    r.plane = 1;
    EXPECT_FALSE(match(r, plane, 0));
    r = {};
    r.side_plane = 0;  // x ≥ 1.2 at the piece's midpoint
    r.side_positive = true;
    EXPECT_FALSE(match(r, contour, 0));  // midpoint x = 0.5
    EXPECT_TRUE(match(r, contour, 1));   // x = 1.5
    r.side_positive = false;
    EXPECT_TRUE(match(r, contour, 0));
    r.side_plane = 7;  // no such plane: matches nothing
    EXPECT_FALSE(match(r, contour, 0));
    r = {};
    r.shorter_than_px = 50.0;
    EXPECT_TRUE(match(r, contour, 0, 49.9));
    EXPECT_FALSE(match(r, contour, 0, 50.0));
}

TEST(LineStyle, AnOmitRuleDropsAndALaterRuleCanRestore) {
    const Polyline l = line_of(LineType::suggestive);
    LineStyle s = two_strokes();
    StyleRule drop;
    drop.type = LineType::suggestive;
    drop.omit = true;
    s.rules = {drop};
    EXPECT_TRUE(stroke_for(piece(l, 0), s).omit);
    StyleRule keep_long;
    keep_long.omit = false;
    keep_long.shorter_than_px = 1e9;
    s.rules = {drop, keep_long};
    EXPECT_FALSE(stroke_for(piece(l, 0), s).omit);
    // The hidden stroke omits by default.
    EXPECT_TRUE(LineStyle{}.hidden.omit);
    EXPECT_FALSE(LineStyle{}.visible.omit);
}

TEST(LineFamilies, TheTableNamesEachFamilyOnce) {
    EXPECT_EQ(line_family_names(), "\"contour\", \"suggestive\", \"plane\" or \"terminator\"");
    for (const LineFamily& f : line_families()) {
        ASSERT_EQ(find_line_family(f.name), &f);
        EXPECT_STREQ(line_type_name(f.type), f.name);
    }
    EXPECT_EQ(find_line_family("ridge"), nullptr);
    EXPECT_TRUE(line_family(LineType::suggestive).needs_radial);
    EXPECT_FALSE(line_family(LineType::plane).seedable);
    // g from the fields: contours n̂·v, suggestive s, planes the signed distance.
    LinePoint x;
    x.p = vec3(3, 0, 0);
    x.n = vec3(0, 0, 1);
    x.v = vec3(0.6, 0, 0.8);
    x.s = -0.25;
    LineFunction fn;
    fn.normal = vec3(1, 0, 0);
    fn.offset_mm = 1.0;
    EXPECT_DOUBLE_EQ(line_family(LineType::contour).g(x, fn), 0.8);
    EXPECT_DOUBLE_EQ(line_family(LineType::suggestive).g(x, fn), -0.25);
    EXPECT_DOUBLE_EQ(line_family(LineType::plane).g(x, fn), 2.0);
}

}  // namespace
}  // namespace isoink
