#include "io/image_module.h"

#include "core/error.h"

#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#ifdef ISOINK_IMAGE_MODULE_LINKED
// Sanitizer builds link the module's code into the program (see CMakeLists.txt).
extern "C" {
int isoink_image_write(const char*, const IsoinkImage*, const IsoinkWriteOptions*, char*, int);
int isoink_image_read(const char*, IsoinkImage*, char*, int, char*, int);
void isoink_image_free(void*);
}
#endif

namespace isoink {
namespace {

constexpr const char* module_name = "libisoink_image_io.so";
std::atomic<bool> loaded{false};

// Where the module may be: ISOINK_IMAGE_MODULE, beside the executable, in ../lib/isoink of it
// (an installed layout), and where this build put it.
std::vector<std::string> candidates() {
    std::vector<std::string> out;
    if (const char* env = std::getenv("ISOINK_IMAGE_MODULE")) return {env};
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        out.push_back((exe.parent_path() / module_name).string());
        out.push_back((exe.parent_path() / ".." / "lib" / "isoink" / module_name).string());
    }
#ifdef ISOINK_IMAGE_MODULE_BUILT
    out.push_back(ISOINK_IMAGE_MODULE_BUILT);
#endif
    return out;
}

template <class F>
F symbol(void* handle, const char* name, const std::string& path) {
    void* p = dlsym(handle, name);
    if (!p) throw InputError(path + ": the image I/O module lacks " + name);
    return reinterpret_cast<F>(p);
}

ImageModule load() {
#ifdef ISOINK_IMAGE_MODULE_LINKED
    loaded = true;
    return {isoink_image_write, isoink_image_read, isoink_image_free};
#endif
    std::string tried, last_error;
    for (const std::string& path : candidates()) {
        tried += (tried.empty() ? "" : ", ") + path;
        std::error_code ec;
        if (!std::filesystem::exists(path, ec)) continue;
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            last_error = dlerror();
            continue;
        }
        ImageModule m;
        m.write = symbol<IsoinkImageWrite>(handle, "isoink_image_write", path);
        m.read = symbol<IsoinkImageRead>(handle, "isoink_image_read", path);
        m.release = symbol<IsoinkImageFree>(handle, "isoink_image_free", path);
        loaded = true;
        return m;  // never unloaded: OpenImageIO keeps state for the process
    }
    throw InputError("cannot load the image I/O module " + std::string(module_name) +
                     " (looked at " + tried + ")" + (last_error.empty() ? "" : ": " + last_error) +
                     "; set ISOINK_IMAGE_MODULE to its path");
}

}  // namespace

const ImageModule& image_module() {
    static std::once_flag once;
    static ImageModule module;
    std::call_once(once, [] { module = load(); });
    return module;
}

bool image_module_loaded() { return loaded; }

}  // namespace isoink
