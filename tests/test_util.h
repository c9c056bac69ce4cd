// Helpers shared by the tests: scratch folders, the shared data folder, running the CLI.
#pragma once

#include "render/film.h"
#include "volume/volume.h"

#include <string>

namespace isoink::test {

// A fresh empty folder under the system temp dir, unique per call.
std::string scratch_dir(const std::string& name);

// $ISOINK_DATA, else ../shared/data beside the source tree. Empty when it does not exist.
std::string shared_data_dir();

struct CommandResult {
    int exit_code = -1;
    std::string out, err;
};
// Runs the isoink binary with the given arguments (a shell-quoted string).
CommandResult run_isoink(const std::string& args);

bool film_is_finite(const Film& film);

// An anisotropic, rotated, offset lattice: 0.7 × 2.5 × 1.1 mm, turned 25° about (1, 2, 3).
Grid odd_grid();

// The whole file, bytes as they are ("" when it cannot be read).
std::string read_file(const std::string& path);
void write_text(const std::string& path, const std::string& text);
void write_bytes(const std::string& path, const void* data, std::size_t n);

}  // namespace isoink::test

// Skips the current test with a message naming what is missing.
#define ISOINK_REQUIRE_DATA(dir)                                                         \
    do {                                                                                 \
        if ((dir).empty())                                                               \
            GTEST_SKIP() << "shared data not found: set ISOINK_DATA to the data folder"; \
    } while (0)
