"""Figures for docs/benchmarks.md: `animcurve batch fit` on a generated 200-clip library
(from the shared BVH files), on one core and on two, and `animcurve.batch.fit` on a Dask
LocalCluster of 2 workers: clips and samples per second, peak memory, Dask's overhead
per clip.

    python bench/batch_bench.py [--copies 17] [--bin target/release/animcurve]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
import make_library  # noqa: E402


def cli_run(binary: Path, lib: Path, out: Path, jobs: int) -> tuple[float, int, float]:
    """Seconds, samples and the child's peak resident memory (MB) of one batch run."""
    start = time.perf_counter()
    proc = subprocess.run(
        ["/usr/bin/time", "-f", "%M", str(binary), "batch", "fit", str(lib), "-o", str(out), "--tolerance", "0.1", "--jobs", str(jobs)],
        capture_output=True,
        text=True,
    )
    seconds = time.perf_counter() - start
    peak_kb = int(proc.stderr.strip().splitlines()[-1])
    lines = [json.loads(l) for l in (out / "batch-report.jsonl").read_text().splitlines()]
    samples = sum(l["frames"] * l["channels"] for l in lines if l["status"] == "done")
    return seconds, samples, peak_kb / 1024


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--copies", type=int, default=17)
    ap.add_argument("--bin", type=Path, default=ROOT / "target" / "release" / "animcurve")
    ap.add_argument("--shared", type=Path, default=ROOT.parent / "shared" / "data")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        good, _ = make_library.make(tmp / "lib", args.shared, args.copies, 0)
        n = len(good)
        print(f"{n} clips, {sum(p.stat().st_size for p in good) / 1e6:.1f} MB of BVH")
        rows = []
        for jobs in (1, 2):
            s, samples, peak = cli_run(args.bin, tmp / "lib", tmp / f"cli{jobs}", jobs)
            rows.append((f"animcurve batch fit --jobs {jobs}", s, samples, peak))
        from dask.distributed import Client, LocalCluster

        import animcurve.batch

        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
        # Warm the workers (imports) so the figure is the library's, not the start-up's.
        animcurve.batch.fit(good[:2], tmp / "warm", tolerance=0.1, client=client)
        start = time.perf_counter()
        frame = animcurve.batch.fit(good, tmp / "dask", tolerance=0.1, client=client, base=tmp / "lib")
        seconds = time.perf_counter() - start
        worker_peak = max(w["metrics"]["memory"] for w in client.scheduler_info()["workers"].values()) / 2**20
        client.close()
        cluster.close()
        samples = int((frame["frames"] * frame["channels"]).sum())
        rows.append(("animcurve.batch.fit, LocalCluster of 2 workers", seconds, samples, worker_peak))
        print(f"{'run':<48} {'s':>8} {'clips/s':>9} {'M samples/s':>12} {'peak MB':>9}")
        for name, s, samples, peak in rows:
            print(f"{name:<48} {s:>8.2f} {n / s:>9.1f} {samples / s / 1e6:>12.2f} {peak:>9.0f}")
        two = rows[1][1]
        print(f"Dask overhead per clip over --jobs 2: {(seconds - two) / n * 1e3:.1f} ms")
        fitted = [s for s in frame["seconds"]]
        print(f"median fit time per clip on a worker: {sorted(fitted)[len(fitted) // 2] * 1e3:.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
