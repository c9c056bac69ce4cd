#include "render/film.h"

#include "core/error.h"
#include "core/memory.h"

namespace isoink {

std::uint64_t film_bytes(int width, int height) {
    return std::uint64_t(width) * std::uint64_t(height) * (sizeof(fvec4) + 2 * sizeof(float));
}

Film::Film(int width, int height) : width_(width), height_(height) {
    if (width < 1 || height < 1 || width > 32768 || height > 32768)
        throw InputError("image: " + std::to_string(width) + "×" + std::to_string(height) +
                         " pixels; expected width and height in [1, 32768]");
    check_allocation(film_bytes(width, height), "image of " + std::to_string(width) + "×" +
                                                    std::to_string(height) + " pixels");
    const std::size_t n = std::size_t(width) * std::size_t(height);
    rgba_.assign(n, fvec4(0.0f));
    depth_.assign(n, 0.0f);
    id_.assign(n, -1.0f);
}

}  // namespace isoink
