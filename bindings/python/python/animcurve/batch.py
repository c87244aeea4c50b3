"""A motion library at once, on a Dask cluster.

``fit(paths, out_dir, tolerance=...)`` fits every clip as ``animcurve fit`` does (the
same bytes), one Dask task per clip. Only a clip's path travels to a worker, which
reads it from shared storage and writes its output there. Outputs mirror the given
paths below their common folder, so the clips of a folder give the same output tree as
``animcurve batch fit FOLDER -o OUT_DIR``. Each task returns the report line the CLI
writes (clip, output, status, channels, frames, size, unit, ratio, max_error,
worst_channel, worst_time, seconds, error); a clip that cannot be read is a "failed"
line, not an exception. Tasks that raise (a worker lost) are retried.

>>> import animcurve.batch  # doctest: +SKIP
>>> frame = animcurve.batch.fit(["lib/a.bvh", "lib/b/c.bvh"], "out", tolerance=0.1)  # doctest: +SKIP
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable, Sequence

from ._animcurve import fit_file

#: The report's columns, in the CLI's order.
COLUMNS = [
    "clip",
    "output",
    "status",
    "channels",
    "frames",
    "size",
    "unit",
    "ratio",
    "max_error",
    "worst_channel",
    "worst_time",
    "seconds",
    "error",
]

#: The extensions a folder is searched for (what ``batch fit`` reads).
READS = (".bvh", ".anim", ".glb", ".gltf", ".usda")


def clips_in(paths: Iterable[os.PathLike | str]) -> list[Path]:
    """The clip files the paths name: files as given, folders searched recursively (in
    sorted order) for .bvh, .anim, glTF and .usda files."""
    found: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            found.extend(sorted(f for f in p.rglob("*") if f.is_file() and f.suffix.lower() in READS))
        elif p.is_file():
            found.append(p)
        else:
            raise FileNotFoundError(f"{p}: no such file or folder")
    return found


def outputs_for(clips: Sequence[Path], out_dir: os.PathLike | str, base: os.PathLike | str | None = None) -> list[Path]:
    """Where each clip's .anim goes: its path below ``base`` (default: the clips' common
    folder) inside ``out_dir``."""
    if not clips:
        return []
    root = Path(base) if base is not None else Path(os.path.commonpath([str(c.parent.resolve()) for c in clips]))
    return [Path(out_dir) / c.resolve().relative_to(root.resolve()).with_suffix(".anim") for c in clips]


def _fit_one(path: str, output: str, tolerance: float, rotation_tolerance: float | None, rate: float) -> dict:
    # Runs on a worker: the path in, the report line out.
    return fit_file(path, output, tolerance, rotation_tolerance, rate)


def fit(
    paths: Iterable[os.PathLike | str],
    out_dir: os.PathLike | str,
    tolerance: float,
    rotation_tolerance: float | None = None,
    rate: float = 60.0,
    client=None,
    retries: int = 2,
    base: os.PathLike | str | None = None,
    as_frame: bool = True,
):
    """Fit every clip of ``paths`` (files or folders) on a Dask cluster.

    ``client``: a ``dask.distributed.Client`` (of a real scheduler), or None for a
    ``LocalCluster`` made for this call and closed after it. Returns a pandas DataFrame
    of the report lines (``as_frame=False``: a list of dicts), in the clips' order.
    """
    from dask.distributed import Client, LocalCluster

    # The output folder may sit inside an input folder: its files are not inputs.
    out_root = Path(out_dir).resolve()
    clips = [c for c in clips_in(paths) if not c.resolve().is_relative_to(out_root)]
    outputs = outputs_for(clips, out_dir, base)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    own = client is None
    if own:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        futures = [
            client.submit(_fit_one, str(c), str(o), tolerance, rotation_tolerance, rate, retries=retries, pure=False)
            for c, o in zip(clips, outputs)
        ]
        records = client.gather(futures)
    finally:
        if own:
            client.close()
            cluster.close()
    if not as_frame:
        return records
    import pandas as pd

    return pd.DataFrame.from_records(records, columns=COLUMNS)
