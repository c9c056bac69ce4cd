#!/usr/bin/env bash
# Rays in packets against one ray at a time on real scenes, one thread, alternating, medians:
# the raycast stage of `isoink render --report` with "render.packets" forced off and on, and
# whether the two PNGs are the same bytes. Scenes: the shared headsq CT at its two isovalues
# (needs $ISOINK_DATA, default ../shared/data; skipped with a message without it), the 512³
# uint16 dose phantom at 30 Gy, and the demo. Usage: bash bench/packets_real.sh [REPS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
reps=${1:-3}
bin=${ISOINK_BUILD_DIR:-$root/build}
data=${ISOINK_DATA:-$root/../shared/data}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
stage() { $py -c "import json,sys; r=json.load(open(sys.argv[1])); print(sum(s['seconds'] for s in r['stages'] if s['name']=='raycast'))" "$1"; }
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }

echo "| scene | one ray at a time, raycast s (median of $reps) | packets, raycast s | speed-up | same PNG |"
echo "|---|---|---|---|---|"
row() {  # name, then the render arguments
    local name=$1
    shift
    local one=() lanes=() same=yes
    for r in $(seq "$reps"); do
        for mode in false true; do
            ISOINK_DATA=$data "$bin/isoink" render "$@" --threads 1 --set render.packets=$mode \
                -o "$work/$mode.png" --report "$work/$mode.json" -q
        done
        one+=("$(stage "$work/false.json")")
        lanes+=("$(stage "$work/true.json")")
        cmp -s "$work/false.png" "$work/true.png" || same=no
    done
    local a b
    a=$(median "${one[@]}")
    b=$(median "${lanes[@]}")
    $py -c "print(f'| $name | {$a:.3f} | {$b:.3f} | {$a / $b:.2f} | $same |')"
}
if [ -f "$data/headsq/headsq.nhdr" ]; then
    # Its lines scene without the lines: the surfaces, camera and samples alone.
    $py -c "import json,sys; s=json.load(open(sys.argv[1])); [s.pop(k, None) for k in ('lines', 'output')]; json.dump(s, open(sys.argv[2], 'w'))" \
        "$root/data/scenes/headsq_lines.json" "$work/headsq.json"
    row "headsq CT, two isovalues, 800², 4 samples" "$work/headsq.json" \
        --set image.width=800 --set image.height=800
else
    echo "| headsq CT | skipped: no $data/headsq/headsq.nhdr (set ISOINK_DATA) | | | |"
fi
"$bin/isoink" phantom dose -p size=512 --type uint16 --scale 100 -o "$work/dose512.nrrd" >/dev/null
row "512³ uint16 dose phantom, 30 Gy, 1024²" --volume "$work/dose512.nrrd" --iso 3000 \
    --set image.width=1024 --set image.height=1024
row "the demo scene (strokes over the target)" "$root/data/scenes/demo.json"
