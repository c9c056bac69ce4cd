#include "render/shade_queue.h"

#include <cmath>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/shade_queue.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace isoink {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

// glm::dot's order: (x + y) + z.
HWY_INLINE V dot3(const V* a, const V* b) {
    return hn::Add(hn::Add(hn::Mul(a[0], b[0]), hn::Mul(a[1], b[1])), hn::Mul(a[2], b[2]));
}

// specular_power in lanes: the same products for an integer exponent (`bits`), else std::pow
// lane by lane.
HWY_INLINE V power(V x, double n, long long bits) {
    const D d;
    if (bits < 0) {
        alignas(64) double t[8];
        hn::Store(x, d, t);
        for (std::size_t i = 0; i < hn::Lanes(d); ++i) t[i] = std::pow(t[i], n);
        return hn::Load(d, t);
    }
    V result = hn::Set(d, 1.0);
    for (long long b = bits; b != 0;) {
        if (b & 1) result = hn::Mul(result, x);
        if ((b >>= 1) != 0) x = hn::Mul(x, x);
    }
    return result;
}

// shade() for Lanes(d) points at a time: the normal turned toward the viewer, the ambient term,
// then each light's diffuse and highlight terms added where it lights the point (a light that
// does not adds +0, as shade's vec3(0) does), and the mark's colour mixed in where it covers.
void ShadeArrays(const ShadingParams& p, const ShadeQueue::Arrays& a) {
    const D d;
    const std::size_t lanes = hn::Lanes(d);
    const long long bits = integer_exponent(p.shininess);
    std::vector<vec3> toward;
    for (const DirectionalLight& l : p.lights) toward.push_back(glm::normalize(l.toward));
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
    for (std::size_t i = 0; i < a.count; i += lanes) {
        V n[3], v[3], col[3], mark[3], c[3], m[3];
        for (int k = 0; k < 3; ++k) {
            n[k] = hn::LoadU(d, a.normal[k] + i);
            v[k] = hn::LoadU(d, a.view[k] + i);
        }
        const M flip = hn::Lt(dot3(n, v), zero);
        for (int k = 0; k < 3; ++k) n[k] = hn::IfThenElse(flip, hn::Neg(n[k]), n[k]);
        const V cover = hn::LoadU(d, a.cover + i);
        const M covered = hn::Gt(cover, zero);
        const bool marks = !hn::AllFalse(d, covered);
        const V ambient = hn::Set(d, p.ambient);
        for (int k = 0; k < 3; ++k) {
            col[k] = hn::LoadU(d, a.color[k] + i);
            c[k] = hn::Mul(ambient, col[k]);
            mark[k] = marks ? hn::LoadU(d, a.mark[k] + i) : zero;
            m[k] = hn::Mul(ambient, mark[k]);
        }
        auto light = [&](const V* l, double intensity) {
            const V ndl = dot3(n, l);
            const M on = hn::Not(hn::Le(ndl, zero));
            V h[3];
            for (int k = 0; k < 3; ++k) h[k] = hn::Add(l[k], v[k]);
            const V inv = hn::Div(one, hn::Sqrt(dot3(h, h)));  // glm::normalize
            for (int k = 0; k < 3; ++k) h[k] = hn::Mul(h[k], inv);
            V ndh = dot3(n, h);
            ndh = hn::IfThenElse(hn::Lt(zero, ndh), ndh, zero);  // std::max(0.0, ndh)
            const V sp = hn::Mul(hn::Set(d, p.specular), power(ndh, p.shininess, bits));
            const V dn = hn::Mul(hn::Set(d, p.diffuse), ndl);
            const V strength = hn::Set(d, intensity);
            for (int k = 0; k < 3; ++k) {
                c[k] = hn::Add(c[k], hn::IfThenElseZero(
                                         on, hn::Mul(strength, hn::Add(hn::Mul(dn, col[k]), sp))));
                m[k] = hn::Add(m[k], hn::IfThenElseZero(
                                         on, hn::Mul(strength, hn::Add(hn::Mul(dn, mark[k]), sp))));
            }
        };
        light(v, p.headlight);
        for (std::size_t j = 0; j < toward.size(); ++j) {
            const V l[3] = {hn::Set(d, toward[j].x), hn::Set(d, toward[j].y),
                            hn::Set(d, toward[j].z)};
            light(l, p.lights[j].intensity);
        }
        if (marks) {
            // glm::mix(c, m, cover) = c (1 − cover) + m cover.
            const V rest = hn::Sub(one, cover);
            for (int k = 0; k < 3; ++k)
                c[k] = hn::IfThenElse(covered, hn::Add(hn::Mul(c[k], rest), hn::Mul(m[k], cover)),
                                      c[k]);
        }
        for (int k = 0; k < 3; ++k) hn::StoreU(c[k], d, a.out[k] + i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace isoink
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace isoink {

HWY_EXPORT(ShadeArrays);

void ShadeQueue::clear() {
    for (int k = 0; k < 3; ++k) {
        normal_[k].clear();
        view_[k].clear();
        color_[k].clear();
        mark_[k].clear();
        out_[k].clear();
    }
    cover_.clear();
}

std::size_t ShadeQueue::push(const vec3& normal, const vec3& view, const vec3& color,
                             const vec3& mark, double cover) {
    for (int k = 0; k < 3; ++k) {
        normal_[k].push_back(normal[k]);
        view_[k].push_back(view[k]);
        color_[k].push_back(color[k]);
        mark_[k].push_back(mark[k]);
    }
    cover_.push_back(cover);
    return cover_.size() - 1;
}

void ShadeQueue::shade_each(const ShadingParams& params) {
    const std::size_t n = size();
    for (int k = 0; k < 3; ++k) out_[k].resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const vec3 normal(normal_[0][i], normal_[1][i], normal_[2][i]);
        const vec3 view(view_[0][i], view_[1][i], view_[2][i]);
        vec3 c = shade(params, vec3(color_[0][i], color_[1][i], color_[2][i]), normal, view);
        if (cover_[i] > 0.0)
            c = glm::mix(c,
                         shade(params, vec3(mark_[0][i], mark_[1][i], mark_[2][i]), normal, view),
                         cover_[i]);
        for (int k = 0; k < 3; ++k) out_[k][i] = c[k];
    }
}

void ShadeQueue::shade_lanes(const ShadingParams& params) {
    const std::size_t n = size();
    if (n == 0) return;
    // Whole vectors of the widest instruction set; the padding's points face the viewer.
    const std::size_t padded = (n + 7) / 8 * 8;
    for (int k = 0; k < 3; ++k) {
        normal_[k].resize(padded, k == 2 ? 1.0 : 0.0);
        view_[k].resize(padded, k == 2 ? 1.0 : 0.0);
        color_[k].resize(padded, 0.0);
        mark_[k].resize(padded, 0.0);
        out_[k].resize(padded);
    }
    cover_.resize(padded, 0.0);
    Arrays a{};
    for (int k = 0; k < 3; ++k) {
        a.normal[k] = normal_[k].data();
        a.view[k] = view_[k].data();
        a.color[k] = color_[k].data();
        a.mark[k] = mark_[k].data();
        a.out[k] = out_[k].data();
    }
    a.cover = cover_.data();
    a.count = padded;
    HWY_DYNAMIC_DISPATCH(ShadeArrays)(params, a);
    for (int k = 0; k < 3; ++k) {
        normal_[k].resize(n);
        view_[k].resize(n);
        color_[k].resize(n);
        mark_[k].resize(n);
        out_[k].resize(n);
    }
    cover_.resize(n);
}

}  // namespace isoink
#endif
