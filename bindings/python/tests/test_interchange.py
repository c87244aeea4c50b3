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


def test_usda_with_a_rig_is_a_skeleton_openusd_poses_as_the_rig(tmp_path):
    pxr = pytest.importorskip("pxr", reason="OpenUSD (usd-core) is not installed")
    from pxr import Usd, UsdGeom, UsdSkel

    clip, rig = animcurve.load(WALKER), animcurve.load_rig(SKEL)
    clip.save(tmp_path / "walk.usda", rig=rig, rate=24)
    stage = Usd.Stage.Open(str(tmp_path / "walk.usda"))
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0 and UsdGeom.GetStageUpAxis(stage) == "Y"
    query = UsdSkel.Cache().GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath("/Character/Skeleton")))
    names = [str(j).split("/")[-1] for j in query.GetJointOrder()]
    assert names == rig.joint_names
    frames = [0, 5, 12, 24]
    want = rig.pose(clip, [f / 24 for f in frames])
    for frame, joints in zip(frames, want):
        got = [list(m.ExtractTranslation()) for m in query.ComputeJointSkelTransforms(Usd.TimeCode(frame))]
        # float3 and quatf samples: float32.
        np.testing.assert_allclose(got, joints, rtol=0, atol=1e-6, err_msg=f"frame {frame} ({pxr.__name__})")


def test_options_a_format_does_not_use_are_refused(tmp_path):
    clip, rig = animcurve.load(WALKER), animcurve.load_rig(SKEL)
    with pytest.raises(AnimcurveError, match=r"walk.anim: rig is for a glTF output \(the nodes it moves\) or a .usda one"):
        clip.save(tmp_path / "walk.anim", rig=rig)
    with pytest.raises(AnimcurveError, match=r"walk.usda: range is for a glTF output"):
        clip.save(tmp_path / "walk.usda", rig=rig, range=(0.0, 1.0))
    with pytest.raises(AnimcurveError, match=r"walk.usda: rate is for a glTF output \(LINEAR samples\) or a .usda one with a rig"):
        clip.save(tmp_path / "walk.usda", rate=30)
    with pytest.raises(AnimcurveError, match=r"rate: expected frames per second, a finite number > 0, found 0"):
        clip.save(tmp_path / "walk.usda", rig=rig, rate=0)
    assert list(tmp_path.iterdir()) == []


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


def test_a_glb_sampled_at_a_rate_is_the_clip_at_its_frames(tmp_path):
    clip, rig = animcurve.load(WALKER), animcurve.load_rig(SKEL)
    with pytest.warns(UserWarning, match="sampled Euler angles written as LINEAR rotations"):
        clip.save(tmp_path / "walk.glb", rig=rig, range=(0.0, 2.0), rate=24)
    back, nodes = animcurve.load(tmp_path / "walk.glb"), animcurve.load_rig(tmp_path / "walk.glb")
    # A LINEAR key at every frame of the range (the walker's cycles written out), no tangents.
    keys = back["pelvis.translation.y"].keys
    assert [k.time for k in keys] == pytest.approx([f / 24 for f in range(49)], abs=1e-6)
    assert {(k.rule_in, k.rule_out) for k in keys} == {("linear", "linear")}
    ts = [f / 24 for f in range(49)]
    np.testing.assert_allclose(nodes.pose(back, ts)[:, :16], rig.pose(clip, ts), rtol=0, atol=1e-5)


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
