#!/usr/bin/env python3
"""Fit and compression quality on every shared BVH (make bench): the table in docs/benchmarks.md.

Runs the release `animcurve fit` and `animcurve compress` (chosen for size, and with
`--for-playback`) at 0.01, 0.1 and 1 (degrees for rotations; the same number in the file's own
length unit for positions) and reads their summary lines.
"""
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
BIN = ROOT / "target" / "release" / "animcurve"
DATA = ROOT.parent / "shared" / "data" / "bvh"
if not DATA.is_dir():
    print(f"SKIP: shared data not found at {DATA}")
    sys.exit(0)

rows = []
with tempfile.TemporaryDirectory() as tmp:
    for bvh in sorted(DATA.glob("*.bvh")):
        for tol in ["0.01", "0.1", "1"]:
            fit = subprocess.run([BIN, "fit", bvh, "-o", f"{tmp}/f.anim", "--tolerance", tol], capture_output=True, text=True, check=True).stdout
            m = re.search(r"(\d+) samples -> (\d+) keys \(([\d.]+)% kept\), (\d+) jumps kept, in ([\d.]+) s \(([\d.]+) M samples/s\)", fit)
            err = re.search(r"error (\S+) at", fit).group(1)
            comp = subprocess.run([BIN, "compress", bvh, "-o", f"{tmp}/c.acz", "--tolerance", tol], capture_output=True, text=True, check=True).stdout
            c = re.search(r"-> (\d+) bytes \(([\d.]+)x\), in ([\d.]+) s", comp)
            cerr = re.search(r"error (\S+) at", comp).group(1)
            play = subprocess.run([BIN, "compress", bvh, "-o", f"{tmp}/p.acz", "--tolerance", tol, "--for-playback"], capture_output=True, text=True, check=True).stdout
            p = re.search(r"-> (\d+) bytes \(([\d.]+)x\)", play)
            perr = float(re.search(r"error (\S+) at", play).group(1))
            assert perr <= float(tol), (bvh, tol, perr)
            rows.append((bvh.name, tol, m.group(1), m.group(3), err, m.group(5), m.group(6), c.group(2), cerr, p.group(2)))
print("| file | tolerance | samples | keys kept | fit max error | fit time (s) | M samples/s (2 threads) | compression ratio vs f32 | compression max error | ratio, --for-playback |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for r in rows:
    print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]}% | {float(r[4]):.6f} | {r[5]} | {r[6]} | {r[7]}x | {float(r[8]):.6f} | {r[9]}x |")
