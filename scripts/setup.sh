#!/usr/bin/env bash
# Installs the Debian 12 packages isoink builds and tests with; does nothing when all are present.
set -euo pipefail
packages=(
    cmake g++ make pkg-config
    libembree-dev libopenimageio-dev openimageio-tools libopenexr-dev libimath-dev libglm-dev
    libteem-dev teem-apps libniftiio-dev libnifti2-dev libznz-dev zlib1g-dev libdeflate-dev libpng-dev libtbb-dev
    nlohmann-json3-dev libcli11-dev clang-format libgtest-dev libgmock-dev libbenchmark-dev fonts-dejavu-core libdcmtk-dev libcairo2-dev
    libcpp-httplib-dev libjpeg62-turbo-dev libhwy-dev
    parallel pybind11-dev python3-dev python3-numpy python3-pytest
)
for flag in "$@"; do
    case "$flag" in
        # What the side-by-side benchmarks need (VTK under a virtual display, the DVH peers).
        --bench) packages+=(python3-vtk9 xvfb xauth python3-dicompylercore plastimatch) ;;
        # A real browser for the viewer's tests and benchmark: headless Chromium through Selenium.
        --browser) packages+=(chromium chromium-driver python3-selenium) ;;
        # clang and its runtime (libFuzzer, ASan, UBSan) for fuzz/run.sh.
        --fuzz) packages+=(clang libclang-rt-14-dev) ;;
        # A single-node Slurm for scripts/batch_slurm_check.sh.
        --slurm) packages+=(slurm-wlm munge) ;;
        *) echo "setup.sh: unknown flag $flag (--bench, --browser, --fuzz, --slurm)" >&2; exit 2 ;;
    esac
done
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "isoink setup: installing ${missing[*]}" >&2
    sudo_cmd=()
    [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
        "${missing[@]}" >/dev/null
fi
