"""The README's Python tour, run as written (its shared-data paths pointed at ../shared/data)
so that it cannot go stale, as the Rust example is a doctest."""
import re
import shutil

import pytest

from conftest import ROOT, SHARED


def test_the_readme_python_tour_runs(tmp_path, monkeypatch):
    capture = SHARED / "bvh" / "131_01.bvh"
    if not capture.exists():
        pytest.skip(f"shared data not found at {capture}")
    pytest.importorskip("matplotlib").use("Agg")
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, re.S)
    assert len(blocks) == 1, "the README has one Python tour"
    code = blocks[0].replace("../shared/data/", f"{SHARED}/")
    # The tour's library folder: one small capture of the project's own.
    (tmp_path / "lib").mkdir()
    shutil.copy(ROOT / "testdata" / "tiny.bvh", tmp_path / "lib")
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(code, "README.md (Python tour)", "exec"), scope)
    # What it says it made is there: the saved fit, and the batch's fitted library.
    assert (tmp_path / "walk.anim").stat().st_size > 0
    assert (tmp_path / "fitted" / "tiny.anim").exists()
    assert scope["poses"].shape == (120, len(scope["clip"]))
