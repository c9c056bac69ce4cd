// The viewer's page (src/view/page/: index.html, view.js, view.css), built into the program so
// `isoink view` works from any folder and offline: no CDN, no build tool.
#pragma once

#include <string_view>
#include <vector>

namespace isoink {

struct EmbeddedFile {
    std::string_view name;  // the base name, e.g. "view.js"
    std::string_view bytes;
};

const std::vector<EmbeddedFile>& embedded_files();

}  // namespace isoink
