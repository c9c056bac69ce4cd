#!/usr/bin/env bash
# Regenerates the error-against-time studies of the demo scene in docs/study/ (about 3 minutes
# on 2 cores). Each study renders at 512², the knob's other settings as in the demo.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
cd "$root"
bin=build/isoink
scene=data/scenes/demo.json
out=docs/study
small=(--set image.width=512 --set image.height=512)
"$bin" study "$scene" "${small[@]}" --knob samples=1,2,4,9,16 --reference samples=64 -o "$out/samples"
"$bin" study "$scene" "${small[@]}" --set image.samples=1 --knob step_mm=4,2,1,0.5,0.25,0.125 -o "$out/step_mm"
"$bin" study "$scene" "${small[@]}" --set image.samples=1 --knob kernel=trilinear,catmull-rom,bspline3,bspline3+prefilter,bspline5,c4hexic,c4hexic+prefilter --reference kernel=bspline5+prefilter -o "$out/kernel"
"$bin" study "$scene" "${small[@]}" --set image.samples=1 --knob spacing=16,12,8,6,4 -o "$out/spacing"
"$bin" study "$scene" "${small[@]}" --set image.samples=1 --knob visibility_stride=16,8,4,2,1 -o "$out/visibility_stride"
"$bin" study "$scene" "${small[@]}" --set image.samples=1 --knob probes=16,64,256,1024 -o "$out/probes"
echo "$out"
