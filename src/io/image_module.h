// The boundary to the image I/O module (libisoink_image_io.so): OpenImageIO pulls in some 260
// shared libraries (GDAL, FFmpeg, OpenCV, …) whose loading took 0.5 s of every process, so it
// lives in a module loaded the first time an image is read or written. Plain C types only, so
// the module and the program share no C++ objects; the module is built from this project with
// the same compiler.
#pragma once

extern "C" {

// Interleaved samples, rows top to bottom.
struct IsoinkImage {
    int width = 0, height = 0, channels = 0;
    int type = 0;  // 0: uint8, 1: uint16, 2: float32
    void* data = nullptr;
};

// How a file is written: the channel names (comma-separated, or empty for OpenImageIO's
// defaults), which channels hold alpha and depth (−1: none), and string attributes.
struct IsoinkWriteOptions {
    const char* channel_names = "";
    int alpha_channel = -1, z_channel = -1;
    const char* colorspace = "";
    int unassociated_alpha = 0;
    const char* compression = "";
};

// Results: 0 done; 1 the file could not be created or opened (message: OpenImageIO's global
// error); 2 it was opened but reading or writing failed (message: the file's error).
using IsoinkImageWrite = int (*)(const char* path, const IsoinkImage* image,
                                 const IsoinkWriteOptions* options, char* message, int size);
// Reads every channel as float32 into image->data (malloc'd: free it with IsoinkImageFree); the
// channel names, comma-separated, into names.
using IsoinkImageRead = int (*)(const char* path, IsoinkImage* image, char* names, int names_size,
                                char* message, int size);
using IsoinkImageFree = void (*)(void* data);
}

namespace isoink {

// The module's functions, loaded on first use (thread-safe). Throws InputError naming where it
// looked when the module is missing. ISOINK_IMAGE_MODULE names the file to load instead.
struct ImageModule {
    IsoinkImageWrite write = nullptr;
    IsoinkImageRead read = nullptr;
    IsoinkImageFree release = nullptr;
};
const ImageModule& image_module();
// Whether the module has been loaded in this process (for tests of start-up cost).
bool image_module_loaded();

}  // namespace isoink
