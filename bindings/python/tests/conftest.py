import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
SHARED = ROOT.parent / "shared" / "data"
CLI = ROOT / "target" / "debug" / "animcurve"


def shared(rel):
    path = SHARED / rel
    if not path.exists():
        pytest.skip(f"shared data not found at {path}")
    return path


def cli(*args, cwd=None):
    """Run the animcurve binary (make test builds it first), in `cwd` if given; returns
    (code, stdout, stderr)."""
    if not CLI.exists():
        pytest.skip(f"{CLI} not built")
    out = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    return out.returncode, out.stdout, out.stderr
