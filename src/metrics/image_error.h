// Image error against a reference film, in linear RGB (alpha is not compared): the root mean
// square over every channel of every pixel, and the largest absolute channel difference.
#pragma once

#include "render/film.h"

namespace isoink {

struct ImageError {
    double rmse = 0.0;
    double max = 0.0;
    std::size_t pixels_over = 0;  // pixels whose largest channel difference exceeds `threshold`
};

// Throws InputError when the sizes differ. `threshold` only feeds pixels_over.
ImageError image_error(const Film& image, const Film& reference, double threshold = 0.0);

}  // namespace isoink
