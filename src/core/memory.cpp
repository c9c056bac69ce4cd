#include "core/memory.h"

#include "core/error.h"

#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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

std::shared_ptr<void> allocate_zeroed(std::uint64_t bytes, const std::string& what) {
    constexpr std::uint64_t huge = std::uint64_t(2) << 20;
    if (bytes >= 2 * huge) {
        // Over-allocate by one huge page and start at a 2 MiB boundary, so every 2 MiB of the
        // samples can be one page; the mapping is anonymous, so it reads as zeros.
        const std::uint64_t length = bytes + huge;
        void* base =
            mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (base != MAP_FAILED) {
            const std::uintptr_t start =
                (reinterpret_cast<std::uintptr_t>(base) + huge - 1) & ~(huge - 1);
            void* p = reinterpret_cast<void*>(start);
            madvise(p, bytes, MADV_HUGEPAGE);  // advice: without it the pages are small ones
            return std::shared_ptr<void>(p, [base, length](void*) { munmap(base, length); });
        }
    }
    void* p = std::calloc(bytes ? bytes : 1, 1);
    if (!p) throw InputError(what + ": could not allocate " + format_bytes(bytes));
    return std::shared_ptr<void>(p, std::free);
}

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
