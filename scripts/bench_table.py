#!/usr/bin/env python3
"""Print criterion medians as a Markdown table: ns per element (sample) for every benchmark
under target/criterion, from the estimates criterion saved in its last run."""
import json
import pathlib
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion")
rows = []
for bench in sorted(root.glob("**/new/benchmark.json")):
    meta = json.loads(bench.read_text())
    est = json.loads((bench.parent / "estimates.json").read_text())
    median_ns = est["median"]["point_estimate"]
    elements = (meta.get("throughput") or {}).get("Elements")
    per = median_ns / elements if elements else median_ns
    rows.append((meta["full_id"], median_ns / 1e6, per))
print("| benchmark | median per batch (ms) | median per sample (ns) |")
print("|---|---:|---:|")
for name, ms, per in rows:
    print(f"| {name} | {ms:.3f} | {per:.2f} |")
