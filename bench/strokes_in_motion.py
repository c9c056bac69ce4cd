#!/usr/bin/python3
"""Strokes in motion: the demo's dose (phantom, SIZE³) with its stroke texture through isovalue
sweeps, carried (animation "strokes": "carry") against re-seeded ("reseed"), the same frames.
Per sweep and mode: the share of the previous frame's strokes each frame keeps (median and
worst over the frames), how far kept strokes move (pixels), the centres stage (ms, median), and
the share of pixels that change by more than 0.3 between consecutive frames beyond what the
untextured surface changes (median): the flicker a viewer sees. Prints Markdown.

Usage: bench/strokes_in_motion.py [SIZE] [IMAGE]   (defaults 256 and 512)
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

import numpy

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
build = os.environ.get("ISOINK_BUILD_DIR", os.path.join(root, "build"))
sys.path.insert(0, os.path.join(build, "python"))
import isoink  # noqa: E402  (the module built beside the binary)

size = int(sys.argv[1]) if len(sys.argv) > 1 else 256
image = int(sys.argv[2]) if len(sys.argv) > 2 else 512
binary = os.path.join(build, "isoink")
# (label, first Gy, last Gy, frames): steps of 1 %, 3 % and 10 % of 30 Gy.
sweeps = [("1 %", 30.0, 33.0, 11), ("3 %", 30.0, 33.6, 5), ("10 %", 30.0, 36.0, 3)]


def scene(work, name, first, last, frames, mode, texture=True):
    doc = json.load(open(os.path.join(root, "data", "scenes", "demo.json")))
    for v in doc["volumes"].values():
        v["size"] = size
    doc["image"] = {"width": image, "height": image, "samples": 1}
    doc.pop("lines", None)
    if not texture:
        doc["surfaces"][0].pop("texture")
    doc["animation"] = {"frames": frames, "surfaces": [{"isovalue": [first, last]}],
                        "strokes": mode}
    doc["output"] = os.path.join(work, name + "_%02d.png")
    path = os.path.join(work, name + ".json")
    json.dump(doc, open(path, "w"))
    return path


def render(path, work, name):
    report = os.path.join(work, name + ".report.json")
    subprocess.run([binary, "render", path, "--report", report], check=True)
    return json.load(open(report))


def frames_of(work, name, n):
    return [numpy.asarray(isoink.read_image(os.path.join(work, f"{name}_{f:02d}.png")))[..., :3]
            for f in range(n)]


def changed(a, b):
    return float(numpy.mean(numpy.abs(a - b).max(axis=2) > 0.3))


print(f"## Strokes in motion (dose phantom {size}³, 30 Gy isodose, the demo's strokes, "
      f"{image}², 1 sample)")
print()
print("| step | mode | frames | strokes kept per frame (median / worst) | mean shift px | "
      "centres ms | pixels changing (beyond the bare surface's) |")
print("|---|---|---|---|---|---|---|")
with tempfile.TemporaryDirectory() as work:
    for label, first, last, frames in sweeps:
        bare_name = f"bare{frames}"
        render(scene(work, bare_name, first, last, frames, "reseed", texture=False), work,
               bare_name)
        bare = frames_of(work, bare_name, frames)
        for mode in ("carry", "reseed"):
            name = f"{mode}{frames}"
            report = render(scene(work, name, first, last, frames, mode), work, name)
            kept, shift, centres = [], [], []
            for prev, f in zip(report["frames"], report["frames"][1:]):
                s = f["strokes"]
                kept.append(s["persisted"] / prev["strokes"]["count"])
                shift.append(s["mean_shift_px"])
                for st in f["stages"]:
                    if st["name"] == "centres":
                        centres.append(1000 * st["seconds"])
            imgs = frames_of(work, name, frames)
            flicker = [changed(imgs[i - 1], imgs[i]) - changed(bare[i - 1], bare[i])
                       for i in range(1, frames)]
            print(f"| {label} | {mode} | {frames} | {100 * statistics.median(kept):.1f} % / "
                  f"{100 * min(kept):.1f} % | {statistics.median(shift):.2f} | "
                  f"{statistics.median(centres):.1f} | "
                  f"{100 * statistics.median(flicker):.2f} % |")
