// The readers take paths, so each fuzz input is written to a per-process file first. Inputs
// that a reader refuses with isoink's InputError are the expected outcome; anything else (a
// crash, a sanitizer report, another exception, a hang) is a finding.
#pragma once

#include "core/memory.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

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

// A folder of files in one input: the files' bytes joined by this line (make_seeds writes the
// seeds so; libFuzzer's mutations keep it, add it or cut it).
inline constexpr std::string_view file_separator = "\n--isoink-fuzz-next-file--\n";

// Splits the input at the separators into at most `max_files` files, writes them as
// f0.dcm, f1.dcm, … into a fresh per-process folder named by `suffix`, and returns its path.
inline std::string write_folder(const std::uint8_t* data, std::size_t size,
                                const std::string& suffix, std::size_t max_files) {
    namespace fs = std::filesystem;
    const std::string dir = write_input(nullptr, 0, suffix) + ".d";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    std::size_t from = 0;
    for (std::size_t i = 0; i < max_files && from <= all.size(); ++i) {
        std::size_t at = all.find(file_separator, from);
        if (at == std::string_view::npos || i + 1 == max_files) at = all.size();
        const std::string_view bytes = all.substr(from, at - from);
        const std::string path = dir + "/f" + std::to_string(i) + ".dcm";
        std::FILE* f = std::fopen(path.c_str(), "wb");
        if (!f) std::abort();
        if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size())
            std::abort();
        std::fclose(f);
        from = at + file_separator.size();
    }
    return dir;
}

// A memory limit well under libFuzzer's -rss_limit_mb, so a header that claims gigabytes is
// refused by isoink's own check before anything is allocated.
inline void limit_memory() { set_memory_limit_bytes(std::uint64_t(256) << 20); }

}  // namespace isoink::fuzz
