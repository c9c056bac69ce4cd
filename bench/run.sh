#!/usr/bin/env bash
# Benchmarks, printed as Markdown: raycast speed at 1 and 2 threads, exact against the marcher,
# a still against VTK's flying edges + depth peeling (side by side, alternating, medians), and the
# peak memory of a 512³ uint16 volume. Never part of CI. Usage: bash bench/run.sh [REPS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
reps=${1:-3}
bash "$root/scripts/setup.sh" --bench
bash "$root/scripts/build.sh"
bin=$root/build
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "# isoink benchmarks"
echo
echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem/{print $2}') GiB;" \
     "commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown); $(date -u +%Y-%m-%d)."
echo
"$bin/bench/isoink_bench_raycast" 256 1024 "$reps"
echo
"$bin/bench/isoink_bench_raycast" 256 1024 "$reps" packets
echo

# Rays in packets against one ray at a time on real scenes (one thread).
echo "## Rays in packets on real scenes (1 thread, median of $reps)"
echo
ISOINK_BUILD_DIR=$bin bash "$root/bench/packets_real.sh" "$reps"
echo

# A still, side by side with VTK (raycast against re-render, end to end against extraction + render).
bash "$root/bench/still_vs_vtk.sh" "$reps"
echo

# Loading against numpy's read of the same bytes, side by side.
echo "## Loading against numpy (median of $reps)"
echo
ISOINK_BUILD_DIR=$bin /usr/bin/python3 "$root/bench/load_vs_numpy.py" "$reps"
echo

# Batch stills: one process against one process per still, and shards under GNU parallel.
bash "$root/bench/batch_vs_processes.sh" "$reps"
echo

# The stroke pipeline at 256³, stage by stage, and the render cost of strokes.
"$bin/bench/isoink_bench_strokes" 256 "$reps"
echo

# Strokes carried through isovalue sweeps against re-seeded ones.
/usr/bin/python3 "$root/bench/strokes_in_motion.py" 256 512
echo

# Marching cubes against VTK's flying edges on the same 512³ fields, both at 2 threads.
echo "## Marching cubes against VTK's flying edges (512³ float32, 2 threads, median of $reps)"
echo
echo "| field | isovalue | triangles (isoink / VTK) | isoink s | VTK s | isoink throughput / VTK's |"
echo "|---|---|---|---|---|---|"
for spec in "marschner_lobb:0.5" "dose:30"; do
    name=${spec%%:*}; iso=${spec##*:}
    "$bin/isoink" phantom "$name" -p size=512 --raw -o "$work/$name.nrrd" >/dev/null
    rm -f "$work/${name}_target.nrrd"
    ours=$("$bin/bench/isoink_bench_strokes" --mc "$work/$name.nrrd" "$iso" "$reps")
    theirs=$(cd "$root/bench" && /usr/bin/python3 vtk_flying_edges.py "$work/$name.nrrd" "$iso" "$reps" 2)
    /usr/bin/python3 - "$name" "$iso" "$ours" "$theirs" <<'PY'
import json, sys
name, iso, ours, theirs = sys.argv[1], sys.argv[2], json.loads(sys.argv[3]), json.loads(sys.argv[4])
print(f"| {name} | {iso} | {ours['triangles']} / {theirs['triangles']} | {ours['seconds']:.3f} | "
      f"{theirs['seconds']:.3f} | {theirs['seconds'] / ours['seconds']:.2f}× |")
PY
    rm -f "$work/$name.nrrd"
done
echo

# Curvature against closed form (one thread), with the time per probe.
echo "## Curvature against closed form"
echo
"$bin/bench/isoink_bench_curvature"
echo

# Peak memory with a 512³ uint16 volume (256 MiB of samples).
"$bin/isoink" phantom dose -p size=512 --type uint16 --scale 100 -o "$work/dose512.nrrd" >/dev/null
rm -f "$work/dose512_target.nrrd"
"$bin/isoink" render --volume "$work/dose512.nrrd" --iso 3000 --set image.width=1024 --set image.height=1024 \
    -o "$work/m.png" --report "$work/m.json" -q
peak=$(/usr/bin/python3 -c "import json,sys; print(round(json.load(open(sys.argv[1]))['peak_rss_mb'],1))" "$work/m.json")
echo "## Memory"
echo
echo "512³ uint16 dose (256 MiB of samples) rendered at 1024²: peak RSS $peak MiB;" \
     "the aim is at most 1.5 × 256 + 200 = 584 MiB."
echo

# Burns et al.'s Figure 7: seeded line search against brute force, 64³ … 512³, from a real volume.
data=${ISOINK_DATA:-$root/../shared/data}
if [ -f "$data/neghip_slc/neghip.nrrd" ]; then
    "$bin/bench/isoink_bench_lines" "$data/neghip_slc/neghip.nrrd" 64 128 24
else
    echo "Figure 7 skipped: $data/neghip_slc/neghip.nrrd not found (set ISOINK_DATA to the shared data folder)."
fi
echo

# Structure sets: 20 pelvis ROIs rasterised at 1 mm, one thread against all, exact in the band.
if [ -f "$data/rt_mcsquare_prostate/RTstructs.dcm" ]; then
    "$bin/bench/isoink_bench_structures" "$data" "$reps" 1.0
else
    echo "Structure fields skipped: $data/rt_mcsquare_prostate not found (set ISOINK_DATA)."
fi
echo

# Dose–volume histograms against dicompyler-core and plastimatch on plans with known answers.
/usr/bin/python3 "$root/bench/dvh_vs_peers.py" "$bin"
