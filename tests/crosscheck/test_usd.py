"""OpenUSD itself (usd-core: pxr.Usd, pxr.Ts) checks animcurve's .usda both ways.

- Export: a museum of channels (every tangent rule, fixed slopes, steps, jumps, every
  extrapolation mode on both sides) written by `animcurve convert x.anim x.usda`; OpenUSD
  opens the layer and `attr.Get(t * timeCodesPerSecond)` equals `animcurve eval x.anim`
  within 1e-9 at key times, between keys and far into every extrapolation.
- Import: splines authored with pxr.Ts (Hermite knots, held / linear / curve segments,
  dual-valued knots, every extrapolation mode including USD's own `linear` and
  `sloped`), exported by OpenUSD; `animcurve eval` of that layer equals `Get`.
- Bezier splines (handles of any length; regressive ones shortened by keep ratio, as
  OpenUSD's evaluation does) read and write as weighted tangents.
- Rotation tracks as quaternion time samples: OpenUSD's slerp of them equals animcurve's
  track at and between keys.
"""
import json
import math
import random

import numpy as np
import pytest

Usd = pytest.importorskip("pxr.Usd")
from pxr import Gf, Sdf, Ts, Vt  # noqa: E402

RULES = ["smooth", "linear", "flat", "clamped", "mean", "0.7", "-1.5"]
MODES = ["constant", "linear", "cycle", "cycle_offset", "bounce"]


def museum_anim(path):
    """An .anim v2 of channels over every rule pair and extrapolation pair, some with steps
    and jumps; returns each channel's (before mode, after mode, first key time, last key time)."""
    rng = random.Random(169)
    channels = []
    ranges = []
    for i in range(45):
        before, after = MODES[i % 5], MODES[(i // 5) % 5]
        n = 2 + i % 5
        times = sorted(rng.sample(range(1, 32), n))
        keys = []
        for k, t in enumerate(times):
            rin = rng.choice(RULES)
            rout = "step" if (i % 7 == 3 and k < n - 1) else rng.choice(RULES)
            keys.append(f"{t / 8} {rng.uniform(-3, 3):.6f} {rin} {rout}")
            if i % 6 == 2 and k == n // 2:
                # A jump: a second key at the same time.
                keys.append(f"{t / 8} {rng.uniform(-3, 3):.6f} {rng.choice(RULES)} {rng.choice(RULES)}")
        ranges.append((before, after, times[0] / 8, times[-1] / 8))
        body = "\n".join(f"      {k}" for k in keys)
        channels.append(
            f"  channel {i} {{\n    name museum.c{i}\n    extrapolate {before} {after}\n"
            f"    keys {len(keys)} {{\n{body}\n    }}\n  }}"
        )
    text = "animation {\n  version 2\n  range 0 4\n  numchannels %d\n%s\n}\n" % (len(channels), "\n".join(channels))
    path.write_text(text)
    return ranges


def is_seam(t, t0, t1, loops_before, loops_after):
    """True at the seams of a loop: T1 + kD (k >= 0) after, T0 - kD (k >= 1) before."""
    d = t1 - t0
    if d <= 0:
        return False
    k_after, k_before = (t - t1) / d, (t0 - t) / d
    return (loops_after and k_after >= 0 and k_after == int(k_after)) or (
        loops_before and k_before >= 1 and k_before == int(k_before)
    )


def compare(attr, rate, rows, column, seam, sides):
    """OpenUSD's `attr.Get(t * rate)` against our values at each row: within 1e-9, except
    at a loop's seams (`seam(t)`), where it must be one of `sides(r)` (the two sides).
    Returns (worst relative gap, seams seen)."""
    worst, seams = 0.0, 0
    for r, row in enumerate(rows):
        t = row["time"]
        usd = attr.Get(t * rate)
        want = row["values"][column]
        # The one difference (docs/semantics.md): at the seams of a loop (T1 + kD after,
        # T0 - kD before) where the curve is discontinuous, each takes one side.
        if seam(t):
            assert any(abs(usd - v) <= 1e-9 * max(1.0, abs(v)) for v in sides(r)), f"{attr.GetName()} at the seam {t}"
            seams += 1
            continue
        gap = abs(usd - want) / max(1.0, abs(want))
        worst = max(worst, gap)
        assert gap <= 1e-9, f"{attr.GetName()} at t={t}: animcurve {want}, OpenUSD {usd}"
    return worst, seams


def eval_json(run_cli, path, times, *extra):
    tf = path.parent / (path.name + ".times")
    tf.write_text("\n".join(repr(t) for t in times))
    return json.loads(run_cli("eval", path, "--times-file", tf, "--json", *extra))


def probe_times():
    """Keys sit on eighths in [1/8, 31/8]; probe every sixteenth (keys and between them)
    and far outside. Binary fractions, so seconds times 24 time codes are exact: a held
    segment's jump is probed exactly at its knot on both sides (one rounding of `t * 24`
    would land a step's probe on either side of it)."""
    ts = [k / 16 for k in range(-40, 80)]
    ts += [-7.3125, -3.875, 5.5625, 9.125, 13.6875, 41.25]
    return sorted(ts)


def test_openusd_plays_every_exported_channel_as_animcurve_does(tmp_path, run_cli):
    src = tmp_path / "museum.anim"
    ranges = museum_anim(src)
    layer = tmp_path / "museum.usda"
    run_cli("convert", src, layer)
    stage = Usd.Stage.Open(str(layer))
    rate = stage.GetTimeCodesPerSecond()
    assert rate == 24
    prim = stage.GetPrimAtPath("/Clip")
    times = probe_times()
    ours = eval_json(run_cli, src, times)
    names = ours["channel_names"]
    assert len(names) == 45
    left = eval_json(run_cli, src, times, "--left")["rows"]
    loops = ("cycle", "cycle_offset", "bounce")
    worst, seams = 0.0, 0
    for c, name in enumerate(names):
        attr = prim.GetAttribute(name.replace(".", "_"))
        assert attr.HasSpline(), name
        assert attr.GetCustomDataByKey("animcurve")["name"] == name
        before, after, t0, t1 = ranges[c]
        ends = [v["values"][0] for v in eval_json(run_cli, src, [t0, t1], "--channel", name)["rows"]]
        ends += [v["values"][0] for v in eval_json(run_cli, src, [t1], "--channel", name, "--left")["rows"]]
        w, n = compare(
            attr,
            rate,
            ours["rows"],
            c,
            lambda t: is_seam(t, t0, t1, before in loops, after in loops),
            lambda r: [ours["rows"][r]["values"][c], left[r]["values"][c], *ends],
        )
        worst, seams = max(worst, w), seams + n
    print(f"45 channels x {len(times)} times: worst relative gap {worst:.2e}; {seams} loop seams")


def authored_layer(path, rng):
    """Splines authored with pxr.Ts, every knot and extrapolation kind; returns the stage."""
    stage = Usd.Stage.CreateNew(str(path))
    stage.SetTimeCodesPerSecond(24)
    prim = stage.DefinePrim("/Rig", "Scope")
    modes = [
        Ts.Extrapolation(Ts.ExtrapHeld),
        Ts.Extrapolation(Ts.ExtrapLinear),
        Ts.Extrapolation(Ts.ExtrapLoopRepeat),
        Ts.Extrapolation(Ts.ExtrapLoopReset),
        Ts.Extrapolation(Ts.ExtrapLoopOscillate),
    ]
    sloped = Ts.Extrapolation(Ts.ExtrapSloped)
    sloped.slope = -0.25
    modes.append(sloped)
    interps = [Ts.InterpCurve, Ts.InterpLinear, Ts.InterpHeld]
    for i in range(36):
        spline = Ts.Spline()
        spline.SetCurveType(Ts.CurveTypeHermite)
        t = 0.0
        for k in range(2 + i % 4):
            # Multiples of 1.5 time codes: seconds (at 24 per second) are sixteenths, exact.
            t += rng.choice([3.0, 4.5, 6.0, 12.0])
            knot = Ts.Knot()
            knot.SetTime(t)
            knot.SetValue(rng.uniform(-2, 2))
            if i % 5 == 1 and k == 1:
                knot.SetPreValue(rng.uniform(-2, 2))
            knot.SetNextInterpolation(interps[(i + k) % 3] if i % 4 else Ts.InterpCurve)
            knot.SetPreTanSlope(rng.uniform(-0.3, 0.3))
            knot.SetPostTanSlope(rng.uniform(-0.3, 0.3))
            spline.SetKnot(knot)
        spline.SetPreExtrapolation(modes[i % 6])
        spline.SetPostExtrapolation(modes[(i // 6) % 6])
        prim.CreateAttribute(f"a{i}", Sdf.ValueTypeNames.Double).SetSpline(spline)
    stage.GetRootLayer().Save()
    return stage


def test_a_layer_openusd_wrote_reads_to_openusds_numbers(tmp_path, run_cli):
    layer = tmp_path / "authored.usda"
    stage = authored_layer(layer, random.Random(24))
    rate = stage.GetTimeCodesPerSecond()
    prim = stage.GetPrimAtPath("/Rig")
    times = sorted([k / 32 - 2.0 for k in range(0, 200)] + [11.3125, 17.875, -9.5])
    ours = eval_json(run_cli, layer, times)
    left = eval_json(run_cli, layer, times, "--left")["rows"]
    assert ours["channel_names"] == [f"Rig.a{i}" for i in range(36)]
    loops = (Ts.ExtrapLoopRepeat, Ts.ExtrapLoopReset, Ts.ExtrapLoopOscillate)
    worst, seams = 0.0, 0
    for c, name in enumerate(ours["channel_names"]):
        attr = prim.GetAttribute(name.split(".")[1])
        spline = attr.GetSpline()
        knots = sorted(spline.GetKnots())  # a KnotMap iterates its knot times
        t0, t1 = knots[0] / rate, knots[-1] / rate
        loop_before = spline.GetPreExtrapolation().mode in loops
        loop_after = spline.GetPostExtrapolation().mode in loops
        w, n = compare(
            attr,
            rate,
            ours["rows"],
            c,
            lambda t: is_seam(t, t0, t1, loop_before, loop_after),
            lambda r: [ours["rows"][r]["values"][c], left[r]["values"][c], attr.Get(knots[0]), attr.Get(knots[-1])],
        )
        worst, seams = max(worst, w), seams + n
    print(f"36 authored splines x {len(times)} times: worst relative gap {worst:.2e}; {seams} loop seams")


def test_bezier_splines_read_and_write_as_weighted_tangents(tmp_path, run_cli):
    """Bezier splines authored with pxr.Ts (handles of any length, regressive ones
    included) read to OpenUSD's values and slopes; weighted keys written by animcurve
    play in OpenUSD as in animcurve."""
    rng = random.Random(7)
    stage = Usd.Stage.CreateNew(str(tmp_path / "bezier.usda"))
    stage.SetTimeCodesPerSecond(24)
    prim = stage.DefinePrim("/A", "Scope")
    for c in range(20):
        with Ts.AntiRegressionAuthoringSelector(Ts.AntiRegressionNone):
            spline = Ts.Spline()
            spline.SetCurveType(Ts.CurveTypeBezier)
            times = [0.0]
            for _ in range(2 + c % 4):
                times.append(times[-1] + rng.choice([3.0, 6.0, 12.0]))
            for k, t in enumerate(times):
                knot = Ts.Knot()
                knot.SetTime(t)
                knot.SetValue(rng.uniform(-2, 2))
                knot.SetNextInterpolation(Ts.InterpCurve)
                before = t - times[k - 1] if k > 0 else 1.0
                after = times[k + 1] - t if k + 1 < len(times) else 1.0
                # Short, long and zero-length handles; past the opposite knot too (some
                # of those fold the curve back: OpenUSD plays them by keep ratio).
                lengths = [0.0, 0.1, 0.5, 0.9, 1.0, 1.2, 1.6, 2.5]
                knot.SetPreTanWidth(rng.choice(lengths) * before)
                knot.SetPostTanWidth(rng.choice(lengths) * after)
                knot.SetPreTanSlope(rng.uniform(-0.3, 0.3))
                knot.SetPostTanSlope(rng.uniform(-0.3, 0.3))
                spline.SetKnot(knot)
        prim.CreateAttribute(f"b{c}", Sdf.ValueTypeNames.Double).SetSpline(spline)
    stage.GetRootLayer().Save()
    times = [k / 64 - 0.5 for k in range(0, 200)]
    values = eval_json(run_cli, tmp_path / "bezier.usda", times)
    slopes = eval_json(run_cli, tmp_path / "bezier.usda", times, "--derivative")
    def keep_ratio_exact(spline, tc):
        """The value at tc of the segment with its handles shortened by keep ratio
        (OpenUSD's formula), by bisection in exact rationals."""
        from fractions import Fraction as F

        knots = sorted(spline.GetKnots())
        a, b = next((a, b) for a, b in zip(knots, knots[1:]) if a <= tc < b)
        k0, k1 = spline.GetKnots()[a], spline.GetKnots()[b]
        d = b - a
        l0, l1 = k0.GetPostTanWidth() / d, k1.GetPreTanWidth() / d
        if l0 < 1e-6:
            l1 = 1 - 1e-5
        elif l1 < 1e-6:
            l0 = 1 - 1e-5
        else:
            r = l0 / l1
            end = (math.sqrt(r) + r + 1) / (r * r + r + 1)
            l0, l1 = r * end - 1e-5, end - 1e-5
        w0, w1 = l0 * d, l1 * d
        xs = [F(a), F(a) + F(w0), F(b) - F(w1), F(b)]
        v0, v1 = k0.GetValue(), k1.GetValue()
        ys = [F(v0), F(v0) + F(k0.GetPostTanSlope()) * F(w0), F(v1) - F(k1.GetPreTanSlope()) * F(w1), F(v1)]

        def bern(p, u):
            v = 1 - u
            return v * v * v * p[0] + 3 * v * v * u * p[1] + 3 * v * u * u * p[2] + u * u * u * p[3]

        lo, hi, target = F(0), F(1), F(tc)
        for _ in range(80):
            m = (lo + hi) / 2
            if bern(xs, m) < target:
                lo = m
            else:
                hi = m
        return float(bern(ys, (lo + hi) / 2))

    def regressive(spline, tc):
        """Whether the segment at tc folds back in time (OpenUSD's ellipse test)."""
        knots = sorted(spline.GetKnots())
        for a, b in zip(knots, knots[1:]):
            if a <= tc < b:
                d = b - a
                l0 = spline.GetKnots()[a].GetPostTanWidth() / d
                l1 = spline.GetKnots()[b].GetPreTanWidth() / d
                if l0 <= 1 and l1 <= 1:
                    return False
                x, y = l0 + 1e-6, l1 + 1e-6
                return x * x + y * y - 2 * (x + y) + x * y + 1 > 0
        return False

    worst, worst_regressive = 0.0, 0.0
    for c, name in enumerate(values["channel_names"]):
        attr = prim.GetAttribute(name.split(".")[1])
        spline = attr.GetSpline()
        for row, slope in zip(values["rows"], slopes["rows"]):
            tc = row["time"] * 24
            gap = abs(row["values"][c] - attr.Get(tc)) / max(1.0, abs(attr.Get(tc)))
            # A regressive segment, shortened to just inside the limit (keep ratio), has a
            # near-vertical where OpenUSD's own solve is good to about 2e-5: there ours is
            # held to an exact rational evaluation of the same shortened handles (1e-12)
            # and to OpenUSD within 1e-4; every other span to OpenUSD within 1e-9.
            if regressive(spline, tc):
                exact = keep_ratio_exact(spline, tc)
                assert abs(row["values"][c] - exact) <= 1e-12 * max(1.0, abs(exact)), f"{name} at {tc}"
                worst_regressive = max(worst_regressive, gap)
                assert gap <= 1e-4, f"{name} at t={row['time']} (regressive segment)"
                continue
            worst = max(worst, gap)
            assert gap <= 1e-9, f"{name} at t={row['time']}: animcurve {row['values'][c]}, OpenUSD {attr.Get(tc)}"
            # Slopes per second: OpenUSD's are per time code. (At a zero-length handle's
            # knot the slope is a limit; inside segments it is the curve's.)
            if tc not in spline.GetKnots():
                want = spline.EvalDerivative(tc) * 24
                assert abs(slope["values"][c] - want) <= 1e-7 * max(1.0, abs(want)), f"{name} slope at {tc}"
    print(
        f"20 Bezier splines x {len(times)} times: worst relative gap {worst:.1e}, "
        f"{worst_regressive:.1e} on regressive segments"
    )

    # Written by animcurve: keys with weighted handles, played by OpenUSD.
    src = tmp_path / "weighted.anim"
    src.write_text("""animation {
  version 2
  numchannels 1
  channel 0 {
    name w
    extrapolate constant cycle
    keys 3 {
      0 0 0 0.5 weights - 0.4
      1 2 -1 -1 weights 0.05 0.7
      2 1 0 0 weights 1 -
    }
  }
}
""")
    run_cli("convert", src, tmp_path / "weighted.usda")
    layer = Usd.Stage.Open(str(tmp_path / "weighted.usda"))
    attr = layer.GetPrimAtPath("/Clip").GetAttribute("w")
    ours = eval_json(run_cli, src, times)
    for row in ours["rows"]:
        if is_seam(row["time"], 0.0, 2.0, False, True):
            continue  # the loop seam's one documented difference (see the museum test)
        usd = attr.Get(row["time"] * 24)
        assert abs(usd - row["values"][0]) <= 1e-9 * max(1.0, abs(usd)), f"t={row['time']}: {row['values'][0]} vs {usd}"



def test_rotation_tracks_are_quaternion_samples_openusd_slerps(tmp_path, run_cli):
    src = tmp_path / "turns.anim"
    # One slerp track (exact as samples) and one cubic track (written as samples within 1e-6 rad).
    h = math.sqrt(0.5)
    src.write_text(f"""animation {{
  version 2
  range 0 2
  numchannels 0
  numrotations 2
  rotation knee.rotation {{
    interpolation linear
    keys 3 {{
      0 1 0 0 0
      1 {h} 0 0 {h}
      2 0 0 1 0
    }}
  }}
  rotation hip.rotation {{
    interpolation cubicspline
    keys 2 {{
      0 1 0 0 0  0 0 0 0  0 0.5 0 0
      2 {h} {h} 0 0  0 0.2 0 0  0 0 0 0
    }}
  }}
}}
""")
    layer = tmp_path / "turns.usda"
    said = run_cli("convert", src, layer)
    assert "hip.rotation: a cubicspline track as slerp time samples" in said
    stage = Usd.Stage.Open(str(layer))
    rate = stage.GetTimeCodesPerSecond()
    prim = stage.GetPrimAtPath("/Clip")
    times = [k / 16 for k in range(0, 33)] + [-1.0, 3.5]
    ours = eval_json(run_cli, src, times)
    for k, name in enumerate(ours["rotation_tracks"]):
        attr = prim.GetAttribute(name.replace(".", "_"))
        tolerance = 1e-9 if name == "knee.rotation" else 1.1e-6
        for row in ours["rows"]:
            q = attr.Get(row["time"] * rate)
            usd = np.array([q.GetReal(), *q.GetImaginary()])
            want = np.array(row["rotations"][k])
            angle = 2 * math.asin(min(1.0, math.sqrt(max(0.0, 1 - float(np.dot(usd, want)) ** 2))))
            assert angle <= tolerance, f"{name} at t={row['time']}: {angle} rad"


def posed(run_cli, rig, clip, t):
    """`animcurve pose` at t: {joint: (x, y, z)}."""
    rows = [line.split() for line in run_cli("pose", rig, clip, "--time", repr(t)).splitlines()]
    return {r[0]: np.array([float(x) for x in r[1:4]]) for r in rows}


@pytest.mark.parametrize("case", ["walker", "131_01"])
def test_a_rig_as_usdskel_poses_in_openusd_as_in_animcurve(tmp_path, run_cli, case):
    from pxr import UsdGeom, UsdSkel

    from conftest import ROOT

    if case == "walker":
        rig, clip, rate = ROOT / "testdata" / "walker.skel", ROOT / "testdata" / "walker.anim", 24.0
        extra = ["--skel", rig, "--rate", "24"]
    else:
        rig = clip = ROOT.parent / "shared" / "data" / "bvh" / "131_01.bvh"
        if not rig.exists():
            pytest.skip(f"shared data not found at {rig}")
        rate, extra = 1 / 0.0083333, []
    layer = tmp_path / f"{case}.usda"
    said = run_cli("convert", clip, layer, "--usd-skel", *extra)
    assert "as a UsdSkel skeleton" in said
    stage = Usd.Stage.Open(str(layer))
    # Y up in meters, said by the layer (USD's fallback is centimetres, which shrinks
    # the character a hundredfold in a reader that scales by it, as Blender's does).
    assert stage.HasAuthoredMetadata("metersPerUnit") and UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.HasAuthoredMetadata("upAxis") and UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    skel = UsdSkel.Skeleton(stage.GetPrimAtPath("/Character/Skeleton"))
    query = UsdSkel.Cache().GetSkelQuery(skel)
    assert query, "OpenUSD found no skeleton query"
    names = [str(j).split("/")[-1] for j in query.GetJointOrder()]
    tcps = stage.GetTimeCodesPerSecond()
    worst = 0.0
    for frame in [0, 1, 7, 24, 100, 500]:
        t = frame / rate
        if t > stage.GetEndTimeCode() / tcps:
            continue
        ours = posed(run_cli, rig, clip, t)
        xforms = query.ComputeJointSkelTransforms(Usd.TimeCode(t * tcps))
        for name, m in zip(names, xforms):
            usd = np.array(m.ExtractTranslation())
            gap = float(np.max(np.abs(usd - ours[name]) / (1.0 + np.abs(ours[name]))))
            worst = max(worst, gap)
            # float3 translations and quatf rotations: float32 precision.
            assert gap <= 1e-5, f"{case} {name} at frame {frame}: OpenUSD {usd}, animcurve {ours[name]}"
    print(f"{case}: {len(names)} joints, worst relative gap {worst:.1e}")


def test_auto_ease_keys_are_openusds_auto_ease(tmp_path, run_cli):
    """Keys with the `auto_ease` rule against knots with OpenUSD's TangentAlgorithmAutoEase
    (Maya's auto ease): the same slopes, so the same curve, within 1e-9."""
    rng = random.Random(2024)
    channels, splines = [], []
    for c in range(24):
        knots, t = [], 0.0
        for k in range(3 + c % 5):
            t += rng.choice([0.25, 0.5, 1.0, 1.75, 3.0])
            pre = rng.uniform(-2, 2) if (c % 4 == 1 and k == 2) else None
            knots.append((t, rng.uniform(-2, 2), pre))
        with Ts.AntiRegressionAuthoringSelector(Ts.AntiRegressionNone):
            spline = Ts.Spline()
            spline.SetCurveType(Ts.CurveTypeHermite)
            for t, v, pre in knots:
                knot = Ts.Knot()
                knot.SetTime(t)
                knot.SetValue(v)
                if pre is not None:
                    knot.SetPreValue(pre)
                knot.SetNextInterpolation(Ts.InterpCurve)
                knot.SetPreTanAlgorithm(Ts.TangentAlgorithmAutoEase)
                knot.SetPostTanAlgorithm(Ts.TangentAlgorithmAutoEase)
                spline.SetKnot(knot)
        splines.append(spline)
        # A dual-valued knot is a jump: the earlier key holds the value before.
        lines = []
        for t, v, pre in knots:
            if pre is not None:
                lines.append(f"{t!r} {pre!r} auto_ease auto_ease")
            lines.append(f"{t!r} {v!r} auto_ease auto_ease")
        body = "\n      ".join(lines)
        channels.append(f"  channel {c} {{\n    name c{c}\n    keys {len(lines)} {{\n      {body}\n    }}\n  }}")
    src = tmp_path / "ease.anim"
    src.write_text("animation {\n  version 2\n  numchannels %d\n%s\n}\n" % (len(channels), "\n".join(channels)))
    times = [k / 16 for k in range(-8, 300)]
    values = eval_json(run_cli, src, times)["rows"]
    slopes = eval_json(run_cli, src, times, "--derivative")["rows"]
    worst = 0.0
    for c, spline in enumerate(splines):
        for row, slope in zip(values, slopes):
            t = row["time"]
            for ours, usd in [(row["values"][c], spline.Eval(t)), (slope["values"][c], spline.EvalDerivative(t))]:
                gap = abs(ours - usd) / max(1.0, abs(usd))
                worst = max(worst, gap)
                assert gap <= 1e-9, f"c{c} at t={t}: animcurve {ours}, OpenUSD {usd}"
    print(f"24 auto-ease channels x {len(times)} times (values and slopes): worst relative gap {worst:.1e}")


def test_markers_are_the_clip_prims_custom_data_both_ways(tmp_path, run_cli):
    from conftest import ROOT

    walker = (ROOT / "testdata" / "walker.anim").read_text()
    marked = tmp_path / "marked.anim"
    marked.write_text(walker.replace("animation {\n", "animation {\n  version 2\n  marker step 0.25\n  marker land 0.7\n", 1))
    # Written by animcurve: OpenUSD reads the names and the times in time codes.
    for layer, extra in [(tmp_path / "m.usda", ["--time-codes-per-second", "30"]), (tmp_path / "s.usda", ["--usd-skel", "--skel", ROOT / "testdata" / "walker.skel"])]:
        said = run_cli("convert", marked, layer, *extra)
        assert "are not written" not in said, said
        stage = Usd.Stage.Open(str(layer))
        prim = stage.GetPrimAtPath("/Clip" if "--usd-skel" not in extra else "/Character")
        tcps = stage.GetTimeCodesPerSecond()
        assert list(prim.GetCustomDataByKey("animcurve:markerNames")) == ["step", "land"]
        assert [t / tcps for t in prim.GetCustomDataByKey("animcurve:markerTimes")] == pytest.approx([0.25, 0.7], abs=1e-12)
    # Authored by OpenUSD (out of time order, at 24 time codes a second): read as markers.
    layer = tmp_path / "authored.usda"
    stage = Usd.Stage.CreateNew(str(layer))
    stage.SetTimeCodesPerSecond(24)
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(48)
    prim = stage.DefinePrim("/Anim", "Scope")
    attr = prim.CreateAttribute("x", Sdf.ValueTypeNames.Double)
    spline = Ts.Spline()
    for t, v in [(0.0, 0.0), (48.0, 1.0)]:
        knot = Ts.Knot()
        knot.SetTime(t)
        knot.SetValue(v)
        spline.SetKnot(knot)
    attr.SetSpline(spline)
    prim.SetCustomDataByKey("animcurve:markerNames", Vt.StringArray(["land", "step"]))
    prim.SetCustomDataByKey("animcurve:markerTimes", Vt.DoubleArray([36.0, 12.0]))
    stage.Save()
    info = json.loads(run_cli("info", layer, "--json"))
    assert info["markers"] == [{"name": "step", "time": 0.5}, {"name": "land", "time": 1.5}]


def test_a_usdskel_authored_by_openusd_poses_in_animcurve_as_in_openusd(tmp_path, run_cli):
    """A UsdSkel character authored with OpenUSD's own API (Z up, centimetres, 30 time codes
    a second): rest transforms with rotation and uneven scale, an animation of some joints
    only (the others keep their rest), listed in another order than the skeleton's, sampled
    at uneven time codes, two joints sharing a name. animcurve reads the layer as a rig and
    a clip; every joint's position at and between the samples and past both ends is
    OpenUSD's skeleton-space one (`ComputeJointSkelTransforms`), turned to Y up and meters
    as the reader says: `(x, z, -y) / 100`. Within 1e-5 relative at the samples and outside
    them, as the test above (OpenUSD poses float samples in float). Between samples 2e-3 of
    the figure's size: OpenUSD rounds an interpolated `half3` scale to a half again (a scale
    between 1.0361 and 0.8965 a tenth of the way is 1.02246 there, 1.02217 interpolated),
    which moves a joint here by up to 7.6e-4 of the figure (3.5e-7 with scales that do not
    change); a slerp taken as a normalized lerp would miss by 1e-2."""
    from pxr import UsdGeom, UsdSkel

    rng = random.Random(31)
    layer = tmp_path / "authored.usda"
    stage = Usd.Stage.CreateNew(str(layer))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 0.01)
    stage.SetTimeCodesPerSecond(30)
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(40)
    UsdSkel.Root.Define(stage, "/Char")
    skel = UsdSkel.Skeleton.Define(stage, "/Char/Skel")
    joints = ["hips", "hips/spine", "hips/spine/head", "hips/leg_l", "hips/leg_l/foot", "hips/leg_r", "hips/leg_r/foot"]
    skel.CreateJointsAttr(joints)

    def unit_quat():
        q = [rng.gauss(0, 1) for _ in range(4)]
        n = math.sqrt(sum(c * c for c in q))
        return Gf.Quatd(q[0] / n, q[1] / n, q[2] / n, q[3] / n)

    def transform(translate, rotate, scale):
        m = Gf.Matrix4d().SetScale(Gf.Vec3d(*scale))
        return m * Gf.Matrix4d().SetRotate(rotate) * Gf.Matrix4d().SetTranslate(Gf.Vec3d(*translate))

    rest = [transform([rng.uniform(-40, 40) for _ in range(3)], unit_quat(), [rng.uniform(0.7, 1.4) for _ in range(3)]) for _ in joints]
    skel.CreateRestTransformsAttr(Vt.Matrix4dArray(rest))
    anim = UsdSkel.Animation.Define(stage, "/Char/Skel/Anim")
    animated = ["hips/leg_l", "hips", "hips/spine/head", "hips/leg_l/foot"]
    anim.CreateJointsAttr(animated)
    base = {j: unit_quat() for j in animated}
    translations, rotations, scales = anim.CreateTranslationsAttr(), anim.CreateRotationsAttr(), anim.CreateScalesAttr()
    codes = [0, 5, 12, 20, 33, 40]
    for code in codes:
        translations.Set(Vt.Vec3fArray([Gf.Vec3f(*[rng.uniform(-30, 30) for _ in range(3)]) for _ in animated]), code)
        turned = []
        for j in animated:
            # A small turn from each joint's own base, so consecutive samples are near.
            axis = Gf.Vec3d(*[rng.gauss(0, 1) for _ in range(3)]).GetNormalized()
            q = Gf.Rotation(axis, rng.uniform(-40, 40)).GetQuat() * base[j]
            turned.append(Gf.Quatf(q.GetReal(), Gf.Vec3f(q.GetImaginary())))
        rotations.Set(Vt.QuatfArray(turned), code)
        scales.Set(Vt.Vec3hArray([Gf.Vec3h(*[rng.uniform(0.8, 1.25) for _ in range(3)]) for _ in animated]), code)
    UsdSkel.BindingAPI.Apply(skel.GetPrim()).CreateAnimationSourceRel().SetTargets([anim.GetPath()])
    stage.Save()

    reopened = Usd.Stage.Open(str(layer))
    query = UsdSkel.Cache().GetSkelQuery(UsdSkel.Skeleton(reopened.GetPrimAtPath("/Char/Skel")))
    assert query, "OpenUSD found no skeleton query"
    names = [j if j.endswith("foot") else j.split("/")[-1] for j in joints]
    time_codes = [k / 2 for k in range(-6, 2 * 40 + 7)]
    times = tmp_path / "times.txt"
    times.write_text("\n".join(repr(c / 30) for c in time_codes))
    rows = [line.split() for line in run_cli("pose", layer, layer, "--times-file", times).splitlines()]
    ours = {(float(r[0]), r[1]): np.array([float(x) for x in r[2:5]]) for r in rows}
    worst = {True: 0.0, False: 0.0}
    for code in time_codes:
        xforms = query.ComputeJointSkelTransforms(Usd.TimeCode(min(max(code, 0), 40)))
        for name, m in zip(names, xforms):
            x, y, z = m.ExtractTranslation()
            usd = np.array([x, z, -y])
            # In the layer's centimetres: at the samples relative to 1 + the size, as the
            # other UsdSkel test; between them relative to the figure's size (100 cm here).
            miss = np.abs(usd - 100 * ours[(code / 30, name)])
            at_sample = code in codes or not 0 <= code <= 40
            gap = float(np.max(miss / (1.0 + np.abs(usd)) if at_sample else miss / 100.0))
            worst[at_sample] = max(worst[at_sample], gap)
            assert gap <= (1e-5 if at_sample else 2e-3), f"{name} at time code {code}: OpenUSD {usd} cm, animcurve {ours[(code / 30, name)]} m"
    print(f"OpenUSD's skeleton: {len(joints)} joints x {len(time_codes)} times, worst relative gap {worst[True]:.1e} at samples, {worst[False]:.1e} between")
