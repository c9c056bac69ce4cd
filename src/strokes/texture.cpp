#include "strokes/texture.h"

#include <cmath>

namespace isoink {

const char* texture_type_name(TextureType t) {
    switch (t) {
        case TextureType::none:
            return "none";
        case TextureType::strokes:
            return "strokes";
        case TextureType::random_strokes:
            return "random_strokes";
        case TextureType::spots:
            return "spots";
        case TextureType::contours:
            return "contours";
    }
    return "?";
}

bool parse_texture_type(const std::string& text, TextureType& out) {
    for (TextureType t : {TextureType::none, TextureType::strokes, TextureType::random_strokes,
                          TextureType::spots, TextureType::contours})
        if (text == texture_type_name(t)) {
            out = t;
            return true;
        }
    return false;
}

SpotGrid::SpotGrid(std::vector<vec3> centres, double sigma_mm)
    : centres_(std::move(centres)), sigma_(sigma_mm), cell_(3.0 * sigma_mm) {
    for (std::size_t i = 0; i < centres_.size(); ++i)
        grid_[key(ivec3(glm::floor(centres_[i] / cell_)))].push_back(std::uint32_t(i));
}

std::int64_t SpotGrid::key(const ivec3& c) const {
    return (std::int64_t(c.x) & 0x1FFFFF) | ((std::int64_t(c.y) & 0x1FFFFF) << 21) |
           ((std::int64_t(c.z) & 0x1FFFFF) << 42);
}

double SpotGrid::coverage(const vec3& p) const {
    const ivec3 c(glm::floor(p / cell_));
    double best = 0.0;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const auto it = grid_.find(key(c + ivec3(dx, dy, dz)));
                if (it == grid_.end()) continue;
                for (std::uint32_t i : it->second) {
                    const double d2 = glm::dot(p - centres_[i], p - centres_[i]);
                    if (d2 < cell_ * cell_)
                        best = std::max(best, std::exp(-0.5 * d2 / (sigma_ * sigma_)));
                }
            }
    return best;
}

double ContourPlanes::coverage(const vec3& p) const {
    for (int a = 0; a < 3; ++a) {
        if (!axis[a]) continue;
        const double s = p[a] / spacing_mm;
        if (std::abs(s - std::round(s)) * spacing_mm <= 0.5 * width_mm) return 1.0;
    }
    return 0.0;
}

double SurfaceTexture::coverage(const vec3& p) const {
    switch (type) {
        case TextureType::none:
            return 0.0;
        case TextureType::strokes:
        case TextureType::random_strokes:
            return bvh && bvh->find(p) >= 0 ? 1.0 : 0.0;
        case TextureType::spots:
            return spots ? spots->coverage(p) : 0.0;
        case TextureType::contours:
            return contours.coverage(p);
    }
    return 0.0;
}

}  // namespace isoink
