"""Shared helpers: where the animcurve binary is, and how to run it."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def animcurve_bin():
    path = pathlib.Path(os.environ.get("ANIMCURVE_BIN", ROOT / "target" / "debug" / "animcurve"))
    if not path.exists():
        pytest.fail(f"{path} not found: build it first (make test does) or set ANIMCURVE_BIN")
    return path


@pytest.fixture
def run_cli(animcurve_bin):
    def run(*args):
        out = subprocess.run([str(animcurve_bin), *map(str, args)], capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        return out.stdout
    return run
