"""Blender itself (bpy) evaluates F-curves against animcurve's weighted keys.

Run by `make blender-test` (not part of `make test`: bpy is a 1 GB install). Every
F-curve is built in Blender with handles of each type (FREE and ALIGNED with lengths of
their own, AUTO and AUTO_CLAMPED as Blender computes them, VECTOR), its handle points read
back and converted by Blender's own definition (a handle is its end point: weight = its
time extent, slope = its rise over that), and `fcurve.evaluate` compared with animcurve's
channel of weighted keys at 400 frames within 1e-5 (Blender evaluates in float32).

Blender shortens a segment's two handles by one factor when their lengths sum past the
segment (`BKE_fcurve_correct_bezpart`); OpenUSD and animcurve keep handles that do not
fold the curve. The FREE handles here stay within that sum, where all three agree.
"""
import random

import pytest

bpy = pytest.importorskip("bpy")

import animcurve  # noqa: E402
from animcurve import Channel, Key  # noqa: E402


def fcurve_with(keys, handle_type, rng):
    obj = bpy.data.objects.new(f"o{rng.random()}", None)
    bpy.context.scene.collection.objects.link(obj)
    for f, v in keys:
        obj.location[0] = v
        obj.keyframe_insert("location", index=0, frame=f)
    action = obj.animation_data.action
    fc = action.layers[0].strips[0].channelbag(obj.animation_data.action_slot).fcurves[0]
    points = fc.keyframe_points
    for i, kp in enumerate(points):
        kp.interpolation = "BEZIER"
        kp.handle_left_type = handle_type
        kp.handle_right_type = handle_type
        if handle_type in ("FREE", "ALIGNED"):
            t, v = kp.co
            before = t - points[i - 1].co[0] if i > 0 else 1.0
            after = points[i + 1].co[0] - t if i + 1 < len(points) else 1.0
            # Lengths that sum within each segment (see the module notes).
            left = rng.uniform(0.0, 0.5) * before
            right = rng.uniform(0.0, 0.5) * after
            slope = rng.uniform(-0.3, 0.3)
            kp.handle_left = (t - left, v - slope * left)
            kp.handle_right = (t + right, v + (slope if handle_type == "ALIGNED" else rng.uniform(-0.3, 0.3)) * right)
    fc.update()
    return fc


def channel_of(fc):
    """The F-curve's keys as weighted keys, by Blender's definition of a handle."""
    keys = []
    for kp in fc.keyframe_points:
        (t, v), (lx, ly), (rx, ry) = kp.co, kp.handle_left, kp.handle_right
        w_in, w_out = t - lx, rx - t
        s_in = (v - ly) / w_in if w_in > 0 else 0.0
        s_out = (ry - v) / w_out if w_out > 0 else 0.0
        keys.append(Key(t, v, tangent_in=s_in, tangent_out=s_out, weight_in=w_in, weight_out=w_out))
    return Channel(keys, anti_regression="none")


@pytest.mark.parametrize("handle_type", ["FREE", "ALIGNED", "AUTO", "AUTO_CLAMPED", "VECTOR"])
def test_blender_evaluates_as_animcurve(handle_type):
    rng = random.Random(handle_type)
    worst = 0.0
    for _ in range(10):
        frames = sorted(rng.sample(range(1, 120), 6))
        fc = fcurve_with([(f, rng.uniform(-2, 2)) for f in frames], handle_type, rng)
        ch = channel_of(fc)
        for i in range(400):
            f = frames[0] + (frames[-1] - frames[0]) * i / 399
            ours, theirs = ch.evaluate(f), fc.evaluate(f)
            worst = max(worst, abs(ours - theirs))
            assert abs(ours - theirs) <= 1e-5 * max(1.0, abs(theirs)), f"{handle_type} at frame {f}: {ours} vs {theirs}"
    print(f"{handle_type}: worst gap {worst:.1e}")


def test_continuous_acceleration_is_animcurves_continuous_rule():
    """Blender's AUTO handles with `auto_smoothing = 'CONT_ACCEL'` against keys with the
    `continuous` rule: Blender's slopes are scipy's clamped C2 spline's to float32; its
    handle points are float32 too, and on a two-frame segment near frame 78 their rounding
    moves its curve by up to 4.4e-5 relative, so the bound here is 1e-4."""
    rng = random.Random(3)
    worst = 0.0
    for _ in range(10):
        frames = sorted(rng.sample(range(1, 120), 7))
        keys = [(f, rng.uniform(-2, 2)) for f in frames]
        fc = fcurve_with(keys, "AUTO", rng)
        fc.auto_smoothing = "CONT_ACCEL"
        fc.update()
        ch = Channel([Key(f, v, "continuous", "continuous") for f, v in keys])
        for i in range(400):
            f = frames[0] + (frames[-1] - frames[0]) * i / 399
            gap = abs(ch.evaluate(f) - fc.evaluate(f)) / max(1.0, abs(fc.evaluate(f)))
            worst = max(worst, gap)
            assert gap <= 1e-4, f"frame {f}"
    print(f"continuous acceleration: worst relative gap {worst:.1e}")


def blender_keys_curve(keys, handle_type, extend="CONSTANT", cyclic=False):
    """An F-curve of `keys` whose handles Blender computes itself (AUTO / AUTO_CLAMPED), with
    auto smoothing "None" (Blender 5's preferences default new F-curves to "Continuous
    Acceleration", animcurve's `continuous`, tested above)."""
    fc = fcurve_with(keys, handle_type, random.Random(0))
    fc.auto_smoothing = "NONE"
    fc.extrapolation = extend
    if cyclic:
        fc.modifiers.new("CYCLES")
    fc.update()
    return fc


@pytest.mark.parametrize("handle_type,rule", [("AUTO", "blender_auto"), ("AUTO_CLAMPED", "blender_auto_clamped")])
@pytest.mark.parametrize("ends", ["CONSTANT", "LINEAR", "CYCLES"])
def test_blender_auto_rules_are_blenders_handles(handle_type, rule, ends):
    """animcurve's `blender_auto` / `blender_auto_clamped` rules, computed by animcurve from
    the keys alone, against Blender's own AUTO / AUTO_CLAMPED handles: flat ends under
    constant extrapolation, the one span's slope under linear, and across the loop's seam
    with a Cycles modifier (animcurve's `loop_tangents` on a `cycle` channel; the loop
    closes, first value = last value, where Blender's and animcurve's seams agree). Every
    handle point within 2e-5 of Blender's (its float32 coordinates, up to frame 120), and
    values within 2e-5 relative over the keys and a quarter of the range beyond each end
    (float32 times near frame 120 are 7.6e-6 apart)."""
    rng = random.Random(f"{rule}{ends}")
    worst, worst_handle = 0.0, 0.0
    for _ in range(10):
        frames = sorted(rng.sample(range(1, 120), 7))
        keys = [(f, rng.uniform(-2, 2)) for f in frames]
        if ends == "CYCLES":
            keys[-1] = (keys[-1][0], keys[0][1])
        fc = blender_keys_curve(keys, handle_type, "LINEAR" if ends == "LINEAR" else "CONSTANT", ends == "CYCLES")
        mode = {"CONSTANT": "constant", "LINEAR": "linear", "CYCLES": "cycle"}[ends]
        ch = Channel([Key(f, v, rule, rule) for f, v in keys], before=mode, after=mode, loop_tangents=ends == "CYCLES")
        for k, kp in zip(ch.keys, fc.keyframe_points):
            ours_in = (k.time - k.weight_in, k.value - k.tangent_in * k.weight_in)
            ours_out = (k.time + k.weight_out, k.value + k.tangent_out * k.weight_out)
            for a, b in [(ours_in, kp.handle_left), (ours_out, kp.handle_right)]:
                gap = max(abs(a[0] - b[0]), abs(a[1] - b[1]))
                worst_handle = max(worst_handle, gap)
                assert gap <= 2e-5, f"{rule} with {ends} ends: key at frame {k.time} handle {a} vs Blender's {tuple(b)}"
        span = frames[-1] - frames[0]
        for i in range(600):
            f = frames[0] - span / 4 + 1.5 * span * i / 599
            ours, theirs = ch.evaluate(f), fc.evaluate(f)
            gap = abs(ours - theirs) / max(1.0, abs(theirs))
            worst = max(worst, gap)
            assert gap <= 2e-5, f"{rule} with {ends} ends at frame {f}: {ours} vs {theirs}"
    print(f"{rule} ({ends}): worst handle gap {worst_handle:.1e}, worst relative value gap {worst:.1e}")


def test_continuous_acceleration_around_a_cycle_is_the_looped_continuous_rule():
    """Blender's AUTO handles with Continuous Acceleration and a Cycles modifier (its
    cycle-aware smoothing) against `continuous` keys on a `cycle` channel with loop
    tangents: one periodic C2 run. Closed loops (first value = last value); the bound is
    the other Continuous Acceleration test's 1e-4 (Blender's float32 handle points)."""
    rng = random.Random(11)
    worst = 0.0
    for _ in range(10):
        frames = sorted(rng.sample(range(1, 120), 7))
        keys = [(f, rng.uniform(-2, 2)) for f in frames]
        keys[-1] = (keys[-1][0], keys[0][1])
        fc = fcurve_with(keys, "AUTO", rng)
        fc.auto_smoothing = "CONT_ACCEL"
        fc.modifiers.new("CYCLES")
        fc.update()
        ch = Channel([Key(f, v, "continuous", "continuous") for f, v in keys], before="cycle", after="cycle", loop_tangents=True)
        span = frames[-1] - frames[0]
        for i in range(600):
            f = frames[0] - span / 2 + 2 * span * i / 599
            gap = abs(ch.evaluate(f) - fc.evaluate(f)) / max(1.0, abs(fc.evaluate(f)))
            worst = max(worst, gap)
            assert gap <= 1e-4, f"frame {f}: {ch.evaluate(f)} vs {fc.evaluate(f)}"
    print(f"continuous acceleration around a cycle: worst relative gap {worst:.1e}")
