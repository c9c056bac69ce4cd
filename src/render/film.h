// The film: linear float RGBA (premultiplied by alpha) plus depth and surface-id channels.
#pragma once

#include "core/math.h"

#include <vector>

namespace isoink {

class Film {
public:
    // Checks the memory limit before allocating; throws InputError for sizes outside [1, 32768].
    Film(int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }
    fvec4& rgba(int x, int y) { return rgba_[index(x, y)]; }
    const fvec4& rgba(int x, int y) const { return rgba_[index(x, y)]; }
    // Distance (mm, along the ray) to the nearest surface crossing of any sample; 0 where none.
    float& depth(int x, int y) { return depth_[index(x, y)]; }
    float depth(int x, int y) const { return depth_[index(x, y)]; }
    // Index of the surface nearest the eye; −1 where none.
    float& surface_id(int x, int y) { return id_[index(x, y)]; }
    float surface_id(int x, int y) const { return id_[index(x, y)]; }

    const std::vector<fvec4>& rgba_data() const { return rgba_; }
    const std::vector<float>& depth_data() const { return depth_; }
    const std::vector<float>& id_data() const { return id_; }

private:
    std::size_t index(int x, int y) const {
        return std::size_t(y) * std::size_t(width_) + std::size_t(x);
    }
    int width_, height_;
    std::vector<fvec4> rgba_;
    std::vector<float> depth_, id_;
};

// Bytes a film of this size needs: for refusing absurd image sizes before allocation.
std::uint64_t film_bytes(int width, int height);

}  // namespace isoink
