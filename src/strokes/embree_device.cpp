#include "strokes/embree_device.h"

#include <embree3/rtcore.h>

#include <stdexcept>

namespace isoink {
namespace {

// Embree calls this on the thread whose call failed.
thread_local std::string last_error;

void on_error(void*, RTCError code, const char* message) {
    last_error = std::string(message ? message : "no message") + " (error " +
                 std::to_string(int(code)) + ")";
}

class Device {
public:
    Device() : device_(rtcNewDevice("verbose=0")) {
        if (!device_) throw std::runtime_error("Embree: could not create a device");
        rtcSetDeviceErrorFunction(device_, on_error, nullptr);
    }
    ~Device() { rtcReleaseDevice(device_); }
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;
    RTCDevice get() const { return device_; }

private:
    RTCDevice device_;
};

}  // namespace

RTCDevice embree_device() {
    static const Device device;
    return device.get();
}

void check_embree(const char* what) {
    const RTCError e = rtcGetDeviceError(embree_device());
    if (e == RTC_ERROR_NONE && last_error.empty()) return;
    const std::string message = last_error.empty() ? "error " + std::to_string(int(e)) : last_error;
    last_error.clear();
    throw std::runtime_error(std::string("Embree: ") + what + " failed: " + message);
}

}  // namespace isoink
