// The viewer's page (src/view/page/: index.html, view.js, view.css), built into the program so
// `isoink view` works from any folder and offline: no CDN, no build tool.
#pragma once

#include "core/embedded_file.h"

#include <vector>

namespace isoink {

const std::vector<EmbeddedFile>& embedded_files();

}  // namespace isoink
