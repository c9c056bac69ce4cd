// The readers take paths, so each fuzz input is written to a per-process file first. Inputs
// that a reader refuses with isoink's InputError are the expected outcome; anything else (a
// crash, a sanitizer report, another exception, a hang) is a finding.
#pragma once

#include "core/memory.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace isoink::fuzz {

// Writes the input to /dev/shm (or TMPDIR) as isoink_fuzz_<pid><suffix> and returns the path.
inline std::string write_input(const std::uint8_t* data, std::size_t size,
                               const std::string& suffix) {
    const char* tmp = std::getenv("TMPDIR");
    const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : (tmp ? tmp : "/tmp");
    const std::string path = dir + "/isoink_fuzz_" + std::to_string(getpid()) + suffix;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path;
}

// A memory limit well under libFuzzer's -rss_limit_mb, so a header that claims gigabytes is
// refused by isoink's own check before anything is allocated.
inline void limit_memory() { set_memory_limit_bytes(std::uint64_t(256) << 20); }

}  // namespace isoink::fuzz
