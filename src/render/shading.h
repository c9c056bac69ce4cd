// Blinn–Phong shading with a headlight and optional directional lights, two-sided: the normal is
// turned toward the viewer, so transparent surfaces look the same from either side.
#pragma once

#include "core/math.h"

#include <vector>

namespace isoink {

struct DirectionalLight {
    vec3 toward{0.0, -1.0, 1.0};  // world direction from the surface toward the light
    double intensity = 0.5;
};

struct ShadingParams {
    double ambient = 0.25;
    double diffuse = 0.7;
    double specular = 0.25;
    double shininess = 40.0;
    double headlight = 1.0;  // intensity of the light at the eye
    std::vector<DirectionalLight> lights;
};

// x^n for the highlight, x in [0, 1]: an integer exponent (the scene's usual 40) by binary
// powering — the squarings of x times the ones n's bits pick, in ascending order, a fixed
// sequence of products that SIMD lanes repeat to the bit (render/packet_shading.h) and that is
// within n·2⁻⁵³ of x^n relatively —, any other by std::pow.
double specular_power(double x, double n);

// The exponent's bits when binary powering applies (an integer in [0, 2^20]), else -1.
long long integer_exponent(double n);

// Colour of a surface point: `normal` unit, `view` unit from the point toward the eye.
// Linear RGB; never NaN for unit inputs.
vec3 shade(const ShadingParams& params, const vec3& color, vec3 normal, const vec3& view);

}  // namespace isoink
