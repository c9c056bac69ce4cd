// A file built into the program (cmake/embed_files.cmake): the viewer's page, the gauge study's.
#pragma once

#include <string_view>

namespace isoink {

struct EmbeddedFile {
    std::string_view name;  // the base name, e.g. "view.js"
    std::string_view bytes;
};

}  // namespace isoink
