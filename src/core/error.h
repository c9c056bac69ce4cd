// Errors: InputError for problems a user can fix (a file, a key, a value), UsageError for a bad
// command line, and ISOINK_CHECK for internal invariants outside hot loops.
#pragma once

#include <stdexcept>
#include <string>

namespace isoink {

// A file, scene key or value that is not what was expected. main() exits with 1.
class InputError : public std::runtime_error {
public:
    explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

// A bad command line. main() exits with 2.
class UsageError : public std::runtime_error {
public:
    explicit UsageError(const std::string& what) : std::runtime_error(what) {}
};

[[noreturn]] void check_failed(const char* expr, const char* file, int line);

}  // namespace isoink

#define ISOINK_CHECK(expr) \
    ((expr) ? static_cast<void>(0) : ::isoink::check_failed(#expr, __FILE__, __LINE__))
