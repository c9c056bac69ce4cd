#include "render/shading.h"

#include <cmath>

namespace isoink {

vec3 shade(const ShadingParams& params, const vec3& color, vec3 normal, const vec3& view) {
    if (glm::dot(normal, view) < 0.0) normal = -normal;
    auto light = [&](const vec3& l, double intensity) {
        const double ndl = glm::dot(normal, l);
        if (ndl <= 0.0) return vec3(0.0);
        const vec3 h = glm::normalize(l + view);
        const double ndh = std::max(0.0, glm::dot(normal, h));
        return intensity * (params.diffuse * ndl * color +
                            vec3(params.specular * std::pow(ndh, params.shininess)));
    };
    vec3 c = params.ambient * color + light(view, params.headlight);
    for (const DirectionalLight& d : params.lights)
        c += light(glm::normalize(d.toward), d.intensity);
    return c;
}

}  // namespace isoink
