// 8-bit RGBA PNG files through libpng, without the image module: a still's PNG is the most common
// output, and OpenImageIO's 260 libraries took longer to load than the file takes to encode. The
// file states sRGB (with the gAMA and cHRM chunks that stand for it) and "Software: isoink".
#pragma once

#include <string>

namespace isoink {

// Straight-alpha sRGB samples, rows top to bottom, 4 bytes a pixel. Throws InputError naming the
// file when it cannot be created or written (the caller writes to a temporary and renames).
void write_png_rgba8(const std::string& path, int width, int height, const unsigned char* rgba);
// The same file's bytes, in memory (the viewer's frames). Throws InputError with libpng's message.
std::string encode_png_rgba8(int width, int height, const unsigned char* rgba);

}  // namespace isoink
