"""Clips from real files, saving in every format, fit, compress, compile, bake, players, numpy."""
from pathlib import Path

import numpy as np
import pytest

import animcurve
from animcurve import AnimcurveError, Channel, Clip, Key, Player
from conftest import shared


def test_wasp_walk_by_index_and_name():
    clip = animcurve.load(shared("cse169/wasp_walk/wasp_walk.anim"))
    assert len(clip) == 72 and clip.range == (0.0, 4.0)
    assert clip[2].evaluate(3.0) == pytest.approx(-0.9)
    assert clip["2"].evaluate(3.0) == clip[-70].evaluate(3.0)
    out = clip.evaluate(np.array([0.0, 1.0, 2.5]))
    assert out.shape == (3, 72)
    assert out[1, 2] == clip[2].evaluate(1.0)
    with pytest.raises(KeyError):
        clip["nope"]
    with pytest.raises(IndexError):
        clip[72]


def test_bvh_fit_compress_and_save_round_trips(tmp_path):
    clip = animcurve.load(shared("bvh/test_mocapbank.bvh"))
    assert clip.names[0] == "Hips.Xposition"
    fitted, reports = clip.fit(0.1)
    assert len(reports) == len(clip) and all(r.max_error <= 0.1 for r in reports)
    assert sum(r.keys for r in reports) < 0.2 * sum(r.samples for r in reports)
    packed, creports = clip.compress(0.1)
    assert all(r.max_error <= 0.1 and r.ratio > 1 for r in creports)
    frames = np.arange(100) * 0.033333
    source = clip.evaluate(frames)
    # The course .anim goes by index, with a warning (the command line's note); the others
    # keep the names.
    with pytest.warns(UserWarning, match=r"f.anim: a course .anim has its channels by index: 'Hips.Xposition'"):
        fitted.save(tmp_path / "f.anim")
    packed.save(tmp_path / "p.acz")
    clip.save(tmp_path / "c.bvh")
    for name in ["f.anim", "p.acz", "c.bvh"]:
        back = animcurve.load(tmp_path / name)
        assert np.abs(back.evaluate(frames) - source).max() <= 0.1 + 1e-12, name
        assert (back.names[0] == "Hips.Xposition") == (name != "f.anim"), name
    # Marked, it is version 2 anyway, and keeps the names (it dropped them before); a fit
    # and a compression keep the markers (they dropped them); a format without markers
    # warns that it leaves them out.
    marked = fitted.with_marker("step", 0.5)
    marked.save(tmp_path / "marked.anim")
    assert animcurve.load(tmp_path / "marked.anim").names == clip.names
    assert animcurve.load(tmp_path / "marked.anim").markers == [("step", 0.5)]
    assert marked.fit(0.1)[0].markers == [("step", 0.5)]
    packed_marked = clip.with_marker("step", 0.5).compress(0.1)[0]
    assert packed_marked.markers == [("step", 0.5)]
    packed_marked.save(tmp_path / "marked.acz")
    assert animcurve.load(tmp_path / "marked.acz").markers == [("step", 0.5)]
    with pytest.warns(UserWarning, match=r"m.bvh: 1 marker \(step\) is not written: .anim, .acz, glTF and .usda keep markers"):
        marked.save(tmp_path / "m.bvh")
    marked.save(tmp_path / "m.usda")
    assert animcurve.load(tmp_path / "m.usda").markers == [("step", 0.5)]
    # A glTF keeps them (in the animation's extras); what its export notes is a warning.
    marked.save(tmp_path / "m.glb")
    assert animcurve.load(tmp_path / "m.glb").markers == [("step", 0.5)]
    with pytest.warns(UserWarning, match=r"r.glb: 1 marker \(step\) is not written: outside the exported times 0 to 0.25"):
        marked.save(tmp_path / "r.glb", range=(0.0, 0.25))
    with pytest.raises(AnimcurveError, match="fit the clip first"):
        clip.save(tmp_path / "raw.anim")
    # Chosen for playback: no resampled method, the same tolerance, a bad choice refused.
    played, preports = clip.compress(1.0, prefer="playback")
    assert all("resampled" not in r.method and r.max_error <= 1.0 for r in preports)
    sized = clip.compress(1.0)[1]
    assert any("resampled" in r.method for r in sized)
    assert np.abs(played.evaluate(frames) - source).max() <= 1.0 + 1e-12
    with pytest.raises(AnimcurveError, match="prefer: expected 'size' or 'playback', found 'speed'"):
        clip.compress(1.0, prefer="speed")


def test_compile_bake_and_players():
    clip = Clip({"x": Channel([Key(0, 0), Key(1, 1), Key(2, 0)], after="cycle"), "w": Channel.expression("t")}, range=(0.0, 2.0))
    times = [0.1, 0.7, 1.9, 5.3]
    exact = clip.evaluate(times)
    compiled = clip.compile().sample(times)
    assert compiled.dtype == np.float32
    np.testing.assert_allclose(compiled, exact, rtol=1e-5, atol=1e-6)
    baked = clip.bake(30.0)
    assert baked.frames == 61 and baked.to_numpy().shape == (61, 2)
    np.testing.assert_allclose(baked.sample([1.0]), clip.evaluate([1.0]), atol=1e-6)
    assert len(baked.to_clip()) == 2
    p = clip.player(speed=2.0, mode="loop")
    p.advance(1.5)
    assert p.clip_time == 1.0
    assert p.evaluate().tolist() == clip.evaluate([1.0])[0].tolist()
    with pytest.raises(AnimcurveError, match="play mode"):
        clip.player(mode="sideways")
    # The class builds one too, with the same arguments.
    q = Player(clip, speed=2.0, mode="loop")
    q.advance(1.5)
    assert q.clip_time == 1.0
    with pytest.raises(AnimcurveError, match="play mode"):
        Player(clip, mode="sideways")


def test_numpy_round_trips():
    values = np.sin(np.linspace(0, 6, 200))
    ch = Channel.from_numpy(values, period=0.01)
    t, v = ch.to_numpy()
    assert np.array_equal(v, values)
    assert np.array_equal(ch.evaluate(t), values)
    clip = Clip([("s", ch)])
    assert np.array_equal(clip.evaluate(t)[:, 0], values)


def test_batch_finds_the_clips_the_cli_batch_finds(tmp_path):
    # A folder of every kind of file: animcurve.batch and `animcurve batch fit` take the
    # same clips from it (glTF among them; a report, a note and an .acz are no inputs).
    from conftest import ROOT, cli
    import shutil

    import animcurve.batch

    lib = tmp_path / "lib"
    (lib / "deep").mkdir(parents=True)
    for name, target in [("walker.anim", "walker.anim"), ("tiny.bvh", "deep/tiny.bvh"),
                         ("two_animations.gltf", "moves.gltf"), ("tiny.acz", "tiny.acz")]:
        shutil.copy(ROOT / "testdata" / name, lib / target)
    (lib / "notes.md").write_text("not a clip")
    (lib / "batch-report.csv").write_text("time,x\n0,1\n")
    ours = [p.relative_to(lib).as_posix() for p in animcurve.batch.clips_in([lib])]
    assert ours == ["deep/tiny.bvh", "moves.gltf", "walker.anim"]
    code, _, err = cli("batch", "fit", lib, "-o", tmp_path / "out", "--tolerance", "0.01")
    assert code == 0, err
    report = (tmp_path / "out" / "batch-report.csv").read_text().splitlines()[1:]
    theirs = sorted(Path(line.split(",")[0]).relative_to(lib).as_posix() for line in report)
    assert theirs == ours
