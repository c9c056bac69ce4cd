#include "metrics/image_error.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace isoink {

ImageError image_error(const Film& image, const Film& reference, double threshold) {
    if (image.width() != reference.width() || image.height() != reference.height())
        throw InputError("image error: the images are " + std::to_string(image.width()) + "×" +
                         std::to_string(image.height()) + " and " +
                         std::to_string(reference.width()) + "×" +
                         std::to_string(reference.height()) + " pixels");
    ImageError e;
    double se = 0.0;
    const auto& a = image.rgba_data();
    const auto& b = reference.rgba_data();
    for (std::size_t i = 0; i < a.size(); ++i) {
        double worst = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double d = std::abs(double(a[i][c]) - double(b[i][c]));
            se += d * d;
            worst = std::max(worst, d);
        }
        e.max = std::max(e.max, worst);
        e.pixels_over += worst > threshold;
    }
    e.rmse = a.empty() ? 0.0 : std::sqrt(se / (3.0 * double(a.size())));
    return e;
}

}  // namespace isoink
