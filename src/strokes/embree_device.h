// The process's one Embree device: created on first use, with an error callback that keeps
// Embree's message for the exception the caller throws, and released when the process exits.
#pragma once

#include <string>

typedef struct RTCDeviceTy* RTCDevice;

namespace isoink {

// Thread-safe. Throws std::runtime_error when Embree cannot create a device.
RTCDevice embree_device();

// Throws std::runtime_error naming `what` and Embree's last error on this thread, if any.
void check_embree(const char* what);

}  // namespace isoink
