// The gauge study's page (src/gauge/page/: gauge.html, gauge.js, gauge.css), built into the
// program; `isoink gauge make` writes it into each kit as one self-contained index.html.
#pragma once

#include "core/embedded_file.h"

#include <vector>

namespace isoink {

const std::vector<EmbeddedFile>& gauge_page_files();

}  // namespace isoink
