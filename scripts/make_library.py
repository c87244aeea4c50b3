"""Generate a motion library for the batch tests and benchmarks from the shared BVH files.

    python scripts/make_library.py OUT_DIR [--copies N] [--corrupt K] [--shared ../shared/data]

For each shared BVH and copy number: a time-shifted copy (frames rotated), a retimed copy
(every other frame, twice the frame time), and a mirrored copy (the root's X position
and every Y and Z rotation negated), spread over nested folders; plus K corrupt files
(truncated, a broken header, a frame count past the data). Returns (writes) a
`manifest.txt` listing the good clips, one a line, and `corrupt.txt` the corrupt ones.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def split(text: str):
    head, motion = text.split("MOTION", 1)
    lines = [l for l in motion.strip().splitlines()]
    frames = int(lines[0].split(":")[1])
    frame_time = float(lines[1].split(":")[1])
    rows = [l.split() for l in lines[2 : 2 + frames]]
    channels = []
    for line in head.splitlines():
        words = line.split()
        if words and words[0] == "CHANNELS":
            channels.extend(words[2:])
    return head, frame_time, rows, channels


def join(head: str, frame_time: float, rows) -> str:
    body = "\n".join(" ".join(r) for r in rows)
    return f"{head}MOTION\nFrames: {len(rows)}\nFrame Time: {frame_time!r}\n{body}\n"


def variants(text: str, k: int):
    head, frame_time, rows, channels = split(text)
    shift = (7 * k + 3) % len(rows)
    yield "shifted", join(head, frame_time, rows[shift:] + rows[:shift])
    yield "retimed", join(head, 2.0 * frame_time, rows[:: 2])
    flip = [i for i, c in enumerate(channels) if c in ("Yrotation", "Zrotation")]
    if "Xposition" in channels:
        flip.append(channels.index("Xposition"))

    def mirror(r):
        r = list(r)
        for i in flip:
            v = float(r[i])
            r[i] = repr(-v) if v != 0.0 else r[i]
        return r

    yield "mirrored", join(head, frame_time, [mirror(r) for r in rows])


def corrupt(text: str, i: int) -> str:
    if i % 3 == 0:
        return text[: len(text) * 3 // 5]
    if i % 3 == 1:
        return text.replace("HIERARCHY", "HIERARCH", 1)
    head, frame_time, rows, _ = split(text)
    return join(head, frame_time, rows).replace(f"Frames: {len(rows)}", f"Frames: {len(rows) + 50}", 1)


def make(out: Path, shared: Path, copies: int, corrupt_count: int) -> tuple[list[Path], list[Path]]:
    sources = sorted((shared / "bvh").glob("*.bvh"))
    if not sources:
        raise SystemExit(f"no BVH files in {shared / 'bvh'}")
    good, bad = [], []
    for n in range(copies):
        for src in sources:
            text = src.read_text()
            for kind, data in variants(text, n):
                path = out / src.stem / kind / f"{src.stem}_{n:03d}.bvh"
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(data)
                good.append(path)
    for i in range(corrupt_count):
        src = sources[i % len(sources)]
        path = out / "corrupt" / f"broken_{i:02d}.bvh"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(corrupt(src.read_text(), i))
        bad.append(path)
    (out / "manifest.txt").write_text("".join(f"{p.relative_to(out)}\n" for p in good))
    (out / "corrupt.txt").write_text("".join(f"{p.relative_to(out)}\n" for p in bad))
    return good, bad


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--copies", type=int, default=1)
    ap.add_argument("--corrupt", type=int, default=3)
    ap.add_argument("--shared", type=Path, default=Path(__file__).resolve().parents[2] / "shared" / "data")
    args = ap.parse_args(argv)
    good, bad = make(args.out, args.shared, args.copies, args.corrupt)
    print(f"{len(good)} clips and {len(bad)} corrupt files in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
