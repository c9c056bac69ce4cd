#!/usr/bin/env bash
# Batch stills, side by side (issue #14): 108 stills of the demo at 256² (36 orbit azimuths × 3
# isovalues of the dose) as one `isoink batch` against 108 `isoink render` processes, run
# alternately, medians of REPS; once with the demo's phantoms and once with the same volumes read
# from NRRD files. Then 2 shards under GNU parallel (1 thread each) against 1 shard of 2 threads.
# Every output of every way is checked to be the same bits. Usage: bash bench/batch_vs_processes.sh [REPS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
reps=${1:-3}
bin=$root/build/isoink
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
calc() { awk "BEGIN {print $*}"; }
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

# The demo at 256², and a copy whose volumes are NRRD files.
"$bin" phantom dose -p size=160 -o "$work/dose.nrrd" >/dev/null
/usr/bin/python3 - "$root/data/scenes/demo.json" "$work" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["image"].update({"width": 256, "height": 256})
s.pop("output", None)
json.dump(s, open(sys.argv[2] + "/phantoms.json", "w"))
s["volumes"] = {"dose": {"file": "dose.nrrd"}, "target": {"file": "dose_target.nrrd"}}
json.dump(s, open(sys.argv[2] + "/files.json", "w"))
PY
azimuths=$(seq -s, 0 10 350)
isos="20,30,40"
grid=(--grid "camera.orbit.azimuth_deg=$azimuths" --grid "surfaces[0].isovalue=$isos")
jobs=$((36 * 3))

one_batch() {  # scene folder → seconds
    local t0; t0=$(now)
    "$bin" batch "$work/$1.json" "${grid[@]}" -o "$work/batch_$1/{index:04d}.png" -q --summary "$work/summary_$1.json"
    calc "$(now) - $t0"
}
processes() {
    local t0 i=0; t0=$(now)
    mkdir -p "$work/proc_$1"
    for a in ${azimuths//,/ }; do
        for iso in ${isos//,/ }; do
            "$bin" render "$work/$1.json" --set "camera.orbit.azimuth_deg=$a" --set "surfaces[0].isovalue=$iso" \
                -o "$(printf "%s/proc_%s/%04d.png" "$work" "$1" $i)" -q
            i=$((i + 1))
        done
    done
    calc "$(now) - $t0"
}
same_bits() {
    for f in "$work/$1"/*.png; do cmp -s "$f" "$work/$2/$(basename "$f")" || { echo "bench: $f differs from $2" >&2; exit 1; }; done
    [ "$(ls "$work/$1"/*.png | wc -l)" -eq "$(ls "$work/$2"/*.png | wc -l)" ] || { echo "bench: $1 and $2 hold different files" >&2; exit 1; }
}

echo "## Batch stills: one process against one process per still ($jobs stills of the demo at 256², median of $reps)"
echo
echo "| volumes | $jobs \`isoink render\` s | one \`isoink batch\` s | speed-up | per still (render / batch) s |"
echo "|---|---|---|---|---|"
for scene in phantoms files; do
    b=() p=()
    for _ in $(seq "$reps"); do
        b+=("$(one_batch $scene)")
        p+=("$(processes $scene)")
    done
    same_bits "batch_$scene" "proc_$scene"
    mb=$(median "${b[@]}") mp=$(median "${p[@]}")
    loads=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['volume_loads'])" "$work/summary_$scene.json")
    printf '| %s (batch loaded them %s time(s)) | %.1f | %.1f | %.2f× | %.3f / %.3f |\n' "$scene" "$loads" "$mp" "$mb" \
        "$(calc "$mp / $mb")" "$(calc "$mp / $jobs")" "$(calc "$mb / $jobs")"
done
echo
if command -v parallel >/dev/null; then
    echo "## Shards: 2 under GNU parallel (1 thread each) against 1 shard of 2 threads (files, median of $reps)"
    echo
    s1=() s2=()
    for _ in $(seq "$reps"); do
        rm -rf "$work/sh1" "$work/sh2"
        t0=$(now)
        "$bin" batch "$work/files.json" "${grid[@]}" -o "$work/sh1/{index:04d}.png" -q --threads 2
        s1+=("$(calc "$(now) - $t0")")
        t0=$(now)
        parallel --will-cite -j2 "$bin" batch "$work/files.json" "${grid[@]}" -o "$work/sh2/{index:04d}.png" \
            -q --threads 1 --shard {}/2 ::: 0 1
        s2+=("$(calc "$(now) - $t0")")
    done
    same_bits sh2 sh1
    same_bits sh1 batch_files
    m1=$(median "${s1[@]}") m2=$(median "${s2[@]}")
    echo "| way | s | against 1 shard |"
    echo "|---|---|---|"
    printf '| 1 shard, --threads 2 | %.1f | 1.00× |\n| 2 shards under GNU parallel, --threads 1 each | %.1f | %.2f× |\n' \
        "$m1" "$m2" "$(calc "$m1 / $m2")"
else
    echo "Shards under GNU parallel skipped: parallel is not installed (bash scripts/setup.sh installs it)."
fi
