"""Clip.save and animcurve.load through glTF and OpenUSD: what goes out comes back with
its numbers (the files themselves are checked by the Khronos validator, three.js and
OpenUSD in tests/interchange and tests/crosscheck)."""
import numpy as np
import pytest

import animcurve
from animcurve import AnimcurveError
from conftest import ROOT

WALKER = ROOT / "testdata" / "walker.anim"
SKEL = ROOT / "testdata" / "walker.skel"


def test_usda_round_trip_keeps_every_channel(tmp_path):
    clip = animcurve.load(WALKER)
    clip.save(tmp_path / "walk.usda", time_codes_per_second=30)
    back = animcurve.load(tmp_path / "walk.usda")
    assert back.names == clip.names
    ts = np.linspace(-1.0, 3.0, 97)
    np.testing.assert_allclose(back.evaluate(ts), clip.evaluate(ts), rtol=0, atol=1e-12)


def test_glb_of_a_rig_poses_as_the_rig(tmp_path):
    clip = animcurve.load(WALKER)
    rig = animcurve.load_rig(SKEL)
    clip.save(tmp_path / "walk.glb", rig=rig)
    back = animcurve.load(tmp_path / "walk.glb")
    nodes = animcurve.load_rig(tmp_path / "walk.glb")
    ts = list(np.linspace(0.0, 1.0, 25))
    want = rig.pose(clip, ts)
    got = nodes.pose(back, ts)
    # Nodes come in the rig's order; float32 in the file.
    np.testing.assert_allclose(got[:, : want.shape[1]], want, rtol=0, atol=1e-5)


def test_glb_needs_a_rig_and_says_so(tmp_path):
    clip = animcurve.load(WALKER)
    with pytest.raises(AnimcurveError, match="pass rig=animcurve.load_rig"):
        clip.save(tmp_path / "walk.glb")
    with pytest.raises(AnimcurveError, match="start <= end"):
        clip.save(tmp_path / "walk.gltf", rig=animcurve.load_rig(SKEL), range=(1.0, 0.0))
    assert not (tmp_path / "walk.glb").exists()


def test_a_csv_table_loads_as_samples_joined_by_lines(tmp_path):
    # What numpy writes: a time column, then a column a channel; even times, then uneven.
    rng = np.random.default_rng(5)
    for times in (np.arange(40) / 30.0, np.cumsum(rng.uniform(0.01, 0.2, 40))):
        table = np.column_stack([times, rng.normal(size=(40, 2))])
        path = tmp_path / "samples.csv"
        np.savetxt(path, table, delimiter=",", header="time,hip,knee", comments="", fmt="%.17g")
        clip = animcurve.load(path)
        assert clip.names == ["hip", "knee"]
        assert clip.range == (times[0], times[-1])
        ts = np.linspace(times[0], times[-1], 301)
        for k in range(2):
            # Linear between the rows: numpy's own interpolation.
            np.testing.assert_allclose(clip.evaluate(ts)[:, k], np.interp(ts, times, table[:, k + 1]), rtol=0, atol=1e-12)
    (tmp_path / "bad.csv").write_text("time,hip\n0,1\n0.1,x\n")
    with pytest.raises(AnimcurveError, match=r"bad.csv:3:5: expected a number for 'hip', found 'x'"):
        animcurve.load(tmp_path / "bad.csv")
