// Timing helpers shared by the benchmarks: wall seconds of a call, and the median of runs.
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

namespace isoink::bench {

inline double seconds(const std::function<void()>& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The upper median (0 for no runs).
inline double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace isoink::bench
