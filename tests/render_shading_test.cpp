// The highlight's power and the shade queue: binary powering against std::pow, and the SIMD
// lanes against shade() one point at a time, to the bit, on every instruction set.
#include "core/simd.h"
#include "render/shade_queue.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

namespace isoink {
namespace {

// Uniform doubles in [lo, hi) from a seeded generator.
struct Rng {
    explicit Rng(unsigned seed) : gen(seed) {}
    double uniform(double lo, double hi) {
        return std::uniform_real_distribution<double>(lo, hi)(gen);
    }
    std::mt19937_64 gen;
};

// Integer exponents by binary powering: within n·2⁻⁵³ of x^n relatively (each product rounds
// once, and a squaring doubles the error it is given), and exact where every product is.
TEST(Shading, SpecularPowerIsWithinItsBoundOfStdPow) {
    Rng rng(11);
    for (const double n : {1.0, 2.0, 3.0, 7.0, 40.0, 41.0, 128.0, 999.0, 10000.0})
        for (int i = 0; i < 2000; ++i) {
            const double x = rng.uniform(0.0, 1.0);
            const double want = std::pow(x, n), got = specular_power(x, n);
            if (want < 1e-300) {
                EXPECT_LE(got, 1e-290) << "x " << x << " n " << n;
                continue;
            }
            EXPECT_LE(std::abs(got - want), 2.0 * n * 0x1p-53 * want) << "x " << x << " n " << n;
        }
    EXPECT_EQ(specular_power(0.3, 0.0), 1.0);
    EXPECT_EQ(specular_power(0.0, 0.0), 1.0);  // as std::pow
    EXPECT_EQ(specular_power(0.0, 40.0), 0.0);
    EXPECT_EQ(specular_power(1.0, 10000.0), 1.0);
    EXPECT_EQ(specular_power(0.5, 10.0), std::ldexp(1.0, -10));  // powers of two are exact
    // Not an integer: std::pow itself.
    EXPECT_EQ(specular_power(0.7, 40.5), std::pow(0.7, 40.5));
    EXPECT_EQ(integer_exponent(40.5), -1);
    EXPECT_EQ(integer_exponent(40.0), 40);
    EXPECT_EQ(integer_exponent(std::nan("")), -1);
}

vec3 random_unit(Rng& rng) {
    for (;;) {
        const vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        const double l = glm::length(v);
        if (l > 0.1 && l <= 1.0) return v / l;
    }
}

// Points facing toward and away from the viewer, lit and unlit by each light, covered by a mark
// and not, in queues of every length up to two vectors and more (partial vectors): shade_lanes
// gives shade_each's colours to the bit with the headlight alone and with two directional
// lights, at an integer highlight exponent and at one std::pow must take.
TEST(Shading, QueueLanesGiveShadeBitsOnEveryInstructionSet) {
    Rng rng(5);
    std::vector<ShadingParams> params(3);
    params[1].lights = {DirectionalLight{vec3(0.3, -1.0, 0.8), 0.6},
                        DirectionalLight{vec3(-1.0, 0.2, -0.1), 0.3}};
    params[1].shininess = 17.0;
    params[2] = params[1];
    params[2].shininess = 12.75;
    params[2].ambient = 0.1;
    for (const std::string& isa : simd_targets_available()) {
        limit_simd(isa);
        for (std::size_t p = 0; p < params.size(); ++p)
            for (const int count : {1, 3, 7, 8, 9, 17, 64}) {
                SCOPED_TRACE(isa + ", params " + std::to_string(p) + ", " + std::to_string(count) +
                             " points");
                ShadeQueue each, lanes;
                for (int i = 0; i < count; ++i) {
                    const vec3 n = random_unit(rng), view = random_unit(rng);
                    const vec3 color(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1));
                    const vec3 mark(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1));
                    const double cover = i % 3 == 0 ? 0.0 : i % 3 == 1 ? 1.0 : rng.uniform(0, 1);
                    each.push(n, view, color, mark, cover);
                    lanes.push(n, view, color, mark, cover);
                }
                each.shade_each(params[p]);
                lanes.shade_lanes(params[p]);
                ASSERT_EQ(lanes.size(), std::size_t(count));
                for (int i = 0; i < count; ++i) {
                    const vec3 a = each.color(std::size_t(i)), b = lanes.color(std::size_t(i));
                    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0)
                        << "point " << i << ": " << a.x << " " << a.y << " " << a.z << " against "
                        << b.x << " " << b.y << " " << b.z;
                    EXPECT_TRUE(std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z));
                }
            }
    }
    limit_simd("best");
}

}  // namespace
}  // namespace isoink
