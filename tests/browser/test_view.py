"""`isoink view` in a real browser: Debian's headless Chromium through Selenium drives the page as
a user would — drags to orbit, waits for the refined frame, hides a layer, types a bad level,
saves — and the saved scene, rendered by `isoink render`, must give the page's last full frame bit
for bit. ISOINK_BINARY is the CLI, ISOINK_SOURCE_DIR the tree, ISOINK_DATA the shared data."""
import base64
import json
import os
import subprocess
import sys
import time

import pytest

selenium = pytest.importorskip("selenium")
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402

SOURCE = os.environ.get("ISOINK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("ISOINK_BINARY", os.path.join(SOURCE, "build", "isoink"))
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import headless_chromium as headless  # noqa: E402

DATA = os.environ.get("ISOINK_DATA", os.path.join(SOURCE, "..", "shared", "data"))
WAIT = 60  # seconds any one wait may take (a bound, not an expectation)


def chromium(profile):
    if not headless.available():
        pytest.skip("chromium and chromium-driver are not installed (scripts/setup.sh --browser)")
    return headless.headless_chromium(profile)


class Viewer:
    """`isoink view` in the background; its first line on stdout is the URL."""

    def __init__(self, target, tmp, *extra):
        self.save_to = str(tmp / "saved.json")
        self.proc = subprocess.Popen(
            [BINARY, "view", target, "--no-browser", "--port", "0", "--save-to", self.save_to,
             "-q", *extra],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.url = self.proc.stdout.readline().strip()
        assert self.url.startswith("http://127.0.0.1:"), self.proc.stderr.read()

    def close(self):
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        return self.proc.returncode


def open_page(target, tmp, *extra):
    """The viewer of `target` and a browser on its page, once its first full frame is shown."""
    viewer = Viewer(target, tmp, *extra)
    try:
        d = chromium(tmp / "profile")
    except BaseException:
        viewer.close()
        raise
    d.set_script_timeout(WAIT)
    d.get(viewer.url)
    return viewer, d, wait_full(d, 0)


def seq(d):
    v = d.find_element(By.ID, "view").get_attribute("data-seq")
    return int(v) if v else 0


def wait_full(d, after):
    """The refined frame newer than frame `after`; returns its number."""
    WebDriverWait(d, WAIT).until(
        lambda d: seq(d) > after and d.find_element(By.ID, "view").get_attribute("data-state") == "full")
    return seq(d)


def page_png(d):
    """The bytes of the page's last frame, as the server sent them."""
    b64 = d.execute_async_script("""
        const done = arguments[arguments.length - 1];
        const r = new FileReader();
        r.onload = () => done(r.result.split(",")[1]);
        r.readAsDataURL(window.isoinkLast.blob);""")
    return base64.b64decode(b64)


def drag(d, dx, dy, shift=False):
    img = d.find_element(By.ID, "view")
    a = ActionChains(d)
    if shift:
        a.key_down("\ue008")  # shift
    a.click_and_hold(img)
    for _ in range(4):
        a.move_by_offset(dx // 4, dy // 4).pause(0.05)
    a.release()
    if shift:
        a.key_up("\ue008")
    a.perform()


def test_orbit_hide_bad_level_save_and_render_the_same_pixels(tmp_path):
    viewer, d, first = open_page(os.path.join(SOURCE, "data", "scenes", "demo.json"), tmp_path,
                                 "--set", "image.width=320", "--set", "image.height=320",
                                 "--set", "image.samples=2")
    try:
        before = page_png(d)
        # Drag to orbit: drafts while it moves, the refined frame once it rests.
        drag(d, 120, 40)
        orbited = wait_full(d, first)
        after = page_png(d)
        assert after != before
        last = d.execute_script("return window.isoinkLast.info")
        assert last["width"] == 320 and not last["draft"]
        # Only view-dependent stages ran: the strokes were kept.
        kept = {s["name"]: s["reused"] for s in last["stages"] if not s["skipped"]}
        assert kept.get("centres") and kept.get("marching_cubes") and kept.get("load")
        # Hide the first layer: a new full frame, another image.
        d.find_element(By.CSS_SELECTOR, "#layers .layer input[type=checkbox]").click()
        hidden = wait_full(d, orbited)
        assert page_png(d) != after
        d.find_element(By.CSS_SELECTOR, "#layers .layer input[type=checkbox]").click()
        shown = wait_full(d, hidden)
        # Save, then render the saved scene: the page's pixels, bit for bit.
        d.find_element(By.ID, "save").click()
        WebDriverWait(d, WAIT).until(lambda d: d.find_element(By.ID, "saved").text.startswith("saved"))
        png = page_png(d)
        out = tmp_path / "rendered.png"
        subprocess.run([BINARY, "render", viewer.save_to, "-o", str(out), "-q"], check=True)
        assert out.read_bytes() == png, "the saved scene renders other pixels than the page showed"
        saved = json.loads("\n".join(l for l in open(viewer.save_to) if not l.startswith("//")))
        assert "eye" in saved["camera"] and "target" in saved["camera"]
        assert shown > hidden
    finally:
        d.quit()
        viewer.close()


def test_a_plan_folder_its_plane_its_window_and_a_bad_level(tmp_path):
    folder = os.path.join(DATA, "rt_mcsquare_prostate")
    if not os.path.isdir(folder):
        pytest.skip(f"{folder} not found (set ISOINK_DATA to the shared data folder)")
    viewer, d, first = open_page(folder, tmp_path, "--set", "image.width=400",
                                 "--set", "image.height=300", "--set", "image.samples=1")
    try:
        names = [e.text for e in d.find_elements(By.CSS_SELECTOR, "#layers .layer .name")]
        assert "PTV" in names and any("95 %" in n for n in names), names
        image = page_png(d)
        # A level of −5 %: the parser's message on the page, the last good image kept.
        box = d.find_element(By.ID, "levels")
        box.clear()
        box.send_keys("100, -5")
        d.find_element(By.ID, "apply-levels").click()
        err = d.find_element(By.ID, "error")
        WebDriverWait(d, WAIT).until(lambda d: err.is_displayed())
        assert "levels" in err.text, err.text
        assert page_png(d) == image and seq(d) == first
        # The CT plane moved along its normal, then the bone window: new frames.
        slider = d.find_element(By.ID, "plane-offset")
        d.execute_script("arguments[0].value = 20; arguments[0].dispatchEvent(new Event('input'))", slider)
        moved = wait_full(d, first)
        through = d.execute_script("return window.isoinkLast.info.slices[0].through")
        assert through, "the frame's plane"
        d.execute_script("const w = document.getElementById('window'); w.value = 'bone';"
                         "w.dispatchEvent(new Event('change'))")
        wait_full(d, moved)
        assert d.execute_script("return window.isoinkLast.info.slices[0].window") == "bone"
        # The named views: the superior view's plane is axial.
        d.find_element(By.CSS_SELECTOR, "#views button[data-view=superior]").click()
        wait_full(d, seq(d))
        assert d.execute_script("return window.isoinkLast.info.slices[0].orientation") == "axial"
    finally:
        d.quit()
        viewer.close()


def test_two_tabs_and_a_tab_closed_mid_render(tmp_path):
    viewer, d, _ = open_page(os.path.join(SOURCE, "data", "scenes", "demo.json"), tmp_path,
                             "--set", "image.width=256", "--set", "image.height=256")
    try:
        d.switch_to.new_window("tab")
        d.get(viewer.url)
        wait_full(d, 0)
        drag(d, 60, 0)
        d.close()  # mid-render, perhaps
        d.switch_to.window(d.window_handles[0])
        drag(d, -60, 20)
        wait_full(d, seq(d))
        assert viewer.proc.poll() is None, "the server stopped"
    finally:
        d.quit()
        assert viewer.close() in (0, -15)
