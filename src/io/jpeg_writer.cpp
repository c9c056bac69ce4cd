#include "io/jpeg_writer.h"

#include "core/error.h"
#include "io/image_writer.h"

// jpeglib.h needs FILE and size_t declared before it.
#include <jpeglib.h>

#include <csetjmp>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace isoink {
namespace {

struct ErrorManager {
    jpeg_error_mgr base;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
};

// libjpeg reports errors by a callback that must not return; this C-style part keeps no object
// with a destructor alive across the longjmp.
bool compress(const unsigned char* rgb, int width, int height, int quality, unsigned char** out,
              unsigned long* size, char* message) {
    jpeg_compress_struct cinfo;
    ErrorManager err;
    cinfo.err = jpeg_std_error(&err.base);
    err.base.error_exit = [](j_common_ptr c) {
        ErrorManager* e = reinterpret_cast<ErrorManager*>(c->err);
        (*c->err->format_message)(c, e->message);
        std::longjmp(e->jump, 1);
    };
    if (setjmp(err.jump)) {
        std::snprintf(message, JMSG_LENGTH_MAX, "%s", err.message);
        jpeg_destroy_compress(&cinfo);
        return false;
    }
    jpeg_create_compress(&cinfo);
    jpeg_mem_dest(&cinfo, out, size);
    cinfo.image_width = JDIMENSION(width);
    cinfo.image_height = JDIMENSION(height);
    cinfo.input_components = 3;
    cinfo.in_color_space = JCS_RGB;
    jpeg_set_defaults(&cinfo);
    jpeg_set_quality(&cinfo, quality, TRUE);
    cinfo.dct_method = JDCT_ISLOW;
    jpeg_start_compress(&cinfo, TRUE);
    while (cinfo.next_scanline < cinfo.image_height) {
        JSAMPROW row =
            const_cast<JSAMPROW>(rgb + std::size_t(cinfo.next_scanline) * std::size_t(width) * 3);
        jpeg_write_scanlines(&cinfo, &row, 1);
    }
    jpeg_finish_compress(&cinfo);
    jpeg_destroy_compress(&cinfo);
    return true;
}

}  // namespace

std::string encode_jpeg(const Film& film, int quality) {
    const std::vector<unsigned char> rgba = display_rgba8(film);
    const std::size_t n = std::size_t(film.width()) * std::size_t(film.height());
    std::vector<unsigned char> rgb(n * 3);
    for (std::size_t i = 0; i < n; ++i) {
        // Straight alpha over white, in the encoded values (as a browser composites a PNG).
        const unsigned a = rgba[4 * i + 3];
        for (int c = 0; c < 3; ++c)
            rgb[3 * i + std::size_t(c)] =
                (unsigned char)((rgba[4 * i + std::size_t(c)] * a + 255u * (255u - a) + 127u) /
                                255u);
    }
    unsigned char* out = nullptr;
    unsigned long size = 0;
    char message[JMSG_LENGTH_MAX] = "";
    const bool ok = compress(rgb.data(), film.width(), film.height(),
                             quality < 1     ? 1
                             : quality > 100 ? 100
                                             : quality,
                             &out, &size, message);
    std::string bytes;
    if (ok) bytes.assign(reinterpret_cast<char*>(out), size);
    std::free(out);
    if (!ok) throw InputError(std::string("could not encode the JPEG: ") + message);
    return bytes;
}

}  // namespace isoink
