#include "io/png_writer.h"

#include "core/error.h"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

namespace isoink {
namespace {

// libpng reports errors by longjmp; this C-style part keeps no object with a destructor alive
// across it, and returns libpng's message instead of throwing.
bool encode(std::string* out, int width, int height, png_bytep const* rows, char* message,
            std::size_t size) {
    png_structp png = png_create_write_struct(
        PNG_LIBPNG_VER_STRING, message,
        [](png_structp p, png_const_charp text) {
            char* m = static_cast<char*>(png_get_error_ptr(p));
            std::snprintf(m, 256, "%s", text);
            png_longjmp(p, 1);
        },
        nullptr);
    if (!png) return std::snprintf(message, size, "libpng: out of memory"), false;
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    png_set_write_fn(
        png, out,
        [](png_structp p, png_bytep data, png_size_t n) {
            static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(data), n);
        },
        [](png_structp) {});
    // zlib's default level 6 with only the Sub and Up filters: on the demo still (1024²) the
    // same size as OpenImageIO's file (253 against 252 KB) in 0.09 s against 0.12 s with every
    // filter tried; level 2 is 0.06 s but 22 % larger.
    png_set_compression_level(png, 6);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB | PNG_FILTER_UP);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB_ALPHA,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_ABSOLUTE);
    png_text text{};
    text.compression = PNG_TEXT_COMPRESSION_NONE;
    text.key = const_cast<char*>("Software");
    text.text = const_cast<char*>("isoink");
    png_set_text(png, info, &text, 1);
    png_set_rows(png, info, const_cast<png_bytepp>(rows));
    png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

}  // namespace

std::string encode_png_rgba8(int width, int height, const unsigned char* rgba) {
    std::vector<png_bytep> rows(static_cast<std::size_t>(height));
    for (int y = 0; y < height; ++y)
        rows[std::size_t(y)] = const_cast<png_bytep>(rgba + std::size_t(y) * width * 4);
    std::string out;
    out.reserve(std::size_t(width) * height);
    char message[256] = "";
    if (!encode(&out, width, height, rows.data(), message, sizeof message))
        throw InputError(std::string("could not encode the PNG: ") + message);
    return out;
}

void write_png_rgba8(const std::string& path, int width, int height, const unsigned char* rgba) {
    std::string bytes;
    try {
        bytes = encode_png_rgba8(width, height, rgba);
    } catch (const InputError& e) {
        throw InputError(path + ": " + e.what());
    }
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (!file) throw InputError(path + ": cannot create: " + std::strerror(errno));
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
    const bool flushed = written && std::fflush(file) == 0 && !std::ferror(file);
    const int err = errno;
    std::fclose(file);
    if (!flushed) throw InputError(path + ": could not write: " + std::strerror(err));
}

}  // namespace isoink
