// Side-by-side comparison images: films laid out in a grid, each with a label above it, written
// as one sRGB PNG, JPEG or TIFF (atomically). Labels are DejaVu Sans through cairo (UTF-8).
#pragma once

#include "render/film.h"

#include <string>
#include <vector>

namespace isoink {

// Throws InputError when the films differ in size or the write fails.
void write_montage(const std::vector<const Film*>& films, const std::vector<std::string>& labels,
                   int columns, const std::string& path);

}  // namespace isoink
