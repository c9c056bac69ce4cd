// Curvature against closed form on the sphere, torus and ellipsoid phantoms, for each kernel and
// two resolutions: mean and max error of k1 and k2 (relative to |k1| at the point), and of the
// angle of e1, with the time per probe. Prints a Markdown table.
#include "surface/analytic_shapes.h"
#include "surface/curvature.h"
#include "volume/kernels.h"
#include "volume/phantoms.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

using namespace isoink;

int main() {
    struct Shape {
        const char* name;
        PhantomParams params;
        std::vector<SurfaceTruth> truth;
    };
    std::vector<Shape> shapes = {
        {"sphere", {{"extent_mm", 64}, {"radius_mm", 24}}, sphere_truth(24, 2000)},
        {"torus", {{"extent_mm", 64}, {"major_mm", 18}, {"minor_mm", 7}}, torus_truth(18, 7, 2000)},
        {"ellipsoid",
         {{"extent_mm", 64}, {"a_mm", 26}, {"b_mm", 18}, {"c_mm", 12}},
         ellipsoid_truth(vec3(26, 18, 12), 2000)},
    };
    std::printf(
        "| shape | n | kernel | k1 mean | k1 max | k2 mean | k2 max | e1 mean (°) | e1 max (°) | "
        "ns / probe |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (Shape& s : shapes)
        for (int n : {64, 128}) {
            PhantomParams p = s.params;
            p["size"] = n;
            const Volume v = make_phantom(s.name, p);
            for (int kk = 0; kk < 4; ++kk) {
                const Kernel k = kk == 0   ? Kernel::trilinear
                                 : kk == 1 ? Kernel::catmull_rom
                                           : Kernel::bspline3;
                const bool pre = kk == 3;
                const FieldProbe probe(v, k, pre);
                double m1 = 0, x1 = 0, m2 = 0, x2 = 0, ma = 0, xa = 0;
                int na = 0;
                const auto t0 = std::chrono::steady_clock::now();
                for (const SurfaceTruth& t : s.truth) {
                    const Derivatives d = probe.at_world(t.p);
                    const Curvature c = curvature_from_derivatives(d.gradient, d.hessian, 1e-9);
                    const double scale = std::abs(t.k1);
                    const double e1 = std::abs(c.k1 - t.k1) / scale,
                                 e2 = std::abs(c.k2 - t.k2) / scale;
                    m1 += e1;
                    x1 = std::max(x1, e1);
                    m2 += e2;
                    x2 = std::max(x2, e2);
                    // Directions only where the truth has a well-separated pair.
                    if (glm::length(t.e1) > 0 &&
                        std::abs(std::abs(t.k1) - std::abs(t.k2)) > 0.2 * scale) {
                        const double ang =
                            glm::degrees(std::acos(std::min(1.0, std::abs(glm::dot(c.e1, t.e1)))));
                        ma += ang;
                        xa = std::max(xa, ang);
                        ++na;
                    }
                }
                const double ns =
                    1e9 *
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                    s.truth.size();
                const double N = s.truth.size();
                std::printf("| %s | %d | %s%s | %.2e | %.2e | %.2e | %.2e | %s | %s | %.0f |\n",
                            s.name, n, kernel_name(k), pre ? " prefiltered" : "", m1 / N, x1,
                            m2 / N, x2, na ? std::to_string(ma / na).substr(0, 5).c_str() : "—",
                            na ? std::to_string(xa).substr(0, 5).c_str() : "—", ns);
            }
        }
    return 0;
}
