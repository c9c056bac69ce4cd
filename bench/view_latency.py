#!/usr/bin/python3
"""`isoink view` latency in a real browser (headless Chromium through Selenium), for the demo
scene and the shared prostate figure: from a drag event on the page to the first new frame shown
(a draft: a quarter of the size, one sample, JPEG) and from the release to the refined frame (the
scene's size and samples, PNG), medians over REPS drags, with where the time goes (the frame's
stages and encode time, as the server reports them). Then the two encodings side by side over
HTTP, alternating: round trip, encode and bytes for drafts and full frames as PNG and as JPEG.

Usage: bench/view_latency.py [ISOINK] [REPS]   (scripts/setup.sh --browser; $ISOINK_DATA)"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

from selenium.webdriver.support.ui import WebDriverWait

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from headless_chromium import headless_chromium  # noqa: E402
BINARY = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "isoink")
REPS = int(sys.argv[2]) if len(sys.argv) > 2 else 7
DATA = os.environ.get("ISOINK_DATA", os.path.join(ROOT, "..", "shared", "data"))


def browser(profile):
    return headless_chromium(profile, 1600, 1200)


def last(d):
    return d.execute_script("const l = window.isoinkLast; return l ? "
                            "{seq: l.seq, draft: l.draft, shownAt: l.shownAt, info: l.info} : null")


def wait_for(d, pred):
    WebDriverWait(d, 120, poll_frequency=0.005).until(lambda d: pred(last(d)))
    return last(d)


# One drag step and the release, dispatched as the browser would, with the page's clock read at
# the event.
MOVE = """
const v = document.getElementById('view'), r = v.getBoundingClientRect();
const x = r.left + r.width / 2, y = r.top + r.height / 2, dx = arguments[0];
v.dispatchEvent(new PointerEvent('pointerdown', {clientX: x, clientY: y, pointerId: 1, bubbles: true}));
const t = performance.now();
v.dispatchEvent(new PointerEvent('pointermove', {clientX: x + dx, clientY: y, pointerId: 1, bubbles: true}));
return t;"""
UP = """
const v = document.getElementById('view');
const t = performance.now();
v.dispatchEvent(new PointerEvent('pointerup', {pointerId: 1, bubbles: true}));
return t;"""


def stages(info):
    keep = {s["name"]: s["seconds"] for s in info["stages"] if not s["skipped"] and not s["reused"]}
    return keep


def drags(name, target, *extra):
    tmp = tempfile.mkdtemp()
    proc = subprocess.Popen([BINARY, "view", target, "--no-browser", "-q", *extra],
                            stdout=subprocess.PIPE, text=True)
    url = proc.stdout.readline().strip()
    d = browser(os.path.join(tmp, "profile"))
    try:
        d.get(url)
        first = wait_for(d, lambda l: l and not l["draft"])
        w, h = first["info"]["width"], first["info"]["height"]
        first_ms, refined_ms, draft_parts, full_parts = [], [], [], []
        for i in range(REPS):
            before = last(d)["seq"]
            t_move = d.execute_script(MOVE, 30 if i % 2 == 0 else -30)
            draft = wait_for(d, lambda l: l["seq"] > before and l["draft"])
            first_ms.append(draft["shownAt"] - t_move)
            draft_parts.append(draft["info"])
            t_up = d.execute_script(UP)
            full = wait_for(d, lambda l: l["seq"] > draft["seq"] and not l["draft"])
            refined_ms.append(full["shownAt"] - t_up)
            full_parts.append(full["info"])
        med = statistics.median
        print(f"| {name} | {w}×{h} | {med(first_ms):.0f} | {med(refined_ms):.0f} | "
              f"{where(draft_parts)} | {where(full_parts)} |")
        return url
    finally:
        d.quit()
        proc.terminate()
        proc.wait(10)


def where(infos):
    """Median ms per stage that ran (not reused), and the encode."""
    parts = {}
    for info in infos:
        for k, v in stages(info).items():
            parts.setdefault(k, []).append(1000 * v)
        parts.setdefault("encode", []).append(1000 * info["encode_seconds"])
        # What the server spent outside the stages: parsing the scene, resolving its facts.
        parts.setdefault("parse", []).append(
            1000 * (info["server_seconds"] - info["render_seconds"] - info["encode_seconds"]))
        parts.setdefault("render (all)", []).append(1000 * info["render_seconds"])
    top = sorted(((statistics.median(v), k) for k, v in parts.items()), reverse=True)[:5]
    return ", ".join(f"{k} {m:.0f}" for m, k in top if m >= 1)


def encodings(target, *extra):
    proc = subprocess.Popen([BINARY, "view", target, "--no-browser", "-q", *extra],
                            stdout=subprocess.PIPE, text=True)
    url = proc.stdout.readline().strip()
    base, token = url.split("/?t=")
    try:
        scene = json.load(urllib.request.urlopen(f"{base}/api/scene?t={token}"))["scene"]

        def frame(draft, fmt):
            body = json.dumps({"scene": scene, "draft": draft, "client": "bench",
                               "format": fmt}).encode()
            req = urllib.request.Request(f"{base}/api/frame?t={token}", data=body,
                                         headers={"Content-Type": "application/json"})
            t = time.perf_counter()
            with urllib.request.urlopen(req) as r:
                data = r.read()
                info = json.loads(r.headers["X-Isoink-Info"])
            return time.perf_counter() - t, info["encode_seconds"], len(data), info

        frame(False, "png")  # load and build once
        for draft in (True, False):
            rows = {"png": [], "jpeg": []}
            for _ in range(REPS):
                for fmt in ("png", "jpeg"):
                    rows[fmt].append(frame(draft, fmt))
            for fmt, rs in rows.items():
                info = rs[0][3]
                print(f"| {'draft' if draft else 'full'} {info['width']}×{info['height']} | {fmt} | "
                      f"{1000 * statistics.median(r[0] for r in rs):.0f} | "
                      f"{1000 * statistics.median(r[1] for r in rs):.1f} | "
                      f"{statistics.median(r[2] for r in rs) / 1024:.0f} |")
    finally:
        proc.terminate()
        proc.wait(10)


def main():
    demo = os.path.join(ROOT, "data", "scenes", "demo.json")
    prostate = os.path.join(DATA, "rt_mcsquare_prostate")
    print(f"Drag to frame, {REPS} drags each (ms, medians; the page's clock from the event to the "
          "image shown):\n")
    print("| scene | frame | drag → first frame | release → refined frame | draft: where (ms) | "
          "refined: where (ms) |")
    print("|---|---|---|---|---|---|")
    drags("demo", demo)
    if os.path.isdir(prostate):
        drags("prostate figure", prostate)
    else:
        print(f"(the prostate figure skipped: {prostate} not found; set ISOINK_DATA)")
    print("\nPNG against JPEG over HTTP, the demo scene, alternating (ms and KiB, medians):\n")
    print("| frame | encoding | round trip | encode | bytes (KiB) |")
    print("|---|---|---|---|---|")
    encodings(demo)


if __name__ == "__main__":
    main()
