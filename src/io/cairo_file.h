// A drawing written as a .png, .svg or .pdf file through cairo, atomically (plots: the DVH, the
// gauge study's). The draw function paints a width × height page in cairo's user space.
#pragma once

#include <cairo.h>

#include <functional>
#include <string>

namespace isoink {

// Throws InputError for another extension, a failed drawing (naming `what`) or a failed write.
void write_cairo_file(const std::string& path, int width, int height,
                      const std::function<void(cairo_t*)>& draw, const std::string& what);

}  // namespace isoink
