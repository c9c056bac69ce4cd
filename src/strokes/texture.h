// Surface textures as the renderer sees them: at a crossing, how much of the point is covered
// (0…1) and in what colour. Strokes and random strokes answer through the slab BVH, spots
// through a hash grid of Gaussian centres, contour lines analytically from evenly spaced planes
// (no mesh, no BVH). The renderer never knows which.
#pragma once

#include "core/math.h"
#include "strokes/slab_bvh.h"
#include "surface/curvature.h"

#include <memory>
#include <unordered_map>
#include <vector>

namespace isoink {

enum class TextureType { none, strokes, random_strokes, spots, contours };
const char* texture_type_name(TextureType t);
bool parse_texture_type(const std::string& text, TextureType& out);

// Gaussian spots: opacity exp(−d²/2σ²) around each centre, cut off at 3σ.
class SpotGrid {
public:
    SpotGrid(std::vector<vec3> centres, double sigma_mm);
    double coverage(const vec3& p) const;
    std::size_t size() const { return centres_.size(); }

private:
    std::int64_t key(const ivec3& c) const;
    std::vector<vec3> centres_;
    double sigma_, cell_;
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid_;
};

struct ContourPlanes {
    bool axis[3] = {true, true, true};  // planes normal to x, y, z
    double spacing_mm = 5.0;
    double width_mm = 0.6;
    double coverage(const vec3& p) const;
};

struct SurfaceTexture {
    TextureType type = TextureType::none;
    vec3 color{0.1};
    std::unique_ptr<Slabs> slabs;  // strokes, random strokes
    std::unique_ptr<SlabBvh> bvh;
    std::unique_ptr<SpotGrid> spots;   // spots
    ContourPlanes contours;            // contours
    std::vector<vec3> centres;         // strokes: the stroke centres, world mm
    std::vector<Curvature> curvature;  // strokes: the curvature measured at each centre

    // Coverage in [0, 1] at a surface point, world mm.
    double coverage(const vec3& p) const;
};

}  // namespace isoink
