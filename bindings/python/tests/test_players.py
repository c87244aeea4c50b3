"""Players over numpy arrays: events against a brute-force walk (a play-time formula
written here), root motion against the channel's own cycle_offset copies, and a mixer
against the blend formula computed here with numpy."""
import numpy as np
import pytest

from animcurve import AnimcurveError, Channel, Clip, CompiledMixer, Key, Mixer

GRID = 1.0 / 128.0


def play_time(mode, start, end, p):
    length = end - start
    if mode == "once":
        return min(max(p, start), end)
    if mode == "loop":
        return start + (p - start) % length
    q, r = divmod(abs(p - start), length)
    return start + r if int(q) % 2 == 0 else end - r


def sits(mode, start, end, p, m):
    if mode == "once":
        return p == m
    if mode == "loop" and m == end:
        return play_time(mode, start, end, p) == start
    return play_time(mode, start, end, p) == m


@pytest.mark.parametrize("mode", ["once", "loop", "pingpong"])
def test_events_are_every_marker_crossed_once_in_order(mode):
    rng = np.random.default_rng(4)
    for case in range(40):
        start, end = 0.25, 0.25 + rng.integers(1, 12) / 8.0
        clip = Clip({"x": Channel([Key(start, 0.0), Key(end, 1.0)])}, range=(start, end))
        times = sorted(start + min(rng.integers(0, 100) / 64.0, end - start) for _ in range(rng.integers(1, 5)))
        for i, m in enumerate(times):
            clip = clip.with_marker(f"m{i}", m)
        names = [n for n, _ in clip.markers]
        player = clip.player(mode=mode)
        player.seek(int(rng.integers(-300, 300)) * GRID)
        for _ in range(10):
            steps = int(rng.integers(-250, 250))
            frm = player.position
            got = player.advance_with_events(steps * GRID)
            sign = 1 if steps > 0 else -1
            want = []
            for k in range(1, abs(steps) + 1):
                p = frm + sign * k * GRID
                for name, m in clip.markers:
                    if sits(mode, start, end, p, m):
                        want.append((name, m, p))
            assert got == want, (mode, case, frm, steps)
            assert all(n in names for n, _, _ in got)


def test_root_motion_and_run_over_an_array_of_steps():
    walk = Channel([Key(0.0, 0.0), Key(0.4, 0.9), Key(1.0, 2.0)], before="cycle_offset", after="cycle_offset")
    clip = Clip({"root.tx": walk, "bob": Channel([Key(0.0, 1.0), Key(1.0, 1.0)])}, range=(0.0, 1.0)).with_marker("step", 0.5)
    player = clip.player(mode="loop")
    player.seek(0.1)
    dts = np.full(50, 0.07)
    out = player.run(dts, translation=["root.tx"])
    moved = out["root"][:, 0].sum()
    assert abs(moved - (walk.evaluate(0.1 + 50 * 0.07) - walk.evaluate(0.1))) < 1e-9
    assert out["poses"].shape == (50, 2)
    # One footstep per loop: 3.5 s of play from 0.1 crosses 0.5, 1.5, 2.5, 3.5.
    assert [(e[1], e[3]) for e in out["events"]] == [("step", 0.5), ("step", 1.5), ("step", 2.5), ("step", 3.5)]
    # Each reported at the step that reaches it.
    ends = 0.1 + np.cumsum(dts)
    for step, _, _, position in out["events"]:
        assert ends[step] >= position and (step == 0 or ends[step - 1] < position)
    with pytest.raises(AnimcurveError, match="no scalar channel named 'nope'"):
        player.advance_with_root(0.1, translation=["nope"])


def test_a_mixer_is_the_weighted_formula():
    a = Clip({"x": Channel([Key(0.0, 0.0), Key(0.5, 2.0), Key(1.0, 0.0)]), "y": Channel([Key(0.0, 1.0), Key(1.0, 3.0)])}, range=(0.0, 1.0))
    b = Clip({"x": Channel([Key(0.0, 5.0), Key(0.7, -1.0)]), "y": Channel([Key(0.0, 0.0), Key(0.7, 1.0)])}, range=(0.0, 0.7))
    for w in [0.0, 0.3, 1.0]:
        m = Mixer(a)
        m.add_layer(a.player(mode="loop"))
        m.add_layer(b.player(mode="loop", speed=1.5))
        m.set_weight(1, w)
        poses = m.run(np.full(40, 0.05))
        m2 = Mixer(a)
        m2.add_layer(a.player(mode="loop"))
        m2.add_layer(b.player(mode="loop", speed=1.5))
        for k in range(40):
            m2.advance(0.05)
            ta, tb = m2.clip_time(0), m2.clip_time(1)
            va, vb = a.evaluate([ta])[0], b.evaluate([tb])[0]
            np.testing.assert_allclose(poses[k], (1 - w) * va + w * vb, rtol=0, atol=1e-12)
    # A mask keeps x from the base; an additive layer adds its change from the reference.
    m = Mixer(a)
    m.add_layer(a.player())
    m.add_layer(b.player(), blend="additive")
    m.set_mask(1, {"y": 1.0})
    m.set_weight(1, 0.5)
    m.advance(0.2)
    ref = b.evaluate([0.0])[0]
    got = m.evaluate()
    want_y = a.evaluate([0.2])[0][1] + 0.5 * (b.evaluate([0.2])[0][1] - ref[1])
    assert got[0] == a.evaluate([0.2])[0][0] and abs(got[1] - want_y) < 1e-12
    with pytest.raises(AnimcurveError, match="from 0 to 1, found 2"):
        m.set_weight(1, 2.0)


def test_time_control_exact_rates_shutter_and_retime():
    from animcurve import frame_times, retime, shutter_times

    # Frame f at f * 1001 / 30000 exactly (the nearest double to the rational).
    assert frame_times(29, 31, "30000/1001").tolist() == [f * 1001 / 30000 for f in (29, 30, 31)]
    assert frame_times(0, 2, "ntsc24", start=1.0).tolist() == [1.0 + f * 1001 / 24000 for f in range(3)]
    assert frame_times(3, 3, 24).tolist() == [0.125]
    times = shutter_times([2.0], -0.25, 0.25, 24, subframes=4)
    want = [2.0 - 0.25 / 24 + (0.5 / 24) * (i + 0.5) / 4 for i in range(4)]
    assert np.allclose(times, want, rtol=0, atol=1e-15)
    warp = Channel([Key(0.0, 1.0, "linear", "linear"), Key(4.0, 3.0, "linear", "linear")])
    clip_times, rates = retime([0.0, 1.0, 2.0], warp)
    assert clip_times.tolist() == [1.0, 1.5, 2.0] and rates.tolist() == [0.5, 0.5, 0.5]
    with pytest.raises(AnimcurveError, match="frame rate"):
        frame_times(0, 1, "fast")
    with pytest.raises(AnimcurveError, match="first <= last"):
        frame_times(3, 1, 24)


def test_a_compiled_mixer_is_the_float32_formula_and_folds_copies():
    a = Clip({"x": Channel([Key(0.0, 0.0), Key(0.5, 2.0), Key(1.0, 0.0)]), "y": Channel([Key(0.0, 1.0), Key(1.0, 3.0)])}, range=(0.0, 1.0))
    b = Clip({"x": Channel([Key(0.0, 5.0), Key(1.0, -1.0)]), "y": Channel([Key(0.0, 0.0), Key(1.0, 1.0)])}, range=(0.0, 1.0))
    ca, cb = a.compile(), b.compile()
    times = np.column_stack([np.linspace(0.01, 0.99, 25), np.linspace(0.9, 0.05, 25)])
    for w in [0.0, 0.35, 1.0]:
        m = CompiledMixer(ca)
        m.add_layer(ca)
        m.add_layer(cb)
        m.set_weight(1, w)
        got = m.sample(times)
        va, vb = ca.sample(times[:, 0]), cb.sample(times[:, 1])
        # The same float32 operations: a + w (b - a), bit for bit (w = 1: b itself).
        want = vb if w == 1.0 else va + np.float32(w) * (vb - va)
        np.testing.assert_array_equal(got, want)
        # And the f64 mixer's numbers within the compiled bound.
        f64 = (1 - w) * a.evaluate(times[:, 0]) + w * b.evaluate(times[:, 1])
        np.testing.assert_allclose(got, f64, rtol=1e-5, atol=2e-6)
    m = CompiledMixer(ca)
    m.add_layer(ca)
    m.add_layer(cb, blend="additive")
    m.set_mask(1, [0.0, 1.0])
    m.set_weight(1, 0.5)
    got = m.sample(times)
    ref = cb.sample([0.0])[0]
    va, vb = ca.sample(times[:, 0]), cb.sample(times[:, 1])
    np.testing.assert_array_equal(got[:, 0], va[:, 0])
    np.testing.assert_array_equal(got[:, 1], va[:, 1] + np.float32(0.5) * (vb[:, 1] - ref[1]))
    with pytest.raises(AnimcurveError, match=r"times has 2 columns; the mixer has 1 layer \(one clip time each\)"):
        one = CompiledMixer(ca)
        one.add_layer(ca)
        one.sample(times)
    with pytest.raises(AnimcurveError, match=r"blend: expected a blend \(override, additive\), found 'mix'"):
        m.add_layer(cb, blend="mix")
    # Copies beyond the range: folded from the table (the channels do not cycle: exact).
    assert ca.fold_modes == ("exact", "exact")
    looping = Clip({"x": Channel([Key(0.0, 0.0), Key(0.5, 2.0), Key(1.0, 0.0)], before="cycle", after="bounce")}, range=(0.0, 1.0))
    compiled = looping.compile()
    assert compiled.fold_modes == ("cycle", "bounce")
    t = np.array([-2.3, 3.4, 12.6])
    np.testing.assert_allclose(compiled.sample(t)[:, 0], looping.evaluate(t)[:, 0], rtol=1e-5, atol=1e-6)
