// The plots of a gauge study's score (cairo; .png or .svg, atomic): the mean angular error per
// texture with its bootstrap 95 % interval, the mean after the bas-relief correction and the
// chance level marked; and every setting's error against its probe's curvedness √((k1²+k2²)/2),
// one colour per texture, with each texture's binned means joined.
#pragma once

#include <string>
#include <vector>

namespace isoink {

struct GaugePlotData {
    struct Texture {
        std::string name;
        double mean_deg, lo_deg, hi_deg, affine_deg, chance_deg;
    };
    struct Point {
        int texture;  // index into textures
        double curvedness, error_deg;
    };
    std::vector<Texture> textures;
    std::vector<Point> points;
};

// Throws InputError for another format or a failed write.
void write_gauge_error_by_texture(const GaugePlotData& data, const std::string& path);
void write_gauge_error_vs_curvature(const GaugePlotData& data, const std::string& path);

}  // namespace isoink
