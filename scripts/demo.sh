#!/usr/bin/env bash
# Quick start, line 1: set up, build, and render the default scene; prints the image's path.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
mkdir -p "$root/out"
"$root/build/isoink" render "$root/data/scenes/demo.json" -o "$root/out/demo.png" \
    --report "$root/out/demo_report.json"
echo "$root/out/demo.png"
