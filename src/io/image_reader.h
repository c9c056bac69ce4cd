// Reads an isoink EXR back into a film (linear premultiplied RGBA, and Z and id when present):
// what the reference-image tests compare against.
#pragma once

#include "render/film.h"

#include <string>

namespace isoink {

// Throws InputError naming the file when it cannot be read or has no R, G, B, A channels.
Film read_exr(const std::string& path);

}  // namespace isoink
