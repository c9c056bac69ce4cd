// Camera::rays: Camera::ray in SIMD lanes (Highway's dynamic dispatch), with no fused
// multiply-adds, so each lane's ray is ray()'s to the bit.
#include "core/camera.h"

#include <algorithm>

#ifndef ISOINK_CAMERA_LANES_STRUCT
#define ISOINK_CAMERA_LANES_STRUCT
namespace isoink {
// What ray() reads of the camera, and 8 points (padded) in, 8 rays out as structure of arrays.
struct CameraLanes {
    bool perspective;
    double width, height, half_h;
    vec3 eye, forward, right, up;
    alignas(64) double x[8], y[8];
    alignas(64) double origin[3][8], dir[3][8];
};
}  // namespace isoink
#endif

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/camera_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace isoink {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void RaysInLanes(CameraLanes& c) {
    using D = hn::ScalableTag<double>;
    using V = hn::Vec<D>;
    const D d;
    const V aspect = hn::Set(d, c.width / c.height), two = hn::Set(d, 2.0), one = hn::Set(d, 1.0);
    const V half_h = hn::Set(d, c.half_h);
    for (std::size_t i = 0; i < 8; i += hn::Lanes(d)) {
        // sx = (2x / w − 1) aspect, sy = 1 − 2y / h.
        const V sx =
            hn::Mul(hn::Sub(hn::Div(hn::Mul(two, hn::LoadU(d, c.x + i)), hn::Set(d, c.width)), one),
                    aspect);
        const V sy =
            hn::Sub(one, hn::Div(hn::Mul(two, hn::LoadU(d, c.y + i)), hn::Set(d, c.height)));
        V w[3];  // half_h (sx right + sy up)
        for (int k = 0; k < 3; ++k)
            w[k] = hn::Mul(half_h, hn::Add(hn::Mul(sx, hn::Set(d, c.right[k])),
                                           hn::Mul(sy, hn::Set(d, c.up[k]))));
        if (c.perspective) {
            V dir[3];
            for (int k = 0; k < 3; ++k) dir[k] = hn::Add(hn::Set(d, c.forward[k]), w[k]);
            // glm::normalize: v · (1 / √((x² + y²) + z²)).
            const V len2 = hn::Add(hn::Add(hn::Mul(dir[0], dir[0]), hn::Mul(dir[1], dir[1])),
                                   hn::Mul(dir[2], dir[2]));
            const V inv = hn::Div(one, hn::Sqrt(len2));
            for (int k = 0; k < 3; ++k) {
                hn::StoreU(hn::Set(d, c.eye[k]), d, c.origin[k] + i);
                hn::StoreU(hn::Mul(dir[k], inv), d, c.dir[k] + i);
            }
        } else {
            for (int k = 0; k < 3; ++k) {
                hn::StoreU(hn::Add(hn::Set(d, c.eye[k]), w[k]), d, c.origin[k] + i);
                hn::StoreU(hn::Set(d, c.forward[k]), d, c.dir[k] + i);
            }
        }
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace isoink
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace isoink {

HWY_EXPORT(RaysInLanes);

void Camera::rays(const double* x, const double* y, int n, Ray* out) const {
    CameraLanes c;
    c.perspective = spec_.projection == Projection::perspective;
    c.width = double(width_);
    c.height = double(height_);
    c.half_h = half_h_;
    c.eye = spec_.eye;
    c.forward = forward_;
    c.right = right_;
    c.up = up_;
    for (int from = 0; from < n; from += 8) {  // 8 points (padded) a call
        const int m = std::min(8, n - from);
        for (int i = 0; i < 8; ++i) {
            c.x[i] = i < m ? x[from + i] : 0.0;
            c.y[i] = i < m ? y[from + i] : 0.0;
        }
        HWY_DYNAMIC_DISPATCH(RaysInLanes)(c);
        for (int i = 0; i < m; ++i)
            out[from + i] = Ray{vec3(c.origin[0][i], c.origin[1][i], c.origin[2][i]),
                                vec3(c.dir[0][i], c.dir[1][i], c.dir[2][i])};
    }
}

}  // namespace isoink
#endif
