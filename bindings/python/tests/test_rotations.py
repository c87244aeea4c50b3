"""Euler angles and quaternions against scipy.spatial.transform.Rotation, an independent
implementation: every axis order, intrinsic and extrinsic, near gimbal lock, q and -q, and
the Euler filter on every shared BVH (the rotation of every frame kept)."""
import itertools
import pathlib

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import animcurve

ORDERS = ["".join(p) for p in itertools.permutations("XYZ")]
ALL_ORDERS = ORDERS + [o.lower() for o in ORDERS]
SHARED = pathlib.Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "bvh"


def wxyz(r):
    x, y, z, w = r.as_quat().T
    return np.stack([w, x, y, z], axis=-1)


def same_rotation(a, b, tol):
    """Unit quaternions a and b (N, 4) are one rotation each: |<a, b>| = 1."""
    dots = np.abs(np.sum(a * b, axis=-1))
    return np.all(np.abs(dots - 1.0) < tol)


@pytest.mark.parametrize("order", ALL_ORDERS)
def test_euler_to_quat_is_scipys_rotation(order):
    rng = np.random.default_rng(1)
    angles = rng.uniform(-np.pi, np.pi, size=(500, 3))
    ours = animcurve.euler_to_quat(angles, order)
    theirs = wxyz(Rotation.from_euler(order, angles))
    assert same_rotation(ours, theirs, 1e-12)
    # Degrees are the same rotation.
    assert np.allclose(animcurve.euler_to_quat(np.degrees(angles), order, degrees=True), ours, atol=1e-12)


@pytest.mark.parametrize("order", ALL_ORDERS)
def test_quat_to_euler_gives_scipys_angles(order):
    rng = np.random.default_rng(2)
    r = Rotation.random(500, random_state=3)
    q = wxyz(r)
    ours = animcurve.quat_to_euler(q, order)
    theirs = r.as_euler(order)
    assert np.max(np.abs(ours - theirs)) < 1e-12
    # q and -q, and a quaternion of any length, are the same rotation.
    assert np.max(np.abs(animcurve.quat_to_euler(-q, order) - theirs)) < 1e-12
    assert np.max(np.abs(animcurve.quat_to_euler(q * rng.uniform(0.1, 10, (500, 1)), order) - theirs)) < 1e-12


@pytest.mark.parametrize("order", ALL_ORDERS)
def test_gimbal_lock_keeps_the_rotation_and_scipys_choice(order):
    # The middle angle at and within 1e-9 of +-90 degrees.
    rng = np.random.default_rng(4)
    outer = rng.uniform(-np.pi, np.pi, size=(200, 2))
    middle = np.where(rng.uniform(size=200) < 0.5, 1, -1) * (np.pi / 2 - rng.choice([0.0, 1e-12, 1e-9], 200))
    angles = np.stack([outer[:, 0], middle, outer[:, 1]], axis=-1)
    q = wxyz(Rotation.from_euler(order, angles))
    ours = animcurve.quat_to_euler(q, order)
    # The triple found turns the same way ...
    assert same_rotation(animcurve.euler_to_quat(ours, order), q, 1e-12)
    # ... and is the one scipy picks (the last angle applied set to 0).
    with pytest.warns(UserWarning, match="Gimbal lock"):
        theirs = Rotation.from_quat(np.roll(q, -1, axis=-1)).as_euler(order)
    assert np.max(np.abs(ours - theirs)) < 1e-6


def test_bad_orders_and_shapes_are_refused():
    with pytest.raises(animcurve.AnimcurveError, match="expected an Euler order"):
        animcurve.euler_to_quat([0, 0, 0], "XYX")
    with pytest.raises(animcurve.AnimcurveError, match="expected 4 numbers a row"):
        animcurve.quat_to_euler([[1, 0, 0]], "XYZ")
    with pytest.raises(animcurve.AnimcurveError, match="not a rotation"):
        animcurve.quat_to_euler([[0, 0, 0, 0]], "XYZ")


def test_the_filter_unrolls_wraps_and_flips_and_keeps_every_rotation():
    # A spin about z through 180 degrees written wrapped, then a flipped branch.
    angles = np.array([[170.0, 10.0, 5.0], [179.0, 12.0, 5.0], [-172.0, 14.0, 5.0], [-170.0 + 180, 180 - 16.0, 5.0 + 180]])
    out = animcurve.euler_filter(angles, degrees=True)
    assert np.allclose(out[:, 0], [170.0, 179.0, 188.0, 190.0])
    assert np.allclose(out[:, 1], [10.0, 12.0, 14.0, 16.0])
    for order in ALL_ORDERS:
        assert same_rotation(animcurve.euler_to_quat(out, order, True), animcurve.euler_to_quat(angles, order, True), 1e-12)


def equivalent_near(angles, ref):
    """Per row, the triple equal to `angles` as a rotation (whole turns, either branch)
    nearest `ref`, computed here with numpy (independently of the library's filter)."""
    def unwrap(t):
        return t + 360.0 * np.round((ref - t) / 360.0)

    same = unwrap(angles)
    other = unwrap(np.stack([angles[:, 0] + 180, 180 - angles[:, 1], angles[:, 2] + 180], axis=-1))
    pick = np.sum(np.abs(other - ref), axis=1) < np.sum(np.abs(same - ref), axis=1)
    return np.where(pick[:, None], other, same)


BVH_ORDER = {"Xrotation": "X", "Yrotation": "Y", "Zrotation": "Z"}


def bvh_rotations(path):
    """Each joint's three rotation columns (in file order) and its intrinsic order."""
    text = path.read_text(errors="replace").split()
    joints, at = [], 0
    while at < len(text) and text[at] != "MOTION":
        if text[at] == "CHANNELS":
            n = int(text[at + 1])
            joints.append(text[at + 2 : at + 2 + n])
            at += 2 + n
        else:
            at += 1
    frames = int(text[at + 2])
    numbers = np.array(text[at + 6 :], dtype=float).reshape(frames, -1)
    col, out = 0, []
    for chans in joints:
        rot = [i for i, c in enumerate(chans) if c in BVH_ORDER]
        if len(rot) == 3:
            out.append(("".join(BVH_ORDER[chans[i]] for i in rot), numbers[:, [col + i for i in rot]]))
        col += len(chans)
    return out


@pytest.mark.parametrize("path", sorted(SHARED.glob("*.bvh")) if SHARED.is_dir() else [], ids=lambda p: p.name)
def test_every_shared_bvh_round_trips_and_filters(path):
    for order, degrees in bvh_rotations(path):
        q = animcurve.euler_to_quat(degrees, order, degrees=True)
        back = animcurve.quat_to_euler(q, order, degrees=True)
        # The same rotation every frame; the same angles up to whole turns off gimbal lock.
        assert same_rotation(animcurve.euler_to_quat(back, order, True), q, 1e-12)
        # Off gimbal lock the angles are the file's, up to whole turns and the other branch
        # (a + 180, 180 - b, c + 180): the equivalent of `back` nearest the file's triple.
        off_lock = np.abs(np.cos(np.radians(back[:, 1]))) > 1e-6
        near = equivalent_near(back, degrees)
        assert np.max(np.abs(near - degrees)[off_lock], initial=0) < 1e-9
        filtered = animcurve.euler_filter(back, degrees=True)
        assert same_rotation(animcurve.euler_to_quat(filtered, order, True), q, 1e-12)
        # After the filter no frame jumps by more than the capture's own largest step.
        assert np.max(np.abs(np.diff(filtered, axis=0)), initial=0) <= np.max(np.abs(np.diff(degrees, axis=0)), initial=0) + 1e-6


def test_shared_data_is_there_or_the_skip_says_why():
    if not SHARED.is_dir():
        pytest.skip(f"shared data not found at {SHARED}")
    assert list(SHARED.glob("*.bvh"))


def random_keys(n, seed):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.1, 1.0, n))
    return times, wxyz(Rotation.random(n, random_state=seed))


def test_linear_is_scipys_slerp_and_its_angular_velocity():
    from scipy.spatial.transform import Slerp

    times, q = random_keys(30, 5)
    # Flip every other key: q and -q are one rotation, and each span takes the short way.
    q[::2] *= -1
    ch = animcurve.RotationChannel(times, q)
    ts = np.linspace(times[0], times[-1], 997)
    ours = ch.evaluate(ts)
    slerp = Slerp(times, Rotation.from_quat(np.roll(q, -1, axis=-1)))
    assert same_rotation(ours, wxyz(slerp(ts)), 1e-12)
    # Slerp turns at a constant rate: the relative rotation of the span over its length.
    mid = 0.5 * (times[:-1] + times[1:])
    rel = Rotation.from_quat(np.roll(q[:-1], -1, axis=-1)).inv() * Rotation.from_quat(np.roll(q[1:], -1, axis=-1))
    want = rel.as_rotvec() / np.diff(times)[:, None]
    assert np.max(np.abs(ch.angular_velocity(mid) - want)) < 1e-12


def test_nlerp_stays_within_its_documented_angle_of_slerp():
    ts = np.linspace(0.0, 1.0, 1001)
    # The bound, worked out from the two angles: nlerp at u turns 2 atan2(u sin(th/2),
    # 1 - u + u cos(th/2)), slerp u th; the largest gap is 0.00058 rad for 30 degrees,
    # 0.0161 for 90, 0.118 for 170.
    for degrees, bound in [(30.0, 0.00058), (90.0, 0.0161), (170.0, 0.118)]:
        q = wxyz(Rotation.from_euler("z", [[0.0], [degrees]], degrees=True))
        lin = animcurve.RotationChannel([0.0, 1.0], q).evaluate(ts)
        nl = animcurve.RotationChannel([0.0, 1.0], q, interpolation="nlerp").evaluate(ts)
        angle = 2 * np.arccos(np.clip(np.abs(np.sum(lin * nl, axis=1)), 0, 1))
        assert angle.max() <= bound, (degrees, angle.max())
        assert angle[0] < 1e-12 and angle[-1] < 1e-7


def test_cubic_is_gltfs_cubicspline():
    times, q = random_keys(8, 6)
    rng = np.random.default_rng(7)
    tangents = rng.normal(size=(8, 2, 4))
    ch = animcurve.RotationChannel(times, q, interpolation="cubic", tangents=tangents)
    ts = np.linspace(times[0], times[-1] - 1e-9, 500)
    # glTF 2.0, appendix C: p(t) = (2t^3 - 3t^2 + 1) v_k + td (t^3 - 2t^2 + t) b_k
    #   + (-2t^3 + 3t^2) v_k+1 + td (t^3 - t^2) a_k+1, then normalized; written here from the spec.
    k = np.searchsorted(times, ts, side="right") - 1
    td = times[k + 1] - times[k]
    u = ((ts - times[k]) / td)[:, None]
    p = ((2 * u**3 - 3 * u**2 + 1) * q[k] + td[:, None] * (u**3 - 2 * u**2 + u) * tangents[k, 1]
         + (-2 * u**3 + 3 * u**2) * q[k + 1] + td[:, None] * (u**3 - u**2) * tangents[k + 1, 0])
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    assert np.max(np.abs(ch.evaluate(ts) - p)) < 1e-12
    # The angular velocity is the derivative of that curve: a central difference agrees.
    h = 1e-6
    a, b = ch.evaluate(ts[1:-1] - h), ch.evaluate(ts[1:-1] + h)
    numeric = (Rotation.from_quat(np.roll(a, -1, axis=-1)).inv() * Rotation.from_quat(np.roll(b, -1, axis=-1))).as_rotvec() / (2 * h)
    assert np.max(np.abs(ch.angular_velocity(ts[1:-1]) - numeric)) < 1e-5


def test_rotation_channel_refusals_name_the_key():
    with pytest.raises(animcurve.AnimcurveError, match="key 1: a rotation needs a quaternion of non-zero finite length"):
        animcurve.RotationChannel([0.0, 1.0], [[1, 0, 0, 0], [0, 0, 0, 0]])
    with pytest.raises(animcurve.AnimcurveError, match="interpolation: expected linear, step, nlerp, cubic or spline"):
        animcurve.RotationChannel([0.0], [[1, 0, 0, 0]], interpolation="squad")
    with pytest.raises(animcurve.AnimcurveError, match="needs tangents"):
        animcurve.RotationChannel([0.0], [[1, 0, 0, 0]], interpolation="cubic")


def test_the_spline_passes_through_keys_with_the_velocities_its_rules_give():
    times, q = random_keys(6, 8)
    smooth = animcurve.RotationChannel(times, q, interpolation="spline")
    assert same_rotation(smooth.evaluate(times), q / np.linalg.norm(q, axis=1, keepdims=True), 1e-12)
    # C1 at inner keys: the velocity just before and just after agree.
    eps = 1e-9
    left, right = smooth.angular_velocity(times[1:-1] - eps), smooth.angular_velocity(times[1:-1] + eps)
    assert np.max(np.abs(left - right)) < 1e-5
    w = [0.3, -0.2, 0.9]
    rules = [("flat", "flat"), (w, w)] + [("smooth", "smooth")] * 4
    ruled = animcurve.RotationChannel(times, q, interpolation="spline", rules=rules)
    v = ruled.angular_velocity([times[0], times[1]])
    assert np.allclose(v[0], 0, atol=1e-12) and np.allclose(v[1], w, atol=1e-12)
    with pytest.raises(animcurve.AnimcurveError, match="rules: key 0: expected flat, linear, smooth"):
        animcurve.RotationChannel(times, q, interpolation="spline", rules=[("bent", "flat")] * 6)


@pytest.mark.parametrize("path", sorted(SHARED.glob("*.bvh"))[:2] if SHARED.is_dir() else [], ids=lambda p: p.name)
def test_rotation_tracks_of_a_bvh_clip_are_its_angles_as_rotations(path):
    clip = animcurve.load(path)
    tracks = clip.rotation_tracks()
    assert tracks
    name, order, channel = tracks[0]
    joint = name[: -len(".rotation")]
    # The joint's three angle channels, in the listed order, at each frame time.
    names = [n for n in clip.names if n.startswith(joint + ".") and n.endswith("rotation")]
    times = np.arange(len(channel)) * (clip.range[1] / max(len(channel) - 1, 1))
    angles = clip.evaluate(times)[:, [clip.names.index(n) for n in names]]
    want = wxyz(Rotation.from_euler(order, angles, degrees=True))
    assert same_rotation(channel.evaluate(times), want, 1e-9)
    assert animcurve.load(SHARED / "../cse169/sample.anim").rotation_tracks() == []


def angles_between(a, b):
    """Rotation angles (radians) between rows of unit quaternions, by scipy."""
    ra = Rotation.from_quat(np.roll(a, -1, axis=-1))
    rb = Rotation.from_quat(np.roll(b, -1, axis=-1))
    return (ra.inv() * rb).magnitude()


def test_a_clip_holds_rotation_tracks_saves_them_and_plays_them(tmp_path):
    from scipy.spatial.transform import Slerp

    times, q = random_keys(12, 8)
    clip = animcurve.Clip({"x": animcurve.Channel([animcurve.Key(0, 1)])}, range=(times[0], times[-1]))
    clip = clip.with_rotation("hip.rotation", animcurve.RotationChannel(times, q))
    assert clip.rotation_names == ["hip.rotation"] and clip.names == ["x"] and len(clip) == 1
    assert "1 rotation track," in repr(clip)
    ts = np.linspace(times[0], times[-1], 301)
    slerp = Slerp(times, Rotation.from_quat(np.roll(q, -1, axis=-1)))
    got = clip.evaluate_rotations(ts)
    assert got.shape == (301, 1, 4)
    assert np.max(angles_between(got[:, 0], wxyz(slerp(ts)))) < 1e-12
    # Saved as an .anim (version 2) and read back: the same track.
    path = tmp_path / "tracks.anim"
    clip.save(path)
    assert path.read_text().startswith("animation {\n  version 2\n")
    back = animcurve.load(path)
    assert back.rotation_names == ["hip.rotation"]
    assert np.array_equal(back.evaluate_rotations(ts), got)
    # The compiled form: one column per channel, then w x y z, within 1e-5 rad.
    compiled = clip.compile().sample(ts)
    assert compiled.shape == (301, 5)
    assert np.max(angles_between(compiled[:, 1:].astype(np.float64), got[:, 0])) <= 1e-5
    baked = clip.bake(30.0).sample(ts)
    assert np.allclose(np.linalg.norm(baked[:, 1:], axis=1), 1.0, atol=1e-6)
    with pytest.raises(KeyError, match="'x' is a channel, not a rotation track"):
        clip.rotation("x")
    with pytest.raises(IndexError, match="rotation track 3 out of range: the clip has 1 rotation track$"):
        clip.rotation(3)
    with pytest.raises(animcurve.AnimcurveError, match="already in the clip"):
        clip.with_rotation("x", animcurve.RotationChannel(times, q))


def test_players_and_mixers_run_rotation_tracks_as_scipys_slerp():
    from scipy.spatial.transform import Slerp

    def clip_of(seed):
        times, q = random_keys(10, seed)
        times = (times - times[0]) / (times[-1] - times[0])
        clip = animcurve.Clip({"x": animcurve.Channel([animcurve.Key(0, seed)])}, range=(0.0, 1.0))
        return clip.with_rotation("hip.rotation", animcurve.RotationChannel(times, q)), Slerp(
            times, Rotation.from_quat(np.roll(q, -1, axis=-1))
        )

    (a, slerp_a), (b, slerp_b) = clip_of(3), clip_of(4)
    dts = np.full(30, 0.045)
    # A looping player: each step's rotations are the track at that step's clip time.
    run = animcurve.Player(a, mode="loop").run(dts)
    clip_times = np.cumsum(dts) % 1.0
    assert run["rotations"].shape == (30, 1, 4)
    assert np.max(angles_between(run["rotations"][:, 0], wxyz(slerp_a(clip_times)))) < 1e-9
    # Two override layers at weight w: the slerp from a's rotation toward b's.
    for w in [0.0, 0.3, 1.0]:
        m = animcurve.Mixer(a)
        m.add_layer(animcurve.Player(a, mode="loop"))
        m.add_layer(animcurve.Player(b, mode="loop", speed=1.5))
        m.set_weight(1, w)
        poses, rotations = m.run(dts, rotations=True)
        assert poses.shape == (30, 1) and rotations.shape == (30, 1, 4)
        for k, t in enumerate(np.cumsum(dts)):
            ends = Rotation.concatenate([slerp_a([t % 1.0]), slerp_b([(1.5 * t) % 1.0])])
            want = Slerp([0.0, 1.0], ends)([w])
            assert angles_between(rotations[k, :1], wxyz(want))[0] < 1e-9, (w, k)
        np.testing.assert_allclose(poses[:, 0], (1 - w) * 3 + w * 4, rtol=0, atol=1e-12)


@pytest.mark.parametrize("path", sorted(SHARED.glob("*.bvh"))[:1] if SHARED.is_dir() else [], ids=lambda p: p.name)
def test_a_bvh_clip_as_rotation_tracks_is_scipys_rotation_of_each_frame(path):
    clip = animcurve.load(path)
    tracks = clip.to_rotation_tracks()
    triples = {name: (order, ch) for name, order, ch in clip.rotation_tracks()}
    assert set(triples) <= set(tracks.rotation_names)
    frames = len(next(iter(triples.values()))[1])
    times = np.arange(frames) * (clip.range[1] / (frames - 1))
    ours = tracks.evaluate_rotations(times)
    for i, name in enumerate(tracks.rotation_names):
        if name not in triples:
            continue
        order, _ = triples[name]
        joint = name[: -len(".rotation")]
        cols = [clip.names.index(n) for n in clip.names if n.startswith(joint + ".") and n.endswith("rotation")]
        want = wxyz(Rotation.from_euler(order, clip.evaluate(times)[:, cols], degrees=True))
        assert np.max(angles_between(ours[:, i], want)) < 1e-9, name
    with pytest.raises(animcurve.AnimcurveError, match="only a clip read from a BVH"):
        tracks.to_rotation_tracks()


GLTF = pathlib.Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "gltf"


@pytest.mark.skipif(not (GLTF / "Fox.glb").exists(), reason="no Fox.glb in the shared data")
def test_gltf_animations_load_by_name_with_their_rotation_tracks():
    fox = animcurve.load(GLTF / "Fox.glb")
    run = animcurve.load(f"{GLTF / 'Fox.glb'}#Run")
    assert fox.rotation_names == run.rotation_names and len(fox.rotation_names) > 10
    q = run.evaluate_rotations(np.linspace(0, run.range[1], 7))
    assert np.allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-12)
    with pytest.raises(animcurve.AnimcurveError, match="no animation 'Jump' .it has 'Survey', 'Walk', 'Run'."):
        animcurve.load(f"{GLTF / 'Fox.glb'}#Jump")
    # The names `#name` picks, listed: the Khronos sample's three, in its order.
    assert animcurve.animation_names(GLTF / "Fox.glb") == ["Survey", "Walk", "Run"]


def test_animation_names_of_a_bundled_gltf_and_a_refusal():
    testdata = pathlib.Path(__file__).resolve().parents[3] / "testdata"
    # The separate buffer file is not needed for the names.
    assert animcurve.animation_names(testdata / "external_buffer.gltf") == ["move", "turn"]
    with pytest.raises(animcurve.AnimcurveError, match="demo.anim: not a glTF .* only a glTF has named animations"):
        animcurve.animation_names(testdata / "demo.anim")


def test_rigs_pose_clips_as_the_cli_does(tmp_path):
    """Python poses through the same rig as `animcurve pose`: the very same numbers."""
    import os
    import subprocess

    root = pathlib.Path(__file__).resolve().parents[3]
    cli = os.environ.get("ANIMCURVE_BIN", str(root / "target" / "debug" / "animcurve"))
    testdata = root / "testdata"
    cases = [(testdata / "walker.skel", testdata / "walker.anim"), (testdata / "tiny.bvh", testdata / "tiny.bvh"),
             (testdata / "tiny.bvh", testdata / "tiny_turn.anim")]
    if (GLTF / "Fox.glb").exists():
        cases.append((GLTF / "Fox.glb", f"{GLTF / 'Fox.glb'}#Walk"))
    for rig_path, clip_path in cases:
        rig = animcurve.load_rig(rig_path)
        clip = animcurve.load(clip_path)
        times = [0.0, 0.3, 0.55]
        ours = rig.pose(clip, times)
        assert ours.shape == (3, len(rig.joint_names), 3)
        assert len(rig.parents) == len(rig.joint_names) and rig.parents[0] == -1
        for k, t in enumerate(times):
            lines = subprocess.run([cli, "pose", str(rig_path), str(clip_path), "--time", repr(t)],
                                   capture_output=True, text=True, check=True).stdout.splitlines()
            cli_xyz = np.array([[float(x) for x in line.split()[-3:]] for line in lines])
            assert np.array_equal(ours[k], cli_xyz), (rig_path, clip_path, t)
    with pytest.raises(animcurve.AnimcurveError, match="the rig takes"):
        animcurve.load_rig(testdata / "walker.skel").pose(animcurve.load(testdata / "demo.anim"), [0.0])


def test_a_rotation_channel_shows_its_keys_and_settings():
    times, q = random_keys(6, 21)
    ch = animcurve.RotationChannel(times, 2.0 * q, before="cycle", after="constant")
    assert np.array_equal(ch.times, times)
    assert np.max(angles_between(ch.quats, q)) < 1e-12 and np.allclose(np.linalg.norm(ch.quats, axis=1), 1.0)
    assert (ch.interpolation, ch.before, ch.after, ch.tangents) == ("linear", "cycle", "constant", None)
    assert ch.key_range == (times[0], times[-1])
    assert repr(ch) == "RotationChannel(interpolation='linear', len=6, before='cycle', after='constant')"
    # The file word "cubicspline" is taken too, and its tangents read back as given.
    tangents = np.random.default_rng(2).normal(size=(6, 2, 4))
    cubic = animcurve.RotationChannel(times, q, interpolation="cubicspline", tangents=tangents)
    assert cubic.interpolation == "cubic" and np.array_equal(cubic.tangents, tangents)
    again = animcurve.RotationChannel(cubic.times, cubic.quats, cubic.interpolation, tangents=cubic.tangents)
    assert np.array_equal(again.evaluate(times + 0.1), cubic.evaluate(times + 0.1))


def test_rotation_tracks_as_rotation_vectors_are_scipys_and_compress_under_an_angle():
    testdata = pathlib.Path(__file__).resolve().parents[3] / "testdata"
    clip = animcurve.load(str(testdata / "two_animations.gltf") + "#turn")
    vectors = clip.to_rotation_vectors(rate=60)
    assert vectors.names == ["tip.rotvec.x", "tip.rotvec.y", "tip.rotvec.z"] and vectors.rotation_names == []
    times = np.arange(31) / 60.0
    track = clip.evaluate_rotations(times)[:, 0, :]
    # At every sample, scipy's rotation vector of the track (a quarter turn: below a half
    # turn, where scipy's and the continuous one agree).
    want = Rotation.from_quat(np.roll(track, -1, axis=-1)).as_rotvec()
    assert np.max(np.abs(vectors.evaluate(times) - want)) < 1e-12
    # Compressed, each component within the angle over sqrt(3): every rotation within it.
    packed, _ = vectors.compress(1e-3, rotation_tolerance=1e-4)
    got = Rotation.from_rotvec(packed.evaluate(times))
    gap = (got * Rotation.from_quat(np.roll(track, -1, axis=-1)).inv()).magnitude()
    assert np.max(gap) <= 1e-4 + 1e-12
    with pytest.raises(animcurve.AnimcurveError, match=r"in Python, Clip.to_rotation_vectors\(\) first"):
        clip.compress(0.1)
    with pytest.raises(ValueError, match="rate"):
        clip.to_rotation_vectors(rate=0)
