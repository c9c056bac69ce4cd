#include "core/error.h"

namespace isoink {

void check_failed(const char* expr, const char* file, int line) {
    throw std::logic_error(std::string("internal check failed: ") + expr + " at " + file + ":" +
                           std::to_string(line));
}

}  // namespace isoink
