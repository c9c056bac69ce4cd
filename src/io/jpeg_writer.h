// JPEG bytes of a film through libjpeg(-turbo), in memory: the viewer's frames while the view
// moves, where a lossy frame that encodes several times faster than a PNG is worth it (the
// refined frame is a PNG, the bits `isoink render` writes). Transparent pixels are composited over
// white, as a page shows them.
#pragma once

#include "render/film.h"

#include <string>

namespace isoink {

// `quality` in [1, 100]. Throws InputError with libjpeg's message.
std::string encode_jpeg(const Film& film, int quality = 85);

}  // namespace isoink
