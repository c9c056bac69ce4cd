"""A scripted observer for an isoink gauge kit (docs/gauge.md): it opens KIT/index.html in
headless Chromium through Selenium, types its code, and sets every gauge by dragging it as a
person would, to the normal `answer(trial_id, probe_truth)` returns; practice trials it answers
facing the eye. It then presses Save and returns the answers file the page downloaded. The
experimenter's script may read the key (it chooses the answers); the page never does.

Used by tests/browser/test_gauge.py and by docs/gauge.md's worked example:
  /usr/bin/python3 scripts/gauge_observer.py KIT OBSERVER rotate10|random OUT.json"""
import glob
import json
import math
import os
import random
import sys
import tempfile
import time

from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import headless_chromium  # noqa: E402


def rotated(n, degrees, rng):
    """n turned by exactly `degrees` about a random axis perpendicular to it, still facing the
    eye (z ≥ 0.05)."""
    for _ in range(1000):
        a = [rng.gauss(0, 1) for _ in range(3)]
        d = sum(x * y for x, y in zip(a, n))
        a = [x - d * y for x, y in zip(a, n)]  # perpendicular to n
        length = math.sqrt(sum(x * x for x in a))
        if length < 1e-9:
            continue
        a = [x / length for x in a]
        # Rodrigues with the axis ⊥ n: n cos θ + (a × n) sin θ.
        c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
        axn = [a[1] * n[2] - a[2] * n[1], a[2] * n[0] - a[0] * n[2], a[0] * n[1] - a[1] * n[0]]
        out = [c * x + s * y for x, y in zip(n, axn)]
        if out[2] >= 0.05:
            return out
    raise RuntimeError("no rotation keeps the normal facing the eye")


def uniform_hemisphere(rng):
    z, phi = rng.random(), 2 * math.pi * rng.random()
    r = math.sqrt(max(0.0, 1 - z * z))
    return [r * math.cos(phi), r * math.sin(phi), z]


def run(driver, kit, observer, answer, timeout=60):
    """Every trial of the kit through the page; returns the downloaded answers (a dict)."""
    downloads = tempfile.mkdtemp(prefix="gauge-downloads-")
    driver.execute_cdp_cmd("Page.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": downloads})
    key = json.load(open(os.path.join(kit, "key.json")))
    truth = {t["id"]: t for t in key["trials"]}
    driver.get("file://" + os.path.abspath(os.path.join(kit, "index.html")))
    driver.find_element(By.ID, "observer").send_keys(observer)
    driver.find_element(By.ID, "start").click()
    canvas = driver.find_element(By.ID, "stage")
    nxt = driver.find_element(By.ID, "next")
    wait = WebDriverWait(driver, timeout, poll_frequency=0.02)
    # What a person would see of each trial, read in one round trip: which trial, whether it is
    # practice, where the gauge is, how far a drag lays it edge-on.
    state = """const c = document.getElementById('stage'), r = c.getBoundingClientRect();
        return {done: !document.getElementById('done').hidden, trial: c.dataset.trial,
                practice: document.getElementById('phase').textContent === 'Practice',
                cx: +c.dataset.cx, cy: +c.dataset.cy, radius: +c.dataset.dragRadius,
                w: r.width, h: r.height, scale: r.width / c.width};"""
    count = 0
    while True:
        s = driver.execute_script(state)
        if s["done"]:
            break
        n = [0.0, 0.0, 1.0] if s["practice"] else answer(s["trial"], truth[s["trial"]])
        # Selenium 4 offsets are from the element's centre, in CSS pixels; the page gives the
        # gauge's centre in canvas pixels (the canvas may be shown scaled to fit the window) and
        # the drag radius in CSS pixels.
        k = s["scale"]
        ox, oy = k * s["cx"] - s["w"] / 2, k * s["cy"] - s["h"] / 2
        tx, ty = ox + s["radius"] * n[0], oy - s["radius"] * n[1]
        ActionChains(driver, duration=10).move_to_element_with_offset(canvas, round(ox), round(oy)) \
            .click_and_hold().move_to_element_with_offset(canvas, round(tx), round(ty)) \
            .release().perform()
        wait.until(lambda d: nxt.is_enabled())
        # Next by the button, or (every other trial) by Enter while the button has the focus: a
        # key that also clicked it would skip a trial.
        step = nxt.click if count % 2 == 0 else (
            lambda: ActionChains(driver).send_keys(Keys.ENTER).perform())
        step()
        if s["practice"]:  # the feedback, then on
            step()
        count += 1
    driver.find_element(By.ID, "save").click()
    deadline = time.time() + timeout
    while time.time() < deadline:
        files = [f for f in glob.glob(os.path.join(downloads, "*.json"))]
        if files:
            with open(files[0]) as f:
                return json.load(f)
        time.sleep(0.1)
    raise TimeoutError("the page's answers file did not arrive in " + downloads)


def answering(kind, seed):
    """rotate10: the truth turned 10° about an axis chosen per probe and texture (so repeats agree);
    random: a uniform normal on the hemisphere facing the eye."""
    rng = random.Random(seed)
    if kind == "random":
        return lambda trial, t: uniform_hemisphere(rng)
    if kind == "rotate10":
        return lambda trial, t: rotated(
            t["normal_view"], 10.0, random.Random(f"{seed}|{t['probe']}|{t['texture']}|{t['view']}"))
    raise ValueError(kind)


def main():
    kit, observer, kind, out = sys.argv[1:5]
    d = headless_chromium.headless_chromium(tempfile.mkdtemp(prefix="gauge-profile-"))
    try:
        answers = run(d, kit, observer, answering(kind, 1))
    finally:
        d.quit()
    with open(out, "w") as f:
        json.dump(answers, f, indent=1)


if __name__ == "__main__":
    main()
