#!/usr/bin/env bash
# A still, side by side with VTK, alternating, medians: the same two surfaces of the same two 256³
# float32 volumes into 1024², 1 sample, 2 threads. isoink's raycast stage against VTK re-rendering
# its existing meshes; isoink end to end (process start to written PNG, loading both raw NRRDs)
# against VTK's flying edges + first depth-peeled render; and where isoink's time goes, stage by
# stage (its report). Needs scripts/setup.sh --bench (VTK, Xvfb) and a build. Usage:
# bash bench/still_vs_vtk.sh [REPS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
reps=${1:-3}
bin=${ISOINK_BUILD_DIR:-$root/build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin/isoink" phantom dose -p size=256 --raw -o "$work/dose.nrrd" >/dev/null
cat > "$work/still.json" <<JSON
{ "volumes": { "dose": { "file": "dose.nrrd" }, "target": { "file": "dose_target.nrrd" } },
  "surfaces": [ { "volume": "dose", "isovalue": 30.0, "color": [0.25, 0.45, 0.95], "opacity": 0.3 },
                { "volume": "target", "isovalue": 0.0, "color": [0.85, 0.12, 0.15] } ],
  "camera": { "orbit": { "azimuth_deg": 35, "elevation_deg": 25, "distance_mm": 330, "center": [0, 0, 0] } },
  "image": { "width": 1024, "height": 1024, "samples": 1 } }
JSON
py=/usr/bin/python3
raycast=() wall=() vtk_still=() vtk_again=() vtk_contour=()
for r in $(seq "$reps"); do
    t0=$(date +%s.%N)
    "$bin/isoink" render "$work/still.json" -o "$work/still.png" --report "$work/r$r.json" -q
    t1=$(date +%s.%N)
    wall+=("$($py -c "print($t1 - $t0)")")
    raycast+=("$($py -c "import json,sys; r=json.load(open(sys.argv[1])); print(sum(s['seconds'] for s in r['stages'] if s['name']=='raycast'))" "$work/r$r.json")")
    xvfb-run -a $py "$root/bench/vtk_still.py" "$work/dose.nrrd" "$work/dose_target.nrrd" 1024 3 \
        2>/dev/null > "$work/vtk.json"
    read -r s a c < <($py -c "import json,sys; j=json.load(open(sys.argv[1])); print(j['still_seconds'], j['render_seconds_median'], j['contour_seconds'])" "$work/vtk.json")
    vtk_still+=("$s"); vtk_again+=("$a"); vtk_contour+=("$c")
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
mr=$(median "${raycast[@]}"); mw=$(median "${wall[@]}")
ms=$(median "${vtk_still[@]}"); ma=$(median "${vtk_again[@]}"); mc=$(median "${vtk_contour[@]}")
vtk=$($py -c "import json,sys; j=json.load(open(sys.argv[1])); print(j['vtk_version'], '(' + ' '.join(j['opengl_renderer']) + '),', j['triangles'], 'triangles')" "$work/vtk.json")
echo "## A still against VTK (dose phantom 256³ ×2, 1024², 2 surfaces, 2 threads, median of $reps)"
echo
echo "VTK $vtk."
echo
echo "| measurement | isoink s | VTK s | isoink / VTK |"
echo "|---|---|---|---|"
echo "| isoink raycast stage / VTK re-render of its meshes | $mr | $ma | $($py -c "print(f'{$mr/$ma:.2f}')") |"
echo "| isoink end to end (process start → PNG, both loads) / VTK flying edges ($mc s) + first render | $mw | $ms | $($py -c "print(f'{$mw/$ms:.2f}')") |"
echo
echo "Where isoink's end-to-end time goes (the last run's report; the rest is process start and exit):"
echo
$py - "$work/r$reps.json" "$mw" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); wall = float(sys.argv[2])
print("| stage | seconds | share of end to end |")
print("|---|---|---|")
total = 0.0
for s in r["stages"]:
    if s.get("skipped"):
        continue
    total += s["seconds"]
    print(f"| {s['name']} | {s['seconds']:.3f} | {100 * s['seconds'] / wall:.0f} % |")
print(f"| process start, exit and untimed | {wall - total:.3f} | {100 * (wall - total) / wall:.0f} % |")
ray = [s for s in r["stages"] if s["name"] == "raycast"][0]
print()
print(f"Raycast: {ray['rays']} rays, {ray['cells_visited'] / ray['rays']:.1f} cells read, "
      f"{ray['cells_skipped'] / ray['rays']:.1f} passed by mask, {ray['blocks_visited'] / ray['rays']:.1f} "
      f"macrocell steps ({ray['macrocell_leaps'] / ray['rays']:.1f} leaps) per ray; "
      f"{ray['rays'] / ray['seconds'] / 2:.3g} rays per second per core.")
PY
