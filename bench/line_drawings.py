#!/usr/bin/env python3
"""Line drawings of the shared real scans, before and after the smooth defaults (docs/lines.md).

Each scan: one opaque surface, "lines": {"suggestive": true, "coherence": true} and nothing else,
orbit azimuth 30°, elevation 15°, 600², 1 sample. "before" sets the papers' reconstruction and
the absolute ε (which reproduce the earlier images bit for bit); "after" is the defaults, plus
any --set given here. Prints a Markdown table of ink, short-piece share, coherence and chance
from the reports; --images DIR keeps the PNGs.

usage: python3 bench/line_drawings.py [--isoink build/isoink] [--images DIR] [--set KEY=V ...]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

BEFORE = ["lines.kernel=central", "lines.suggestive_epsilon=300", "lines.strong_length_px=0",
          "lines.fade=false"]


def scans(data):
    aptg = os.path.join(data, "rt_aptg_proton_waterphantom")
    aptg_dose = next((f for f in sorted(os.listdir(aptg)) if f.startswith("RD")), None) \
        if os.path.isdir(aptg) else None
    return [
        ("headsq skin (500)", {"file": f"{data}/headsq/headsq.nhdr"}, 500),
        ("headsq bone (1150)", {"file": f"{data}/headsq/headsq.nhdr"}, 1150),
        ("MR head, 4 mm (20)", {"file": f"{data}/head_mr_volume/HeadMRVolume.nhdr"}, 20),
        ("walnut CT (3000)", {"file": f"{data}/walnut_ct/walnut.nhdr"}, 3000),
        ("LIDC chest CT (100)", {"file": f"{data}/lidc2_ct/lidc2.nhdr"}, 100),
        ("prostate CT skin (−400 HU)", {"dicom_ct": f"{data}/rt_mcsquare_prostate/CT"}, -400),
        ("MCsquare dose (38 Gy)", {"dicom_dose": f"{data}/rt_mcsquare_prostate/Dose.dcm"}, 38),
        ("Eclipse dose (23 Gy)",
         {"file": f"{data}/rt_slicerrt_eclipse_prostate/EclipseProstate_Dose.nrrd"}, 23),
        ("APTG dose (1.0 Gy)", {"dicom_dose": f"{aptg}/{aptg_dose}"}, 1.0),
    ]


def measure(isoink, scene, sets, png, report):
    cmd = [isoink, "render", scene, "-o", png, "-q", "--report", report]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)
    r = json.load(open(report))
    stages = {s["name"]: s for s in r["stages"]}
    c = stages.get("line_coherence", {})
    return r["line_drawing"]["ink"], r["line_drawing"]["short_share"], \
        c.get("coherence", 0.0), c.get("chance", 0.0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--isoink", default="build/isoink")
    ap.add_argument("--images")
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    data = os.environ.get("ISOINK_DATA", os.path.join(os.path.dirname(__file__), "../../shared/data"))
    if not os.path.isdir(data):
        sys.exit(f"line_drawings: no shared data at {data} (set ISOINK_DATA)")
    work = a.images or tempfile.mkdtemp(prefix="isoink_lines_")
    os.makedirs(work, exist_ok=True)
    print("| scan (isovalue) | ink before | ink after | short before | short after | "
          "coherence before / after | chance before / after |")
    print("|---|---|---|---|---|---|---|")
    for i, (name, volume, iso) in enumerate(scans(data)):
        scene = os.path.join(work, f"scan{i}.json")
        json.dump({"volumes": {"v": volume},
                   "surfaces": [{"volume": "v", "isovalue": iso, "color": [0.85, 0.85, 0.8],
                                 "opacity": 1.0}],
                   "lines": {"suggestive": True, "coherence": True},
                   "camera": {"orbit": {"azimuth_deg": 30, "elevation_deg": 15}},
                   "image": {"width": 600, "height": 600, "samples": 1}}, open(scene, "w"))
        b = measure(a.isoink, scene, BEFORE, os.path.join(work, f"scan{i}_before.png"),
                    os.path.join(work, f"scan{i}_before.json"))
        f = measure(a.isoink, scene, a.set, os.path.join(work, f"scan{i}_after.png"),
                    os.path.join(work, f"scan{i}_after.json"))
        print(f"| {name} | {100 * b[0]:.2f} % | {100 * f[0]:.2f} % | {100 * b[1]:.1f} % | "
              f"{100 * f[1]:.1f} % | {b[2]:.3f} / {f[2]:.3f} | {b[3]:.3f} / {f[3]:.3f} |",
              flush=True)


if __name__ == "__main__":
    main()
