#!/usr/bin/env bash
# Quick start, line 2: set up, build, and run the whole test suite through CTest.
# `test.sh --sanitize` builds and runs it again under AddressSanitizer + UndefinedBehaviorSanitizer
# in build-asan/ (what .ci/run does second).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# The tests drive the viewer in a real browser: Chromium and Selenium come too.
bash "$root/scripts/setup.sh" --browser
if [ "${1:-}" = "--sanitize" ]; then
    build=$root/build-asan
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DISOINK_SANITIZE=ON -DISOINK_BUILD_BENCH=OFF >/dev/null
    cmake --build "$build" -j "$(nproc)"
    cd "$build"
    ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1} \
    UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
    LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tests/lsan.supp} \
        ctest --output-on-failure -j "$(nproc)"
    exit 0
fi
bash "$root/scripts/build.sh"
cd "$root/build"
ctest --output-on-failure -j "$(nproc)"
