#include "lines/cell_lines.h"

#include "lines/line_families.h"
#include "lines/line_field.h"
#include "surface/cube_cases.h"
#include "volume/voxel_view.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace isoink {

class CellLines::Impl {
public:
    virtual ~Impl() = default;
    virtual int segments(const ivec3& cell, std::vector<LineSegment>& out,
                         bool with_rejected) const = 0;
    virtual bool crosses(const ivec3& cell) const = 0;
    virtual double f_at(const vec3& p, vec3& g) const = 0;
    virtual double g_value(const vec3& p) const = 0;
    virtual void derivatives(const vec3& p, vec3& gradient, mat3& hessian) const = 0;
};

namespace {

// The field's derivatives at one point, from which g is evaluated.
struct PointFields {
    vec3 gradient{0.0};  // world
    mat3 hessian{0.0};   // world, only when s is wanted
    vec3 smoothed{0.0};  // world gradient of the smoothed field (contour confirmation)
};

template <class T>
class TypedCellLines final : public CellLines::Impl {
public:
    TypedCellLines(const Volume& v, double iso, const LineFunction& fn)
        : volume_(v),
          view_(v),
          iso_(iso),
          fn_(fn),
          family_(line_family(fn.kind)),
          m_(v.grid().index_to_world_linear()),
          g_to_world_(glm::transpose(glm::inverse(m_))),
          origin_(v.grid().origin),
          want_s_(family_.needs_radial || fn.radial),
          confirm_(fn.kind == LineType::contour && fn.field && fn.field->smoothed() &&
                   fn.confirm < 1.0 && fn.camera) {}

    bool crosses(const ivec3& c) const override {
        double v[8];
        view_.cell(c, v);
        int config = 0;
        for (int n = 0; n < 8; ++n)
            if (v[n] >= iso_) config |= 1 << n;
        return config != 0 && config != 255;
    }

    int segments(const ivec3& c, std::vector<LineSegment>& out, bool with_rejected) const override {
        double v[8];
        view_.cell(c, v);
        int config = 0;
        for (int n = 0; n < 8; ++n)
            if (v[n] >= iso_) config |= 1 << n;
        if (config == 0 || config == 255) return 0;
        const CubeEdges& edges = cube_edges();
        const auto& triangles = case_table().triangles[config];
        Vertex vert[12];
        for (const auto& tri : triangles)
            for (int e : tri) {
                Vertex& x = vert[e];
                if (x.done) continue;
                x.done = true;
                const int ca = edges.a[e], cb = edges.b[e];
                const double t = (iso_ - v[ca]) / (v[cb] - v[ca]);
                const ivec3 qa = c + ivec3(corner_pos(ca)), qb = c + ivec3(corner_pos(cb));
                x.p = origin_ + m_ * (vec3(qa) + t * vec3(qb - qa));
                const int bit = ca ^ cb;
                x.key = 3 * volume_.linear_index(qa.x, qa.y, qa.z) + std::uint64_t(bit == 1   ? 0
                                                                                   : bit == 2 ? 1
                                                                                              : 2);
                evaluate(x, qa, qb, t);
            }
        const std::size_t before = out.size();
        for (const auto& tri : triangles) {
            // The zero crossings of g on the triangle's edges (g ≥ 0 counts as positive).
            LineSegment seg;
            int n = 0;
            double coarse = 0.0;  // the larger |n̂_σ·v| of the two ends
            for (int i = 0; i < 3 && n < 2; ++i) {
                const Vertex& x = vert[tri[i]];
                const Vertex& y = vert[tri[(i + 1) % 3]];
                if ((x.g >= 0.0) == (y.g >= 0.0)) continue;
                const double u = x.g / (x.g - y.g);
                (n == 0 ? seg.a : seg.b) = glm::mix(x.p, y.p, u);
                (n == 0 ? seg.s_a : seg.s_b) = float(x.s + u * (y.s - x.s));
                coarse = std::max(coarse, std::abs(x.coarse + u * (y.coarse - x.coarse)));
                std::uint64_t* k = n == 0 ? seg.key_a : seg.key_b;
                k[0] = std::min(x.key, y.key);
                k[1] = std::max(x.key, y.key);
                ++n;
            }
            if (n != 2 || (seg.key_a[0] == seg.key_b[0] && seg.key_a[1] == seg.key_b[1])) continue;
            const double st = strength(vert[tri[0]], vert[tri[1]], vert[tri[2]], seg);
            // A contour piece the smoothed field does not confirm is marked −1 (hysteresis drops
            // it); its strength does not matter then.
            seg.strength = confirm_ && coarse > fn_.confirm ? -1.0f : float(st);
            if (family_.derivative_test && !(st > fn_.epsilon)) {
                if (!with_rejected) continue;
                seg.rejected = true;
            }
            seg.cell = volume_.linear_index(c.x, c.y, c.z);
            out.push_back(seg);
        }
        return int(out.size() - before);
    }

    double f_at(const vec3& p, vec3& g) const override {
        return view_.value_and_gradient(p, g) - iso_;
    }

    // Probes only need a direction to walk: the gradient of the trilinear interpolant (8 samples)
    // serves for f and for n̂ in c; s needs the interpolated central-difference Hessian.
    double g_value(const vec3& p) const override {
        const ivec3 d = view_.dims();
        const vec3 q = glm::clamp(p, vec3(0.0), vec3(d - 1));
        PointFields pf;
        if (fn_.field) {
            fn_.field->at(q, pf.gradient, pf.hessian, nullptr, want_s_);
        } else if (want_s_) {
            pf.gradient = g_to_world_ * view_.gradient(q);
            pf.hessian = to_world(view_.hessian(q));
        } else {
            vec3 g;
            view_.value_and_gradient(q, g);
            pf.gradient = g_to_world_ * g;
        }
        return g_of(origin_ + m_ * q, pf, nullptr);
    }

    void derivatives(const vec3& p, vec3& gradient, mat3& hessian) const override {
        const vec3 q = glm::clamp(p, vec3(0.0), vec3(view_.dims() - 1));
        if (fn_.field) {
            fn_.field->at(q, gradient, hessian);
            return;
        }
        gradient = g_to_world_ * view_.gradient(q);
        hessian = to_world(view_.hessian(q));
    }

private:
    struct Vertex {
        vec3 p{0.0};
        vec3 normal{0.0};  // unit n̂ (0 where the gradient vanishes)
        double g = 0.0, s = 0.0;
        double coarse = 0.0;  // contours with a smoothed field: n̂_σ·v
        std::uint64_t key = 0;
        bool done = false;
    };

    mat3 to_world(const mat3& h_index) const {
        return g_to_world_ * h_index * glm::transpose(g_to_world_);
    }

    // g at a world point from the field's derivatives there; `s_out` receives s when wanted.
    double g_of(const vec3& p, const PointFields& pf, double* s_out) const {
        LinePoint x;
        x.p = p;
        if (family_.needs_normal || want_s_) {
            const double len = glm::length(pf.gradient);
            if (!(len > 0.0)) {
                if (s_out) *s_out = 0.0;
                return 0.0;
            }
            x.n = -pf.gradient / len;
            if (fn_.camera) x.v = fn_.camera->view_vector(p);
            if (want_s_) {
                const vec3 w = x.v - glm::dot(x.n, x.v) * x.n;
                x.s = -glm::dot(w, pf.hessian * w) / len;
            }
        }
        if (s_out) *s_out = x.s;
        return family_.g(x, fn_);
    }

    void evaluate(Vertex& x, const ivec3& qa, const ivec3& qb, double t) const {
        PointFields pf;
        if (fn_.field) {
            // The same index-space point from every cell holding the edge: neighbours agree.
            fn_.field->at(vec3(qa) + t * vec3(qb - qa), pf.gradient, pf.hessian,
                          confirm_ ? &pf.smoothed : nullptr, want_s_);
        } else {
            pf.gradient = g_to_world_ * glm::mix(view_.voxel_gradient(qa.x, qa.y, qa.z),
                                                 view_.voxel_gradient(qb.x, qb.y, qb.z), t);
        }
        if (want_s_ && !fn_.field) {
            const mat3 ha = view_.voxel_hessian(qa.x, qa.y, qa.z),
                       hb = view_.voxel_hessian(qb.x, qb.y, qb.z);
            pf.hessian = to_world(ha + t * (hb - ha));
        }
        const double len = glm::length(pf.gradient);
        x.normal = len > 0.0 ? -pf.gradient / len : vec3(0.0);
        x.g = g_of(x.p, pf, &x.s);
        if (confirm_) {
            const double sl = glm::length(pf.smoothed);
            x.coarse = sl > 0.0 ? -glm::dot(pf.smoothed, fn_.camera->view_vector(x.p)) / sl : 0.0;
        }
    }

    // The piece's strength. g is linear on the triangle, so its gradient in the triangle's plane
    // is exact for the interpolant. Suggestive contours (DeCarlo's test): D_w s, that gradient
    // along the unit projection ŵ of the view vector at the piece's midpoint, negated on back
    // faces, so the test passes where it exceeds ε; pieces on degenerate triangles or where the
    // view is along the normal (w = 0) carry no direction and get −∞. Other families: |∇g|.
    double strength(const Vertex& x0, const Vertex& x1, const Vertex& x2,
                    const LineSegment& seg) const {
        constexpr double none = -std::numeric_limits<double>::infinity();
        const vec3 e1 = x1.p - x0.p, e2 = x2.p - x0.p;
        const double a = glm::dot(e1, e1), b = glm::dot(e1, e2), c = glm::dot(e2, e2);
        const double det = a * c - b * b;
        if (!(det > 1e-12 * a * c)) return family_.derivative_test ? none : 0.0;
        const double d1 = x1.g - x0.g, d2 = x2.g - x0.g;
        const vec3 grad_g = ((c * d1 - b * d2) * e1 + (a * d2 - b * d1) * e2) / det;
        if (!family_.derivative_test) return glm::length(grad_g);
        const vec3 mid = 0.5 * (seg.a + seg.b);
        vec3 n = x0.normal + x1.normal + x2.normal;
        const double nl = glm::length(n);
        if (!(nl > 0.0)) return none;
        n /= nl;
        const vec3 v = fn_.camera->view_vector(mid);
        const double nv = glm::dot(n, v);
        const vec3 w = v - nv * n;
        const double wl = glm::length(w);
        if (!(wl > 1e-9)) return none;
        const double dws = glm::dot(grad_g, w) / wl;
        return nv >= 0.0 ? dws : -dws;
    }

    const Volume& volume_;
    VoxelView<T> view_;
    double iso_;
    LineFunction fn_;
    const LineFamily& family_;
    mat3 m_, g_to_world_;
    vec3 origin_;
    bool want_s_;
    bool confirm_;  // contours checked against the smoothed field's normal
};

}  // namespace

CellLines::CellLines(const Volume& volume, double isovalue, const LineFunction& function)
    : volume_(volume), function_(function) {
    impl_ = dispatch_sample_type(volume.type(), [&](auto tag) -> std::unique_ptr<Impl> {
        using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
        return std::make_unique<TypedCellLines<T>>(volume, isovalue, function);
    });
}
CellLines::~CellLines() = default;
CellLines::CellLines(CellLines&&) noexcept = default;

int CellLines::segments(const ivec3& cell, std::vector<LineSegment>& out,
                        bool with_rejected) const {
    return impl_->segments(cell, out, with_rejected);
}
bool CellLines::crosses(const ivec3& cell) const { return impl_->crosses(cell); }
void CellLines::derivatives(const vec3& p, vec3& gradient, mat3& hessian) const {
    impl_->derivatives(p, gradient, hessian);
}
double CellLines::f_at(const vec3& p, vec3& gradient) const { return impl_->f_at(p, gradient); }

double CellLines::g_at(const vec3& p, vec3& gradient) const {
    constexpr double h = 0.5;
    for (int a = 0; a < 3; ++a) {
        vec3 lo = p, hi = p;
        lo[a] -= h;
        hi[a] += h;
        gradient[a] = (impl_->g_value(hi) - impl_->g_value(lo)) / (2.0 * h);
    }
    return impl_->g_value(p);
}

int cells_sharing(const std::uint64_t k[2], const ivec3& dims, std::uint64_t cell,
                  std::uint64_t out[2]) {
    const std::uint64_t sx = std::uint64_t(dims.x), sxy = sx * std::uint64_t(dims.y);
    // Cells holding lattice edge (node q, axis a): q − δ with δ ∈ {0, 1} on the two other axes.
    ivec3 q[2];
    int axis[2];
    for (int e = 0; e < 2; ++e) {
        const std::uint64_t node = k[e] / 3;
        axis[e] = int(k[e] % 3);
        q[e] = ivec3(int(node % sx), int((node / sx) % std::uint64_t(dims.y)), int(node / sxy));
    }
    int n = 0;
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
                const ivec3 d(dx, dy, dz);
                if (d[axis[0]] != 0) continue;
                const ivec3 c = q[0] - d;
                bool ok = true;
                for (int a = 0; a < 3; ++a) ok = ok && c[a] >= 0 && c[a] <= dims[a] - 2;
                if (!ok) continue;
                // Does cell c also hold the second edge? Its offset from c must be 0 along its
                // axis, 0/1 elsewhere.
                const ivec3 o = q[1] - c;
                for (int a = 0; a < 3; ++a) ok = ok && o[a] >= 0 && o[a] <= (a == axis[1] ? 0 : 1);
                const std::uint64_t id =
                    std::uint64_t(c.x) + sx * std::uint64_t(c.y) + sxy * std::uint64_t(c.z);
                if (ok && id != cell && n < 2) out[n++] = id;
            }
    return n;
}

}  // namespace isoink
