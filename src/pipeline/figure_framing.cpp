#include "pipeline/figure_framing.h"

#include <algorithm>
#include <cmath>

namespace isoink {
namespace {

using Rect = AnnotationLayout::Rect;

bool overlaps(const Rect& a, const Rect& b) {
    const double eps = 1e-9;
    return a.x + eps < b.x + b.w && b.x + eps < a.x + a.w && a.y + eps < b.y + b.h &&
           b.y + eps < a.y + a.h;
}

// The rectangles inside the free area that meet no annotation box, their edges taken from the
// free area's and the boxes'.
std::vector<Rect> free_rects(const AnnotationBoxes& boxes) {
    const Rect& f = boxes.free;
    std::vector<Rect> obstacles;
    for (const auto& b : {boxes.legend, boxes.orientation, boxes.scale_bar})
        if (b) obstacles.push_back(*b);
    std::vector<double> xs{f.x, f.x + f.w}, ys{f.y, f.y + f.h};
    for (const Rect& o : obstacles) {
        for (double x : {o.x, o.x + o.w})
            if (x > f.x && x < f.x + f.w) xs.push_back(x);
        for (double y : {o.y, o.y + o.h})
            if (y > f.y && y < f.y + f.h) ys.push_back(y);
    }
    std::vector<Rect> out;
    for (double x0 : xs)
        for (double x1 : xs)
            for (double y0 : ys)
                for (double y1 : ys) {
                    if (!(x1 > x0 && y1 > y0)) continue;
                    const Rect r{x0, y0, x1 - x0, y1 - y0};
                    if (std::none_of(obstacles.begin(), obstacles.end(),
                                     [&](const Rect& o) { return overlaps(r, o); }))
                        out.push_back(r);
                }
    return out;
}

}  // namespace

Rect largest_free_rect(const AnnotationBoxes& boxes, double w, double h) {
    Rect best = boxes.free;
    double best_scale = -1.0, best_area = -1.0;
    for (const Rect& r : free_rects(boxes)) {
        const double scale = std::min(r.w / std::max(w, 1e-12), r.h / std::max(h, 1e-12));
        const double area = r.w * r.h;
        if (scale > best_scale + 1e-12 || (scale > best_scale - 1e-12 && area > best_area)) {
            best = r;
            best_scale = scale;
            best_area = area;
        }
    }
    return best;
}

namespace {

vec2 content_centre(const AnnotationBoxes& boxes, double w, double h) {
    // Of the places where the w × h content fits beside the annotations, the one nearest the
    // free area's centre, so a content that the width limits is not pushed against the top.
    const Rect& f = boxes.free;
    const vec2 middle(f.x + 0.5 * f.w, f.y + 0.5 * f.h);
    vec2 best = middle;
    double best_d = 1e300;
    for (const Rect& r : free_rects(boxes)) {
        if (r.w < w - 1e-6 || r.h < h - 1e-6) continue;
        const vec2 c = glm::clamp(middle, vec2(r.x + 0.5 * w, r.y + 0.5 * h),
                                  vec2(r.x + r.w - 0.5 * w, r.y + r.h - 0.5 * h));
        const double d = glm::length(c - middle);
        if (d < best_d) {
            best_d = d;
            best = c;
        }
    }
    return best;
}

// The extent grown by `margin` of its size on every side.
void grow(vec2& lo, vec2& hi, double margin) {
    const vec2 size = glm::max(hi - lo, vec2(1e-3));
    lo -= margin * size;
    hi += margin * size;
}

}  // namespace

double content_scale(vec2 lo, vec2 hi, const AnnotationBoxes& boxes, double margin) {
    if (!(hi.x >= lo.x && hi.y >= lo.y)) return 0.0;
    grow(lo, hi, margin);
    const vec2 extent = hi - lo;
    const Rect r = largest_free_rect(boxes, extent.x, extent.y);
    return std::min(r.w / extent.x, r.h / extent.y);
}

CameraSpec frame_content(const CameraSpec& oriented, vec2 lo, vec2 hi, const AnnotationBoxes& boxes,
                         int width, int height, double ppm, double margin) {
    if (!(hi.x >= lo.x && hi.y >= lo.y) || !(ppm > 0.0)) return oriented;
    const Camera cam(oriented, width, height);
    const vec3 right = cam.right(), up = glm::normalize(glm::cross(right, cam.forward()));
    grow(lo, hi, margin);
    const vec2 extent = hi - lo;
    const vec2 centre = 0.5 * (lo + hi);
    const vec2 at = content_centre(boxes, extent.x * ppm, extent.y * ppm);
    // The content's centre there: pixel x = W/2 + u·ppm, y = H/2 − v·ppm.
    const double u = centre.x - (at.x - 0.5 * width) / ppm;
    const double v = centre.y + (at.y - 0.5 * height) / ppm;
    CameraSpec out = oriented;
    const vec3 shift = u * right + v * up;
    out.target = oriented.target + shift;
    out.eye = oriented.eye + shift;
    out.height_mm = height / ppm;
    return out;
}

}  // namespace isoink
