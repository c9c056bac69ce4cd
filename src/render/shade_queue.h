// The shading of many surface points at once, structure of arrays: each point's unit normal,
// view direction, surface colour and — where a texture's mark covers it — the mark's colour and
// coverage, shaded by `shade` (render/shading.h) one point at a time or in SIMD lanes (Highway's
// dynamic dispatch: 2, 4 or 8 points per step). The lanes repeat shade's operations in its order,
// with no fused multiply-adds, so both give the same colours to the bit, on every instruction
// set; a texture's point is glm::mix(shade(surface colour), shade(mark colour), coverage).
#pragma once

#include "render/shading.h"

#include <cstddef>
#include <vector>

namespace isoink {

class ShadeQueue {
public:
    void clear();
    std::size_t size() const { return cover_.size(); }

    // A point to shade; returns its slot. `cover` in (0, 1] mixes in the mark's colour, 0 none.
    std::size_t push(const vec3& normal, const vec3& view, const vec3& color, const vec3& mark,
                     double cover);

    // Shades every point queued: lane by lane with `shade`, or in SIMD lanes.
    void shade_each(const ShadingParams& params);
    void shade_lanes(const ShadingParams& params);

    // The linear RGB of a slot, after a shade_*.
    vec3 color(std::size_t slot) const { return vec3(out_[0][slot], out_[1][slot], out_[2][slot]); }

    // Structure of arrays, padded by shade_lanes to whole vectors (the padding's colours unused).
    struct Arrays {
        const double* normal[3];
        const double* view[3];
        const double* color[3];
        const double* mark[3];
        const double* cover;
        double* out[3];
        std::size_t count;  // a multiple of the widest vector (8)
    };

private:
    std::vector<double> normal_[3], view_[3], color_[3], mark_[3], cover_, out_[3];
};

}  // namespace isoink
