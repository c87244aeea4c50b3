"""A motion library at once: `animcurve batch fit` and `animcurve.batch.fit` on a Dask
LocalCluster of 2 workers, over a library generated from the shared BVH files
(time-shifted, retimed and mirrored copies in nested folders, and corrupt files).

Every good clip is processed once and its output is byte for byte the single-file
`animcurve fit`'s; every corrupt one is reported with its error and counted in the exit
status; a run killed part way and started again finishes only the rest.
"""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SHARED = Path(os.environ.get("ANIMCURVE_SHARED_DATA", ROOT.parent / "shared" / "data"))
BIN = Path(os.environ.get("ANIMCURVE_BIN", ROOT / "target" / "debug" / "animcurve"))
sys.path.insert(0, str(ROOT / "scripts"))

if not (SHARED / "bvh").is_dir():
    pytest.skip(f"the shared BVH files are not at {SHARED / 'bvh'} (set ANIMCURVE_SHARED_DATA)", allow_module_level=True)

import make_library  # noqa: E402

TOLERANCE = "0.1"


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    out = tmp_path_factory.mktemp("library")
    good, bad = make_library.make(out, SHARED, copies=2, corrupt_count=3)
    return out, good, bad


@pytest.fixture(scope="module")
def singles(library, tmp_path_factory):
    """Each good clip fitted on its own by `animcurve fit`: the reference outputs."""
    lib, good, _ = library
    out = tmp_path_factory.mktemp("singles")
    refs = {}
    for clip in good:
        target = out / clip.relative_to(lib).with_suffix(".anim")
        target.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run([str(BIN), "fit", str(clip), "-o", str(target), "--tolerance", TOLERANCE], check=True, capture_output=True)
        refs[clip.relative_to(lib)] = target.read_bytes()
    return refs


def batch(lib, out, *extra):
    return subprocess.run([str(BIN), "batch", "fit", str(lib), "-o", str(out), "--tolerance", TOLERANCE, *extra], capture_output=True, text=True)


def counts(stdout):
    """The summary table's counts: {"done": n, "skipped": n, "failed": n}."""
    rows = [l.split() for l in stdout.splitlines()]
    return {r[0]: int(r[1]) for r in rows if len(r) == 2 and r[0] in ("done", "skipped", "failed")}


def report_lines(out):
    path = Path(out) / "batch-report.jsonl"
    return [json.loads(l) for l in path.read_text().splitlines()] if path.exists() else []


def test_every_clip_once_corrupt_ones_reported_outputs_as_single_fits(library, singles, tmp_path):
    lib, good, bad = library
    run = batch(lib, tmp_path)
    assert run.returncode == len(bad), run.stderr + run.stdout
    lines = report_lines(tmp_path)
    assert sorted(l["clip"] for l in lines) == sorted(str(p) for p in good + bad), "each clip once"
    for l in lines:
        is_bad = Path(l["clip"]) in bad
        assert l["status"] == ("failed" if is_bad else "done"), l
        if is_bad:
            assert l["error"] and Path(l["clip"]).name in l["error"], l
        else:
            assert l["max_error"] <= float(TOLERANCE) and l["channels"] > 0 and l["frames"] > 0
    for rel, want in singles.items():
        assert (tmp_path / rel.with_suffix(".anim")).read_bytes() == want, rel
    assert counts(run.stdout) == {"done": len(good), "skipped": 0, "failed": len(bad)}
    csv = (tmp_path / "batch-report.csv").read_text().splitlines()
    assert len(csv) == 1 + len(good) + len(bad)
    # Again: everything done is skipped; --force redoes it.
    again = batch(lib, tmp_path)
    assert counts(again.stdout) == {"done": 0, "skipped": len(good), "failed": len(bad)} and again.returncode == len(bad)
    forced = batch(lib, tmp_path, "--force")
    assert counts(forced.stdout)["done"] == len(good)


def test_a_killed_run_finishes_the_rest_only(library, singles, tmp_path):
    lib, good, bad = library
    proc = subprocess.Popen([str(BIN), "batch", "fit", str(lib), "-o", str(tmp_path), "--tolerance", TOLERANCE, "--jobs", "1"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while len(report_lines(tmp_path)) < 4 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    first = [l for l in report_lines(tmp_path) if l["status"] == "done"]
    assert 0 < len(first) < len(good), f"killed after {len(first)} of {len(good)} clips"
    # No half file: every output there is a whole .anim.
    for out in tmp_path.rglob("*.anim"):
        rel = out.relative_to(tmp_path)
        assert out.read_bytes() == singles[rel.with_suffix(".bvh")], f"{rel} is not the whole fit"
    rerun = batch(lib, tmp_path)
    assert rerun.returncode == len(bad)
    assert counts(rerun.stdout) == {"done": len(good) - len(first), "skipped": len(first), "failed": len(bad)}, rerun.stdout
    for rel, want in singles.items():
        assert (tmp_path / rel.with_suffix(".anim")).read_bytes() == want, rel


def test_dask_local_cluster_gives_the_same_outputs_and_report(library, singles, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    import animcurve.batch

    lib, good, bad = library
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        frame = animcurve.batch.fit(good + bad, tmp_path, tolerance=float(TOLERANCE), client=client, base=lib)
        # Without a base: the common folder of the paths (here the library itself).
        records = animcurve.batch.fit(good[:3], tmp_path / "common", tolerance=float(TOLERANCE), client=client, as_frame=False)
    finally:
        client.close()
        cluster.close()
    assert list(frame.columns) == animcurve.batch.COLUMNS
    assert (frame["status"] == "done").sum() == len(good)
    failed = frame[frame["status"] == "failed"]
    assert sorted(failed["clip"]) == sorted(str(p) for p in bad) and failed["error"].str.len().min() > 0
    for rel, want in singles.items():
        assert (tmp_path / rel.with_suffix(".anim")).read_bytes() == want, rel
    # The CLI's report for the same clips has the same figures.
    cli_out = tmp_path / "cli"
    batch(lib, cli_out)
    cli = {l["clip"]: l for l in report_lines(cli_out)}
    for row in frame.to_dict("records"):
        mine, theirs = row, cli[row["clip"]]
        for key in ["status", "channels", "frames", "size", "ratio", "max_error", "worst_channel", "worst_time"]:
            a, b = mine[key], theirs[key]
            assert a == b or (a != a and b is None) or (a is None and b is None), (key, a, b)
    common = Path(os.path.commonpath([str(p.parent) for p in good[:3]]))
    for r, clip in zip(records, good[:3]):
        assert Path(r["output"]) == tmp_path / "common" / clip.relative_to(common).with_suffix(".anim")
        assert Path(r["output"]).read_bytes() == singles[clip.relative_to(lib)]
