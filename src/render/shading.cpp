#include "render/shading.h"

#include <cmath>

namespace isoink {

long long integer_exponent(double n) {
    return n >= 0.0 && n <= double(1 << 20) && n == std::floor(n) ? (long long)(n) : -1;
}

double specular_power(double x, double n) {
    const long long bits = integer_exponent(n);
    if (bits < 0) return std::pow(x, n);
    double result = 1.0;
    for (long long b = bits; b != 0;) {
        if (b & 1) result *= x;
        if ((b >>= 1) != 0) x *= x;
    }
    return result;
}

vec3 shade(const ShadingParams& params, const vec3& color, vec3 normal, const vec3& view) {
    if (glm::dot(normal, view) < 0.0) normal = -normal;
    auto light = [&](const vec3& l, double intensity) {
        const double ndl = glm::dot(normal, l);
        if (ndl <= 0.0) return vec3(0.0);
        const vec3 h = glm::normalize(l + view);
        const double ndh = std::max(0.0, glm::dot(normal, h));
        return intensity * (params.diffuse * ndl * color +
                            vec3(params.specular * specular_power(ndh, params.shininess)));
    };
    vec3 c = params.ambient * color + light(view, params.headlight);
    for (const DirectionalLight& d : params.lights)
        c += light(glm::normalize(d.toward), d.intensity);
    return c;
}

}  // namespace isoink
