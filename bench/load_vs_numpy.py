#!/usr/bin/python3
"""Loading against numpy, side by side in one run: for each file, isoink's load (header, samples,
byte order, NaN check; build/bench/isoink_bench_load) against numpy.fromfile of the same bytes
(raw files) or gzip.decompress + numpy.frombuffer (gzip files, the plain-Python way), each in a
fresh process timed inside it, alternating, medians of REPS. Prints a Markdown table (docs for bench/README.md).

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


NUMPY_READ = r"""
import gzip, sys, time, numpy
t = time.perf_counter()
for path, gz, start in eval(sys.argv[1]):
    if gz:
        raw = open(path, "rb").read()
        a = numpy.frombuffer(gzip.decompress(raw[start:]), dtype=numpy.uint8)
    else:
        a = numpy.fromfile(path, dtype=numpy.uint8)
    assert a.size > 0
print(time.perf_counter() - t)
"""


def numpy_read(*headers):
    """Seconds numpy takes to read the files' samples, timed inside a fresh Python process (as
    isoink_bench_load is a fresh process), after its imports."""
    files = []
    for header in headers:
        path, gz = data_file(header)
        start = open(path, "rb").read().find(b"\x1f\x8b") if gz and path == header else 0
        files.append((path, gz, start))
    out = subprocess.run([sys.executable, "-c", NUMPY_READ, repr(files)], check=True,
                         capture_output=True, text=True).stdout
    return float(out.split()[-1])


def isoink_load(*headers):
    """Seconds isoink's load takes for the files in a fresh process, and their MB."""
    out = subprocess.run([bench, "1"] + list(headers), check=True, capture_output=True,
                         text=True).stdout
    rows = [r for r in out.splitlines() if r.startswith("| ") and not r.startswith("| file")]
    return (sum(float(r.split("|")[3]) for r in rows) / 1e3,
            sum(float(r.split("|")[2]) for r in rows))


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
            files.append((name, [out]))
        # A render of the bench still loads a dose and a target: two 64 MiB files in one process.
        files.append(("dose and target 256³ float32, raw (one process)",
                      [files[0][1][0], files[0][1][0].replace(".nrrd", "_target.nrrd")]))
        for name, rel in [("headsq CT (int16, gzip)", "headsq/headsq.nhdr"),
                          ("LIDC chest CT (uint8, gzip)", "lidc2_ct/lidc2.nhdr"),
                          ("walnut CT (gzip)", "walnut_ct/walnut.nhdr")]:
            path = os.path.join(data, rel)
            if os.path.exists(path):
                files.append((name, [path]))
            else:
                print("skipping %s: %s not found (set ISOINK_DATA)" % (name, path),
                      file=sys.stderr)
        print("| file | MB of samples | isoink load ms | numpy ms | isoink / numpy | isoink MB/s |")
        print("|---|---|---|---|---|---|")
        for name, paths in files:
            ti, tn, mb = [], [], 0.0
            numpy_read(*paths)  # both read from the page cache
            for _ in range(reps):
                s, mb = isoink_load(*paths)
                ti.append(s)
                tn.append(numpy_read(*paths))
            a, b = statistics.median(ti), statistics.median(tn)
            print("| %s | %.1f | %.1f | %.1f | %.2f | %.0f |" % (name, mb, 1e3 * a, 1e3 * b, a / b,
                                                                 mb / a))


main()
