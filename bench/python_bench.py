#!/usr/bin/env python3
"""animcurve against scipy's CubicHermiteSpline on the same curve (make bench-python).

A 1000-key channel, evaluated at 1e6 sorted times (vectorized), and 1e5 scalar calls in a
Python loop, for both libraries. Medians of 7 runs; prints the table docs/benchmarks.md quotes.
"""
import platform
import statistics
import time

import numpy as np
from scipy.interpolate import CubicHermiteSpline

import animcurve


def median_seconds(fn, repeat=7):
    runs = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - start)
    return statistics.median(runs)


rng = np.random.default_rng(7)
t = np.cumsum(rng.uniform(0.05, 0.15, 1000))
v = rng.uniform(-1, 1, 1000)
ch = animcurve.Channel([animcurve.Key(float(a), float(b)) for a, b in zip(t, v)])
slopes = np.array([k.tangent_out for k in ch.keys])  # smooth keys: in == out
spline = CubicHermiteSpline(t, v, slopes)
times = np.sort(rng.uniform(t[0], t[-1], 1_000_000))
assert np.allclose(ch.evaluate(times), spline(times), rtol=1e-10, atol=1e-10), "same curve"
scalars = [float(x) for x in times[::10]]  # 1e5 scalar calls

rows = []
for name, fn in [
    ("animcurve Channel.evaluate(array of 1e6)", lambda: ch.evaluate(times)),
    ("scipy CubicHermiteSpline(array of 1e6)", lambda: spline(times)),
    ("animcurve Channel.evaluate(float) x 1e5", lambda: [ch.evaluate(x) for x in scalars]),
    ("scipy CubicHermiteSpline(float) x 1e5", lambda: [spline(x) for x in scalars]),
]:
    seconds = median_seconds(fn, repeat=7 if "array" in name else 3)
    count = 1_000_000 if "array" in name else len(scalars)
    rows.append((name, seconds, seconds / count * 1e9))

print(f"python {platform.python_version()}, numpy {np.__version__}, scipy {__import__('scipy').__version__}")
print("| case | median (s) | ns per sample |")
print("|---|---:|---:|")
for name, s, ns in rows:
    print(f"| {name} | {s:.4f} | {ns:.1f} |")
print(f"vectorized speed-up over scipy: {rows[1][1] / rows[0][1]:.1f}x; scalar: {rows[3][1] / rows[2][1]:.1f}x")
