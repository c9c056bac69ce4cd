#!/usr/bin/python3
"""Dose–volume histograms of a plan with known answers, isoink against Debian's two peers run on
the same files side by side: dicompyler-core (python3-dicompylercore: as it comes, and with its
in-plane interpolation and segments between planes) and `plastimatch dvh`. The plan
(build/bench/isoink_bench_dvh_phantom): a spherical PTV in a radially falling dose and an organ
beside it in the gradient, the dose on 1, 2 and 3 mm grids, the contours on 2, 3 and 5 mm planes.
Errors are against the stored dose's exact DVH over the true spheres (its trilinear interpolant,
brute force on a 0.2 mm lattice); the analytic dose's is printed beside it. Prints Markdown.

Usage: bench/dvh_vs_peers.py [BUILD_DIR]   (scripts/setup.sh --bench installs the peers)"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
BUILD = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build")
ISOINK = os.path.join(BUILD, "isoink")
PHANTOM = os.path.join(BUILD, "bench", "isoink_bench_dvh_phantom")
KEYS = ["D95_gy", "D50_gy", "D2_gy", "mean_gy"]


def timed(f):
    t = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t


def run_isoink(folder):
    out = os.path.join(folder, "isoink.json")
    subprocess.run([ISOINK, "dvh", folder, "--json", out, "-q"], check=True)
    return {r["name"]: r for r in json.load(open(out))["rois"]}


def run_dicompyler(folder, rx, spacing, interpolate):
    from dicompylercore import dvhcalc
    out = {}
    for number, name in ((1, "PTV"), (2, "OAR")):
        kw = {}
        if interpolate:
            kw = {"interpolation_resolution": spacing / 4.0,
                  "interpolation_segments_between_planes": 2}
        d = dvhcalc.get_dvh(os.path.join(folder, "RS.dcm"), os.path.join(folder, "RD.dcm"), number,
                            **kw)
        out[name] = {"volume_cc": float(d.volume), "mean_gy": float(d.mean),
                     "D95_gy": float(d.statistic("D95").value),
                     "D50_gy": float(d.statistic("D50").value),
                     "D2_gy": float(d.statistic("D2").value),
                     "V95_pct": float(d.relative_volume.statistic(f"V{0.95 * rx}Gy").value)}
    return out


def run_plastimatch(folder, rx, spacing):
    bin_gy = 0.01
    out = {}
    path = os.path.join(folder, "plastimatch.csv")
    subprocess.run(["plastimatch", "dvh", "--input", folder, "--output-csv", path,
                    "--bin-width", str(bin_gy), "--num-bins", "7000"],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    table = list(csv.reader(open(path)))
    head, rows = table[0], [[float(x) for x in r] for r in table[1:]]
    for c, name in enumerate(head[1:], 1):
        gy = [r[0] for r in rows]
        cum = [r[c] for r in rows]  # fraction receiving at least each dose

        def d_at(x):
            for i in range(len(cum) - 1):
                if cum[i] >= x > cum[i + 1]:
                    return gy[i] + (cum[i] - x) / (cum[i] - cum[i + 1]) * bin_gy
            return gy[-1]

        def v_at(d):
            i = min(int(d / bin_gy), len(cum) - 2)
            return 100.0 * (cum[i] + (d / bin_gy - i) * (cum[i + 1] - cum[i]))

        mean = sum((cum[i] - cum[i + 1]) * (gy[i] + bin_gy / 2) for i in range(len(cum) - 1))
        # Its CSV gives relative volumes only (its voxel counts are of the dose grid's voxels).
        out[name] = {"volume_cc": None, "mean_gy": mean,
                     "D95_gy": d_at(0.95), "D50_gy": d_at(0.50), "D2_gy": d_at(0.02),
                     "V95_pct": v_at(0.95 * rx)}
    return out


def main():
    print("Errors against the stored dose's exact DVH (% of the true value; V95 in percentage "
          "points; volume against 4/3 πr³), and seconds for both ROIs:\n")
    print("| dose grid | planes | tool | PTV volume | PTV D95 | PTV D50 | PTV D2 | PTV mean | "
          "PTV V95 | OAR volume | OAR D50 | OAR mean | s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    summary = {}
    for dose_mm in (1.0, 2.0, 3.0):
        for plane_mm in (2.0, 3.0, 5.0):
            folder = tempfile.mkdtemp(prefix="dvh_")
            subprocess.run([PHANTOM, folder, str(dose_mm), str(plane_mm)], check=True)
            truth = {r["name"]: r for r in json.load(open(os.path.join(folder, "truth.json")))["rois"]}
            rx = 50.0
            tools = [("isoink", lambda: run_isoink(folder)),
                     ("dicompyler-core", lambda: run_dicompyler(folder, rx, dose_mm, False)),
                     ("dicompyler-core, interpolated", lambda: run_dicompyler(folder, rx, dose_mm, True)),
                     ("plastimatch", lambda: run_plastimatch(folder, rx, dose_mm))]
            for name, f in tools:
                try:
                    got, secs = timed(f)
                except Exception as e:  # a peer that fails is reported, not fatal
                    print(f"| {dose_mm:g} mm | {plane_mm:g} mm | {name} | failed: {e} |")
                    continue
                cells = []
                worst = 0.0
                for roi, keys in (("PTV", ["volume_cc"] + KEYS + ["V95_pct"]),
                                  ("OAR", ["volume_cc", "D50_gy", "mean_gy"])):
                    t, g = truth[roi], got[roi]
                    for k in keys:
                        if g[k] is None:
                            cells.append("n/a")
                            continue
                        if k == "volume_cc":
                            e = 100.0 * (g[k] - t["volume_cc"]) / t["volume_cc"]
                        elif k == "V95_pct":
                            e = g[k] - t["stored"][k]
                        else:
                            e = 100.0 * (g[k] - t["stored"][k]) / t["stored"][k]
                        if k != "volume_cc" and k != "V95_pct":
                            worst = max(worst, abs(e))
                        cells.append(f"{e:+.2f}")
                summary.setdefault(name, []).append(worst)
                print(f"| {dose_mm:g} mm | {plane_mm:g} mm | {name} | " + " | ".join(cells) +
                      f" | {secs:.2f} |")
    print("\nWorst |error| of the D and mean values over every grid and plane spacing (%):\n")
    print("| tool | worst | median of the per-plan worst |")
    print("|---|---|---|")
    for name, w in summary.items():
        w = sorted(w)
        print(f"| {name} | {w[-1]:.2f} | {w[len(w) // 2]:.2f} |")


def shared_plans():
    """Whole plans: every ROI with contours, each tool's wall time (median of 3)."""
    data = os.environ.get("ISOINK_DATA", os.path.join(ROOT, "..", "shared", "data"))
    plans = [("rt_mcsquare_prostate", "RTstructs.dcm", "Dose.dcm"),
             ("rt_aptg_proton_waterphantom", None, None)]
    print("\nWhole shared plans, every ROI with contours (seconds, median of 3):\n")
    print("| plan | ROIs | isoink dvh | dicompyler-core | plastimatch dvh |")
    print("|---|---|---|---|---|")
    from dicompylercore import dicomparser, dvhcalc
    for name, rs, rd in plans:
        folder = os.path.join(data, name)
        if not os.path.isdir(folder):
            print(f"| {name} | skipped: {folder} not found (set ISOINK_DATA) |")
            continue
        files = sorted(os.listdir(folder))
        rs = rs or next(f for f in files if f.startswith("RS"))
        rd = rd or next(f for f in files if f.startswith("RD"))
        rs, rd = os.path.join(folder, rs), os.path.join(folder, rd)
        structures = dicomparser.DicomParser(rs).GetStructures()
        numbers = [n for n in structures if dicomparser.DicomParser(rs).GetStructureCoordinates(n)]
        med = lambda xs: sorted(xs)[len(xs) // 2]
        t_isoink = med([timed(lambda: subprocess.run(
            [ISOINK, "dvh", folder, "--json", os.path.join(tempfile.mkdtemp(), "d.json"), "-q"],
            check=True))[1] for _ in range(3)])
        t_dicompyler = med([timed(lambda: [dvhcalc.get_dvh(rs, rd, n) for n in numbers])[1]
                            for _ in range(3)])
        # plastimatch reads a folder of one study: the structure set and the dose alone.
        only = tempfile.mkdtemp()
        for f in (rs, rd):
            os.symlink(f, os.path.join(only, os.path.basename(f)))
        t_plastimatch = med([timed(lambda: subprocess.run(
            ["plastimatch", "dvh", "--input", only, "--output-csv", os.path.join(only, "p.csv")],
            check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))[1] for _ in range(3)])
        print(f"| {name} | {len(numbers)} | {t_isoink:.2f} | {t_dicompyler:.2f} | {t_plastimatch:.2f} |")


if __name__ == "__main__":
    main()
    shared_plans()
