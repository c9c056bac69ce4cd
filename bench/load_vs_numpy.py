#!/usr/bin/python3
"""Loading against numpy, side by side in one run: for each file, isoink's load (header, samples,
byte order, NaN check; build/bench/isoink_bench_load) against numpy.fromfile of the same bytes
(raw files) or gzip.decompress + numpy.frombuffer (gzip files, the plain-Python way), alternating,
medians of REPS. Prints a Markdown table (docs for bench/README.md).

Usage: bench/load_vs_numpy.py [REPS]   (ISOINK_DATA: the shared data folder, default ../shared/data)
"""
import gzip
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
build = os.environ.get("ISOINK_BUILD_DIR", os.path.join(root, "build"))
isoink = os.path.join(build, "isoink")
bench = os.path.join(build, "bench", "isoink_bench_load")
data = os.environ.get("ISOINK_DATA", os.path.join(root, "..", "shared", "data"))
reps = int(sys.argv[1]) if len(sys.argv) > 1 else 3


def data_file(header):
    """The samples' file and whether gzip, from an attached or detached NRRD header."""
    text = open(header, "rb").read(4096).split(b"\n\n")[0].decode("latin-1")
    gz = re.search(r"^encoding:\s*(gz|gzip)\s*$", text, re.M) is not None
    m = re.search(r"^data ?file:\s*(\S+)\s*$", text, re.M)
    return (os.path.join(os.path.dirname(header), m.group(1)) if m else header), gz


def numpy_read(header):
    path, gz = data_file(header)
    t = time.perf_counter()
    if gz:
        raw = open(path, "rb").read()
        start = raw.find(b"\x1f\x8b") if path == header else 0
        a = numpy.frombuffer(gzip.decompress(raw[start:]), dtype=numpy.uint8)
    else:
        a = numpy.fromfile(path, dtype=numpy.uint8)
    seconds = time.perf_counter() - t
    assert a.size > 0
    return seconds


def isoink_load(header):
    out = subprocess.run([bench, "1", header], check=True, capture_output=True, text=True).stdout
    row = [r for r in out.splitlines() if r.startswith("| ") and not r.startswith("| file")][-1]
    return float(row.split("|")[3]) / 1e3, float(row.split("|")[2])


def main():
    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for name, args in [
            ("dose 256³ float32, raw", ["dose", "-p", "size=256", "--raw"]),
            ("dose 256³ float32, gzip", ["dose", "-p", "size=256"]),
            ("dose 512³ uint16 (cGy), raw", ["dose", "-p", "size=512", "--raw", "--type",
                                            "uint16", "--scale", "100"]),
        ]:
            out = os.path.join(tmp, "v%d.nrrd" % len(files))
            subprocess.run([isoink, "phantom"] + args + ["-o", out], check=True,
                           capture_output=True)
            files.append((name, out))
        for name, rel in [("headsq CT (int16, gzip)", "headsq/headsq.nhdr"),
                          ("LIDC chest CT (uint8, gzip)", "lidc2_ct/lidc2.nhdr"),
                          ("walnut CT (gzip)", "walnut_ct/walnut.nhdr")]:
            path = os.path.join(data, rel)
            if os.path.exists(path):
                files.append((name, path))
            else:
                print("skipping %s: %s not found (set ISOINK_DATA)" % (name, path),
                      file=sys.stderr)
        print("| file | MB of samples | isoink load ms | numpy ms | isoink / numpy | isoink MB/s |")
        print("|---|---|---|---|---|---|")
        for name, path in files:
            ti, tn, mb = [], [], 0.0
            numpy_read(path)  # both read from the page cache
            for _ in range(reps):
                s, mb = isoink_load(path)
                ti.append(s)
                tn.append(numpy_read(path))
            a, b = statistics.median(ti), statistics.median(tn)
            print("| %s | %.1f | %.1f | %.1f | %.2f | %.0f |" % (name, mb, 1e3 * a, 1e3 * b, a / b,
                                                                 mb / a))


main()
