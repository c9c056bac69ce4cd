#!/usr/bin/env bash
# Runs a batch as N shards under GNU parallel (Debian's `parallel`) and checks that the union of
# the shards' outputs is the one-process run, file for file and bit for bit.
# Usage: bash scripts/batch_parallel_check.sh [ISOINK] [SHARDS] [JOBS_PER_GRID_AXIS]
# (defaults: build/isoink, 2 shards, a 6 × 2 grid of the demo at 96²). Exit 0 only when equal.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
isoink=${1:-$root/build/isoink}
shards=${2:-2}
views=${3:-6}
command -v parallel >/dev/null || { echo "batch_parallel_check: GNU parallel is not installed (apt-get install parallel)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The demo, small: two isovalues of the dose × `views` azimuths.
/usr/bin/python3 - "$root/data/scenes/demo.json" "$work/scene.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["image"].update({"width": 96, "height": 96, "samples": 1})
s.pop("output", None)
json.dump(s, open(sys.argv[2], "w"))
PY
azimuths=$(seq -s, 0 $((360 / views)) $((360 - 360 / views)))
grid=(--grid "camera.orbit.azimuth_deg=$azimuths" --grid "surfaces[0].isovalue=25,35")
"$isoink" batch "$work/scene.json" "${grid[@]}" -o "$work/one/{index:04d}.png" -q --summary "$work/one.json"
seq 0 $((shards - 1)) | parallel --will-cite --halt now,fail=1 -j "$shards" \
    "$isoink" batch "$work/scene.json" "${grid[@]}" -o "$work/sharded/{index:04d}.png" \
    --shard {}/"$shards" --threads 1 -q --summary "$work/shard_{}.json"
one=$(cd "$work/one" && ls *.png | sort)
sharded=$(cd "$work/sharded" && ls *.png | sort)
if [ "$one" != "$sharded" ]; then
    echo "batch_parallel_check: the shards wrote other files than the one-process run" >&2
    diff <(echo "$one") <(echo "$sharded") >&2 || true
    exit 1
fi
for f in $one; do
    cmp -s "$work/one/$f" "$work/sharded/$f" || { echo "batch_parallel_check: $f differs between one process and $shards shards" >&2; exit 1; }
done
n=$(echo "$one" | wc -l)
echo "batch_parallel_check: $n outputs from $shards shards under GNU parallel $(parallel --version | head -1 | awk '{print $3}') equal the one-process run bit for bit"
