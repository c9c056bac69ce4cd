#!/usr/bin/env bash
# clang-format (.clang-format: Google, 4 spaces, 100 columns) over the project's C++ sources.
# `format.sh` rewrites them in place; `format.sh --check` rewrites nothing, names every file that
# differs from its formatted self and fails (the CTest test Format.TreeIsClangFormatted).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
mapfile -t files < <(git ls-files --cached --others --exclude-standard 'src/*.h' 'src/*.cpp' 'tests/*.h' 'tests/*.cpp' 'bench/*.h' 'bench/*.cpp' \
                                  'fuzz/*.h' 'fuzz/*.cpp' 2>/dev/null || find src tests bench fuzz -name '*.h' -o -name '*.cpp')
if [ "${1:-}" != "--check" ]; then
    clang-format -i "${files[@]}"
    exit 0
fi
bad=()
for f in "${files[@]}"; do
    [ -f "$f" ] || continue
    clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
    echo "format: ${#bad[@]} file(s) differ from clang-format's output (run bash scripts/format.sh):" >&2
    printf '  %s\n' "${bad[@]}" >&2
    exit 1
fi
echo "format: ${#files[@]} files clang-formatted"
