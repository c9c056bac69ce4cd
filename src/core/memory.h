// The memory limit every allocation of volume-sized data is checked against, and peak RSS.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace isoink {

// Default limit: 75% of the machine's physical memory.
std::uint64_t default_memory_limit_bytes();
std::uint64_t memory_limit_bytes();
void set_memory_limit_bytes(std::uint64_t bytes);

// Throws InputError naming `what` when `bytes` exceeds the limit; call before allocating.
void check_allocation(std::uint64_t bytes, const std::string& what);

// Parses "8G", "512M", "1.5GiB", "1000000" (bytes). Throws UsageError on anything else.
std::uint64_t parse_memory_size(const std::string& text);

std::string format_bytes(std::uint64_t bytes);

// `bytes` of zeroed memory, aligned for every sample type, freed by the shared pointer. Large
// blocks are fresh anonymous pages the kernel is asked to back with 2 MiB pages where it can
// (MADV_HUGEPAGE): a 64 MiB volume then takes 32 page faults as its samples are first written,
// not 16 384, which on a virtual machine is most of the cost of reading a file from the cache.
// Throws InputError naming `what` when the memory cannot be had.
std::shared_ptr<void> allocate_zeroed(std::uint64_t bytes, const std::string& what);

// Peak resident set size of this process so far, in MiB.
double peak_rss_mb();

}  // namespace isoink
