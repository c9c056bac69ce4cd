"""The gauge study's page in a real browser: Debian's headless Chromium through Selenium drives
KIT/index.html as a scripted observer (scripts/gauge_observer.py) who drags every gauge to the
true normal turned by exactly 10° (about an axis perpendicular to it, chosen per probe and
texture), and as one who answers at random; `isoink gauge score` must recover 10° within 0.5°
for every texture and the chance level the key implies for the random observer, and the page
must have loaded nothing but its images. ISOINK_BINARY is the CLI, ISOINK_SOURCE_DIR the tree."""
import json
import math
import os
import subprocess
import sys

import pytest

pytest.importorskip("selenium")

SOURCE = os.environ.get("ISOINK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("ISOINK_BINARY", os.path.join(SOURCE, "build", "isoink"))
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import gauge_observer  # noqa: E402
import headless_chromium as headless  # noqa: E402

TEXTURES = ["strokes", "spots", "contours", "none"]  # figure 3's, and the plain surface


@pytest.fixture(scope="module")
def kit(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gauge") / "kit"
    subprocess.run([BINARY, "gauge", "make", os.path.join(SOURCE, "data/scenes/fig3_strokes.json"),
                    "-o", str(folder), "--textures", ",".join(TEXTURES), "--probes", "8",
                    "--repeats", "2", "--practice", "2", "--set", "image.width=384",
                    "--set", "image.height=384", "--set", "image.samples=2", "-q"], check=True)
    return folder


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if not headless.available():
        pytest.skip("chromium and chromium-driver are not installed (scripts/setup.sh --browser)")
    # A window lower than the stage (384 px images on a 624 px canvas): the page scales it to
    # fit, and the observer drags on what it sees.
    d = headless.headless_chromium(tmp_path_factory.mktemp("profile"), width=1000, height=700,
                                   network_log=True)
    yield d
    d.quit()


def score(kit, answers, tmp_path):
    files = []
    for a in answers:
        path = tmp_path / f"answers-{a['observer']}.json"
        path.write_text(json.dumps(a))
        files.append(str(path))
    subprocess.run([BINARY, "gauge", "score", str(kit), *files, "-o", str(tmp_path / "report"),
                    "-q"], check=True)
    return json.loads((tmp_path / "report" / "score.json").read_text())


def test_a_scripted_observer_10_degrees_off_scores_10_degrees(kit, browser, tmp_path):
    key = json.loads((kit / "key.json").read_text())
    headless.requested_urls(browser)  # what came before
    answers = gauge_observer.run(browser, str(kit), "ten", gauge_observer.answering("rotate10", 5))
    assert answers["kit"] == key["kit"] and answers["observer"] == "ten"
    assert len(answers["answers"]) == len(key["trials"])
    assert all(a["ms"] > 0 for a in answers["answers"])
    # Every file the page fetched: itself and the stimuli — never the key (Chromium's own
    # chrome:// pages, its download shelf's, are not the page's).
    loaded = [u for u in headless.requested_urls(browser) if u.startswith("file://")]
    assert sum(u.endswith("/index.html") for u in loaded) == 1, loaded
    assert sorted(u for u in loaded if "/stimuli/" in u) == sorted(
        "file://" + str(kit / "stimuli" / f"scene_{t}.png") for t in TEXTURES), loaded
    assert len(loaded) == 1 + len(TEXTURES), loaded
    s = score(kit, [answers], tmp_path)
    for t in TEXTURES:
        x = s["textures"][t]
        assert x["n"] == len(key["trials"]) // len(TEXTURES)
        assert abs(x["mean_deg"] - 10.0) < 0.5, (t, x)
        # Repeats set by one rule agree, up to the pointer's whole pixels.
        assert x["consistency_deg"] < 1.5, (t, x)
    assert abs(s["mean_deg"] - 10.0) < 0.5


def test_an_observer_answering_at_random_scores_the_chance_level(kit, browser, tmp_path):
    first = gauge_observer.run(browser, str(kit), "ten", gauge_observer.answering("rotate10", 5))
    answers = gauge_observer.run(browser, str(kit), "chance", gauge_observer.answering("random", 8))
    # Each observer sees the trials in an order of their own.
    assert [a["id"] for a in answers["answers"]] != [a["id"] for a in first["answers"]]
    s = score(kit, [answers], tmp_path)
    errors = [t["error_deg"] for t in s["trials"]]
    n = len(errors)
    m = sum(errors) / n
    sd = math.sqrt(sum((e - m) ** 2 for e in errors) / (n - 1))
    assert abs(m - s["chance_mean_deg"]) < 3.3 * sd / math.sqrt(n), (m, s["chance_mean_deg"], sd)
    assert s["chance_mean_deg"] > 50.0
