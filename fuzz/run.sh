#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/, seeds each corpus from
# fuzz/make_seeds, the real files in $ISOINK_DATA (default ../shared/data) and the project's
# scenes, and runs the targets. Findings land in fuzz/findings/<target>/; keep each as a
# regression input in tests/fuzz_inputs/<target>/ once fixed.
#
# usage: bash fuzz/run.sh [SECONDS_PER_TARGET] [JOBS] [TARGET...]   (defaults: 600, 2, all ten)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-600}
jobs=${2:-2}
shift $(( $# > 2 ? 2 : $# )) || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(nrrd metaimage nifti raw dicom_dose dicom_structure dicom_catalog scene batch python_scene)
bash "$root/scripts/setup.sh" --fuzz
build=$root/build-fuzz
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DISOINK_FUZZ=ON -DISOINK_BUILD_TESTS=OFF -DISOINK_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target fuzz_make_seeds $(printf 'fuzz_%s ' "${targets[@]}")

data=${ISOINK_DATA:-$root/../shared/data}
corpus=$root/fuzz/corpus
mkdir -p "$corpus"
"$build/fuzz/fuzz_make_seeds" "$corpus" "$data/rt_mcsquare_prostate/Dose.dcm" 2>/dev/null || true
copy() { [ -f "$1" ] && cp -f "$1" "$corpus/$2/" || true; }
if [ -d "$data" ]; then
    for f in nucleon/nucleon.nrrd heart_ct_tiny/heart.nrrd nibabel_anatomical/anatomical.nrrd neghip_slc/neghip.nrrd; do copy "$data/$f" nrrd; done
    copy "$data/nibabel_anatomical/anatomical.nii" nifti
    copy "$data/rt_aptg_proton_waterphantom/RS1.2.752.243.1.1.20250522124652761.2000.43711.dcm" dicom_structure
else
    echo "fuzz: $data not found; corpora start from the generated seeds alone" >&2
fi
cp -f "$root"/data/scenes/*.json "$corpus/scene/"
cp -f "$root"/data/scenes/*.json "$corpus/python_scene/"
for t in "${targets[@]}"; do
    [ -d "$root/tests/fuzz_inputs/$t" ] && cp -f "$root/tests/fuzz_inputs/$t"/* "$corpus/$t/" 2>/dev/null || true
done

mkdir -p "$root/fuzz/findings"
run_one() {
    local t=$1
    mkdir -p "$root/fuzz/findings/$t"
    # The memory limit inside the targets is 256 MiB; libFuzzer's own limits catch anything past it.
    ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        "$build/fuzz/fuzz_$t" "$corpus/$t" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
        -timeout=20 -max_len=65536 -artifact_prefix="$root/fuzz/findings/$t/" -print_final_stats=1 \
        > "$root/fuzz/findings/$t.log" 2>&1 || echo "fuzz_$t stopped with a finding: see fuzz/findings/$t.log"
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$root/fuzz/findings/$t.log" | sed "s/^/fuzz_$t /" || true
}
running=0
for t in "${targets[@]}"; do
    run_one "$t" &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then wait -n; running=$((running - 1)); fi
done
wait
