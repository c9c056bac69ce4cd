#include "core/memory.h"

#include "core/error.h"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>

namespace isoink {
namespace {

std::atomic<std::uint64_t> g_limit{0};

}  // namespace

std::uint64_t default_memory_limit_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long page_size = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page_size <= 0) return std::uint64_t(8) << 30;
    return std::uint64_t(pages) * std::uint64_t(page_size) / 4 * 3;
}

std::uint64_t memory_limit_bytes() {
    std::uint64_t limit = g_limit.load();
    return limit ? limit : default_memory_limit_bytes();
}

void set_memory_limit_bytes(std::uint64_t bytes) { g_limit.store(bytes); }

void check_allocation(std::uint64_t bytes, const std::string& what) {
    if (bytes > memory_limit_bytes())
        throw InputError(what + " needs " + format_bytes(bytes) + ", over the memory limit of " +
                         format_bytes(memory_limit_bytes()) + " (--max-memory)");
}

std::uint64_t parse_memory_size(const std::string& text) {
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    std::string unit(end ? end : "");
    double scale = 1.0;
    if (unit.empty() || unit == "B")
        scale = 1.0;
    else if (unit == "K" || unit == "KiB" || unit == "k")
        scale = 1024.0;
    else if (unit == "M" || unit == "MiB")
        scale = 1024.0 * 1024.0;
    else if (unit == "G" || unit == "GiB")
        scale = 1024.0 * 1024.0 * 1024.0;
    else
        throw UsageError("--max-memory: expected a size such as 512M or 8G, found '" + text + "'");
    if (!(value > 0.0) || !std::isfinite(value) || end == text.c_str())
        throw UsageError("--max-memory: expected a positive size, found '" + text + "'");
    return std::uint64_t(value * scale);
}

std::string format_bytes(std::uint64_t bytes) {
    char buf[64];
    if (bytes >= (std::uint64_t(1) << 30))
        std::snprintf(buf, sizeof buf, "%.2f GiB", double(bytes) / double(1ull << 30));
    else if (bytes >= (std::uint64_t(1) << 20))
        std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / double(1ull << 20));
    else
        std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(bytes));
    return buf;
}

double peak_rss_mb() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace isoink
