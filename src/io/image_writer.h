// Writes a film atomically, the format chosen by extension: .png → 8-bit sRGB RGBA (straight
// alpha; libpng, io/png_writer.h); .exr → float RGBA (premultiplied, linear) + Z + id and
// .tif/.tiff → 16-bit sRGB RGBA (both through OpenImageIO's module).
#pragma once

#include "core/color.h"
#include "render/film.h"

#include <string>
#include <vector>

namespace isoink {

// Straight-alpha sRGB of a premultiplied linear film pixel, each channel in [0, 1]: what a PNG
// holds.
fvec4 display_pixel(const fvec4& p);

// The same pixel as a PNG's 4 bytes, lround(255 · display_pixel(p)) per channel, with the sRGB
// curve read from a table (io/srgb8.h) instead of a pow per channel.
void display_pixel8(const fvec4& p, unsigned char out[4]);
// Every pixel so, rows top to bottom (what a PNG holds).
std::vector<unsigned char> display_rgba8(const Film& film);
// The PNG file write_image writes, as bytes.
std::string encode_png(const Film& film);

// Throws InputError for an unknown extension or a failed write; leaves no partial file.
void write_image(const Film& film, const std::string& path);

}  // namespace isoink
