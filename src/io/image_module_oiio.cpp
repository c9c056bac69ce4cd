// The image I/O module: OpenImageIO behind the plain-C boundary of io/image_module.h. Built as
// libisoink_image_io.so and loaded by the program on first use.
#include "io/image_module.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace {

int fail(int code, const std::string& text, char* message, int size) {
    if (message && size > 0) {
        std::strncpy(message, text.c_str(), std::size_t(size) - 1);
        message[size - 1] = '\0';
    }
    return code;
}

OIIO::TypeDesc type_of(int t) {
    return t == 0 ? OIIO::TypeDesc::UINT8 : t == 1 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int isoink_image_write(const char* path,
                                                              const IsoinkImage* image,
                                                              const IsoinkWriteOptions* o,
                                                              char* message, int size) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return fail(1, OIIO::geterror(), message, size);
    OIIO::ImageSpec spec(image->width, image->height, image->channels, type_of(image->type));
    if (o->channel_names && *o->channel_names) {
        spec.channelnames.clear();
        std::string names = o->channel_names;
        for (std::size_t from = 0;;) {
            const std::size_t comma = names.find(',', from);
            spec.channelnames.push_back(names.substr(from, comma - from));
            if (comma == std::string::npos) break;
            from = comma + 1;
        }
    }
    if (o->alpha_channel >= 0) spec.alpha_channel = o->alpha_channel;
    if (o->z_channel >= 0) spec.z_channel = o->z_channel;
    if (o->colorspace && *o->colorspace) spec.attribute("oiio:ColorSpace", o->colorspace);
    if (o->unassociated_alpha) spec.attribute("oiio:UnassociatedAlpha", 1);
    if (o->compression && *o->compression) spec.attribute("compression", o->compression);
    spec.attribute("Software", "isoink");
    if (!out->open(path, spec) || !out->write_image(type_of(image->type), image->data) ||
        !out->close())
        return fail(2, out->geterror(), message, size);
    return 0;
}

__attribute__((visibility("default"))) int isoink_image_read(const char* path, IsoinkImage* image,
                                                             char* names, int names_size,
                                                             char* message, int size) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return fail(1, OIIO::geterror(), message, size);
    const OIIO::ImageSpec spec = in->spec();
    const std::size_t n =
        std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels);
    float* data = static_cast<float*>(std::malloc(n * sizeof(float) + 1));
    if (!data) return fail(2, "out of memory", message, size);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data)) {
        std::free(data);
        return fail(2, in->geterror(), message, size);
    }
    std::string joined;
    for (std::size_t c = 0; c < spec.channelnames.size(); ++c)
        joined += (c ? "," : "") + spec.channelnames[c];
    fail(0, joined, names, names_size);
    *image = IsoinkImage{spec.width, spec.height, spec.nchannels, 2, data};
    return 0;
}

__attribute__((visibility("default"))) void isoink_image_free(void* data) { std::free(data); }
}
