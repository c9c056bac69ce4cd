"""The Python module against analytic truth and against the command line (run by CTest:
PYTHONPATH holds build/python, ISOINK_BINARY the CLI, ISOINK_SOURCE_DIR the tree)."""
import _thread
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import isoink

SOURCE = os.environ.get("ISOINK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("ISOINK_BINARY", os.path.join(SOURCE, "build", "isoink"))


def sphere(n=64, radius=20.0, dtype=np.float32):
    """radius − |x − c| on an n³ grid of 1 mm, C order [z, y, x]."""
    c = (n - 1) / 2.0
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float64)
    return (radius - np.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2)).astype(dtype)


def test_a_numpy_sphere_projects_to_its_analytic_disc():
    radius, height_mm, pixels = 20.0, 64.0, 256
    vol = isoink.Volume(sphere(radius=radius), spacing=(1, 1, 1))
    scene = {
        "surfaces": [{"volume": "s", "isovalue": 0.0}],
        "camera": {"projection": "orthographic", "height_mm": height_mm},
        "image": {"width": pixels, "height": pixels, "samples": 4, "background": [0, 0, 0, 0]},
    }
    rgba = isoink.render(scene, {"s": vol})
    assert rgba.shape == (pixels, pixels, 4) and rgba.dtype == np.float32
    assert np.isfinite(rgba).all()
    # The disc's area (alpha summed over pixels, antialiased edges included) gives its radius.
    mm_per_pixel = height_mm / pixels
    measured = np.sqrt(rgba[..., 3].sum() / np.pi) * mm_per_pixel
    assert abs(measured - radius) < 0.5 * mm_per_pixel, measured


def test_the_sphere_silhouette_is_its_great_circle():
    radius = 20.0
    vol = isoink.Volume(sphere(radius=radius))
    scene = {
        "surfaces": [{"volume": "s", "isovalue": 0.0}],
        "lines": {"contours": True},
        "camera": {"projection": "orthographic", "orbit": {"azimuth_deg": 30, "elevation_deg": 20}},
        "image": {"width": 128, "height": 128},
    }
    out = isoink.lines(scene, {"s": vol})
    seg = out["segments"]
    assert seg.ndim == 3 and seg.shape[1:] == (2, 3) and len(seg) > 50
    assert set(out["type"]) == {"contour"}
    p = seg.reshape(-1, 3) - 31.5
    # On the sphere, and on the plane through its centre normal to the view (orthographic).
    assert np.abs(np.linalg.norm(p, axis=1) - radius).max() < 0.15
    normal = np.linalg.svd(p, full_matrices=False)[2][-1]
    assert np.abs(p @ normal).max() < 0.3


def test_the_demo_renders_the_same_pixels_as_the_command_line(tmp_path):
    demo = os.path.join(SOURCE, "data", "scenes", "demo.json")
    with open(demo) as f:
        scene = json.load(f)
    scene["image"].update({"width": 160, "height": 120})
    scene.pop("output", None)
    path = tmp_path / "demo.json"
    path.write_text(json.dumps(scene))
    exr = tmp_path / "demo.exr"
    subprocess.run([BINARY, "render", str(path), "-o", str(exr), "-q"], check=True)
    cli = isoink.read_image(str(exr))
    ours = isoink.render(scene, depth=True)
    assert cli.shape[:2] == (120, 160)
    np.testing.assert_array_equal(ours["rgba"], cli[..., :4])
    # At any thread count.
    np.testing.assert_array_equal(isoink.render(scene, threads=1), ours["rgba"])


def test_a_wrong_key_raises_with_its_path():
    vol = isoink.Volume(sphere(n=16, radius=5))
    with pytest.raises(isoink.InputError, match=r"surfaces\[0\].*colour"):
        isoink.render({"surfaces": [{"volume": "s", "isovalue": 0, "colour": [1, 0, 0]}]},
                      {"s": vol})
    with pytest.raises(isoink.InputError, match="volume"):
        isoink.render({"surfaces": [{"volume": "missing", "isovalue": 0}]}, {"s": vol})
    with pytest.raises(TypeError, match="isoink.Volume"):
        isoink.render({"surfaces": [{"volume": "s", "isovalue": 0}]}, {"s": np.zeros((4, 4, 4))})
    # json.dumps would write NaN, which is not JSON: the key is named instead of a syntax error.
    with pytest.raises(isoink.InputError, match=r"surfaces\[0\]\.isovalue: expected a finite"):
        isoink.render({"surfaces": [{"volume": "s", "isovalue": float("nan")}]}, {"s": vol})
    with pytest.raises(isoink.InputError, match=r"camera\.orbit\.azimuth_deg: expected a finite"):
        isoink.render({"surfaces": [{"volume": "s", "isovalue": 0}],
                       "camera": {"orbit": {"azimuth_deg": float("inf")}}}, {"s": vol})


def test_layouts_share_or_copy_as_documented():
    a = sphere(n=24, radius=8)
    v = isoink.Volume(a)
    assert v.dims == (24, 24, 24) and v.dtype == "float32"
    assert np.shares_memory(v.array, a)  # C order: shared
    f = np.asfortranarray(np.zeros((5, 6, 7), np.uint16))
    vf = isoink.Volume(f)
    assert vf.dims == (5, 6, 7)  # Fortran order is array[x, y, z]
    assert np.shares_memory(vf.array, f)
    strided = a[:, :, ::2]
    vs = isoink.Volume(strided)  # neither order: copied
    assert vs.dims == (12, 24, 24)
    assert not np.shares_memory(vs.array, a)
    np.testing.assert_array_equal(vs.array, strided)
    # Another byte order, unaligned samples: copied into native ones, the same values.
    big = a.astype(">f4")
    np.testing.assert_array_equal(isoink.Volume(big).array, a)
    raw = np.zeros(24 * 24 * 24 * 4 + 1, np.uint8)
    unaligned = np.frombuffer(raw.data, dtype=np.float32, count=24 ** 3, offset=1).reshape(24, 24, 24)
    unaligned_copy = unaligned.copy()
    np.testing.assert_array_equal(isoink.Volume(unaligned).array, unaligned_copy)
    # A read-only array is shared as it is.
    frozen = a.copy()
    frozen.flags.writeable = False
    assert np.shares_memory(isoink.Volume(frozen).array, frozen)
    assert not isoink.Volume(frozen).array.flags.writeable
    for bad in (np.zeros((4, 4, 4), np.complex64), np.zeros((4, 4, 4), bool),
                np.zeros((4, 4, 4), np.int64)):
        with pytest.raises(TypeError, match="dtype"):
            isoink.Volume(bad)
    with pytest.raises(ValueError, match="3-D"):
        isoink.Volume(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="spacing"):
        isoink.Volume(a, spacing=(1, 0, 1))


def test_nan_samples_are_refused_or_replaced_in_a_copy():
    a = sphere(n=20, radius=6)
    a[3, 4, 5] = np.nan
    v = isoink.Volume(a)
    scene = {"surfaces": [{"volume": "s", "isovalue": 0}], "image": {"width": 32, "height": 32}}
    with pytest.raises(isoink.InputError, match="NaN|non-finite"):
        isoink.render(scene, {"s": v})
    scene["volumes"] = {"s": {"nan": -10}}
    rgba = isoink.render(scene, {"s": v})
    assert np.isfinite(rgba).all()
    assert np.isnan(a[3, 4, 5])  # the caller's array is not written


def test_load_reads_what_the_command_line_reads(tmp_path):
    path = tmp_path / "s.nrrd"
    subprocess.run([BINARY, "phantom", "sphere", "-p", "size=20", "-o", str(path)], check=True,
                   stdout=subprocess.DEVNULL)
    v = isoink.load(str(path))
    assert v.dims == (20, 20, 20)
    info = subprocess.run([BINARY, "info", str(path)], check=True, capture_output=True,
                          text=True).stdout
    assert "20" in info
    assert float(v.array.max()) > 0 > float(v.array.min())
    with pytest.raises(isoink.InputError, match="nope.nrrd"):
        isoink.load(str(tmp_path / "nope.nrrd"))


def test_real_dicom_loads_when_the_shared_data_is_there():
    data = os.environ.get("ISOINK_DATA", os.path.join(SOURCE, "..", "shared", "data"))
    dose = os.path.join(data, "rt_mcsquare_prostate", "Dose.dcm")
    if not os.path.exists(dose):
        pytest.skip(f"{dose} not found (set ISOINK_DATA to the shared data folder)")
    v = isoink.load(dose)
    assert min(v.dims) > 10 and v.array.max() > 0


def test_ctrl_c_interrupts_a_long_render():
    vol = isoink.Volume(sphere(n=96, radius=30))
    scene = {"surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.5},
                          {"volume": "s", "isovalue": 10}],
             "image": {"width": 2048, "height": 2048, "samples": 64}}
    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        isoink.render(scene, {"s": vol})
    assert time.monotonic() - start < 10.0


def test_ctrl_c_interrupts_the_line_stages_too():
    # Brute-force contours and suggestive contours with visibility on a busy 224³ field: seconds
    # of line work and no raycast, so only checks inside the line stages can stop it early.
    n = 224
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float32)
    field = (np.sin(x / 5.0) * np.cos(y / 6.0) + 0.7 * np.sin(z / 4.0) - 0.2).astype(np.float32)
    vol = isoink.Volume(field)
    scene = {"surfaces": [{"volume": "s", "isovalue": 0, "opacity": 0.5}],
             "lines": {"surfaces": [0], "suggestive": True, "seeding": "brute_force",
                       "visibility_stride": 1},
             "image": {"width": 800, "height": 800, "samples": 1}}
    start = time.monotonic()
    whole = isoink.lines(scene, {"s": vol})
    full = time.monotonic() - start
    assert len(whole["segments"]) > 10000 and full > 1.5, "the work must outlast the interrupt"
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        isoink.lines(scene, {"s": vol})
    stopped = time.monotonic() - start
    assert stopped < 0.3 + 0.5 * (full - 0.3), f"stopped after {stopped:.2f} s of {full:.2f} s"


def test_the_render_releases_the_interpreter():
    vol = isoink.Volume(sphere(n=64, radius=20))
    scene = {"surfaces": [{"volume": "s", "isovalue": 0}],
             "image": {"width": 512, "height": 512, "samples": 8}}
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    isoink.render(scene, {"s": vol})
    done.set()
    t.join()
    assert ticks > 10


def shared_plan(name):
    """A plan folder of the shared data (ISOINK_DATA), or the test skips saying so."""
    data = os.environ.get("ISOINK_DATA", os.path.join(SOURCE, "..", "shared", "data"))
    folder = os.path.join(data, name)
    if not os.path.isdir(folder):
        pytest.skip(f"{folder} not found (set ISOINK_DATA to the shared data folder)")
    return folder


def test_the_figure_of_a_real_plan_is_the_command_lines(tmp_path):
    folder = shared_plan("rt_mcsquare_prostate")
    exr = tmp_path / "fig.exr"
    subprocess.run([BINARY, "figure", folder, "-o", str(exr), "--width", "200", "--height", "150",
                    "--samples", "1", "-q"], check=True)
    ours = isoink.figure(folder, width=200, height=150, samples=1)
    assert ours.shape == (150, 200, 4)
    np.testing.assert_array_equal(ours, isoink.read_image(str(exr))[..., :4])
    # --stroke-level: the same figure either way; 0 (plain shells) differs from the default.
    plain = tmp_path / "plain.exr"
    subprocess.run([BINARY, "figure", folder, "-o", str(plain), "--width", "200", "--height",
                    "150", "--samples", "1", "--stroke-level", "0", "-q"], check=True)
    shells = isoink.figure(folder, width=200, height=150, samples=1, stroke_level=0)
    np.testing.assert_array_equal(shells, isoink.read_image(str(plain))[..., :4])
    assert not np.array_equal(shells, ours)
    # views: a sheet of them on one page, the command line's --views.
    sheet = tmp_path / "sheet.exr"
    subprocess.run([BINARY, "figure", folder, "-o", str(sheet), "--width", "480", "--height",
                    "300", "--samples", "1", "--views", "anterior,left", "-q"], check=True)
    page = isoink.figure(folder, views=["anterior", "left"], width=480, height=300, samples=1)
    assert page.shape == (300, 480, 4)
    np.testing.assert_array_equal(page, isoink.read_image(str(sheet))[..., :4])
    with pytest.raises(isoink.InputError, match="sheet"):
        isoink.lines({"surfaces": [{"volume": "s", "isovalue": 0}],
                      "camera": {"projection": "orthographic"},
                      "lines": {"contours": True}, "sheet": {"views": ["anterior"]}},
                     {"s": isoink.Volume(sphere(n=16, radius=5))})
    ct = isoink.load(os.path.join(folder, "CT"))  # a CT folder, as `isoink render --volume`
    assert ct.dims[2] == len([f for f in os.listdir(os.path.join(folder, "CT"))
                              if f.endswith(".dcm")])
    assert ct.array.min() < -500 < 500 < ct.array.max()  # air and bone, in HU


def test_dvh_of_a_plan_folder_is_the_command_lines(tmp_path):
    folder = shared_plan("rt_mcsquare_prostate")
    out = tmp_path / "d.json"
    subprocess.run([BINARY, "dvh", folder, "--rois", "PTV,Rectum", "--json", str(out), "-q"],
                   check=True)
    cli = json.load(open(out))
    ours = isoink.dvh(folder, rois=["PTV", "Rectum"])
    assert [r["name"] for r in ours["rois"]] == ["PTV", "Rectum"]
    assert ours["prescription_gy"] == cli["prescription_gy"] == 76.0
    assert ours["warnings"] == cli["warnings"]
    for a, b in zip(ours["rois"], cli["rois"]):
        for key in ("volume_cc", "mean_gy", "D98_gy", "D95_gy", "D50_gy", "D2_gy", "V95_pct"):
            assert a[key] == b[key], key
        # The curve: 100 % at 0 Gy, falling, as arrays of one length.
        assert a["dose_gy"].shape == a["volume_pct"].shape and a["dose_gy"][0] == 0.0
        assert a["volume_pct"][0] == pytest.approx(100.0)
        assert np.all(np.diff(a["volume_pct"]) <= 1e-9)
    ptv = ours["rois"][0]
    assert 0.0 < ptv["paddick_ci"] <= 1.0
    with pytest.raises(isoink.InputError, match="NoSuchRoi"):
        isoink.dvh(folder, rois=["NoSuchRoi"])
