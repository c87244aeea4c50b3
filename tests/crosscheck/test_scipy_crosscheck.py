"""animcurve eval against an independent implementation.

The tangent rules are re-implemented here from docs/semantics.md (not from the Rust
code), and each span is evaluated with scipy.interpolate.CubicHermiteSpline. Every
random curve is written as a .anim file, evaluated by the CLI at random in-range
times and at every key, and compared.
"""
import math
import random

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

RULES = ["flat", "linear", "smooth", "fixed", "clamped", "mean"]


def secants(keys, i):
    t, p = keys[i][0], keys[i][1]
    before = after = None
    if i > 0 and keys[i - 1][0] < t:
        before = (p - keys[i - 1][1]) / (t - keys[i - 1][0])
    if i + 1 < len(keys) and keys[i + 1][0] > t:
        after = (keys[i + 1][1] - p) / (keys[i + 1][0] - t)
    return before, after


def slope(keys, i, rule, side, given):
    """One side's tangent, as semantics.md states the rules."""
    if rule == "fixed":
        return given
    if rule in ("flat", "step"):
        return 0.0
    before, after = secants(keys, i)
    one = before if after is None else after if before is None else None
    if rule == "linear":
        first, second = (before, after) if side == "in" else (after, before)
        return first if first is not None else (second if second is not None else 0.0)
    if before is None or after is None:
        return one if one is not None else 0.0
    smooth = (keys[i + 1][1] - keys[i - 1][1]) / (keys[i + 1][0] - keys[i - 1][0])
    if rule == "smooth":
        return smooth
    if rule == "mean":
        return 0.5 * (before + after)
    if rule == "clamped":
        if before == 0 or after == 0 or (before > 0) != (after > 0):
            return 0.0
        limit = 3 * min(abs(before), abs(after))
        return max(-limit, min(limit, smooth))
    raise ValueError(rule)


def random_keys(rng):
    n = rng.randint(1, 9)
    t = rng.uniform(-5, 5)
    keys = []
    for i in range(n):
        if i and rng.random() < 0.15 and (i < 2 or keys[-2][0] != keys[-1][0]):
            pass  # a jump: same time as the previous key
        elif i:
            t += rng.uniform(0.05, 2.0)
        rin = rng.choice(RULES)
        rout = rng.choice(RULES + ["step"])
        keys.append([t, rng.uniform(-10, 10), rin, rout, rng.uniform(-4, 4), rng.uniform(-4, 4)])
    return keys


def word(rule, given):
    return repr(given) if rule == "fixed" else rule


def write_anim(path, curves):
    lines = ["animation {", f"  numchannels {len(curves)}"]
    for keys in curves:
        lines += ["  channel {", "    extrapolate constant constant", f"    keys {len(keys)} {{"]
        for t, p, rin, rout, gin, gout in keys:
            lines.append(f"      {t!r} {p!r} {word(rin, gin)} {word(rout, gout)}")
        lines += ["    }", "  }"]
    lines.append("}")
    path.write_text("\n".join(lines) + "\n")


def expected_value(keys, tangents, t):
    """The contract's value at t inside [T0, T1], with scipy evaluating the span."""
    times = [k[0] for k in keys]
    later = [i for i, kt in enumerate(times) if kt == t]
    if later:
        return keys[later[-1]][1]
    i = max(j for j, kt in enumerate(times) if kt < t)
    (t0, p0, _, rout, _, _), (t1, p1, *_) = keys[i], keys[i + 1]
    if rout == "step":
        return p0
    spline = CubicHermiteSpline([t0, t1], [p0, p1], [tangents[i][1], tangents[i + 1][0]])
    return float(spline(t))


@pytest.mark.parametrize("seed", range(40))
def test_values_match_scipy_on_random_curves(tmp_path, run_cli, seed):
    rng = random.Random(seed)
    curves = [random_keys(rng) for _ in range(4)]
    tangents = [
        [(slope(k, i, k[i][2], "in", k[i][4]), slope(k, i, k[i][3], "out", k[i][5])) for i in range(len(k))]
        for k in curves
    ]
    anim = tmp_path / "random.anim"
    write_anim(anim, curves)
    for c, keys in enumerate(curves):
        lo, hi = keys[0][0], keys[-1][0]
        times = [k[0] for k in keys] + [rng.uniform(lo, hi) for _ in range(40)]
        times_file = tmp_path / f"times{c}.txt"
        times_file.write_text("\n".join(repr(t) for t in times) + "\n")
        out = run_cli("eval", anim, "--channel", c, "--times-file", times_file)
        rows = [line.split() for line in out.splitlines()]
        assert len(rows) == len(times)
        for (t_text, v_text), t in zip(rows, times):
            assert float(t_text) == t, "times are echoed exactly"
            want = expected_value(keys, tangents[c], t)
            got = float(v_text)
            assert math.isclose(got, want, rel_tol=1e-11, abs_tol=1e-11), (seed, c, t, got, want)


def test_derivative_matches_scipy(tmp_path, run_cli):
    keys = [[0.0, 0.0, "smooth", "smooth", 0, 0], [1.0, 2.0, "smooth", "smooth", 0, 0], [2.5, -1.0, "clamped", "mean", 0, 0], [4.0, 3.0, "linear", "linear", 0, 0]]
    anim = tmp_path / "d.anim"
    write_anim(anim, [keys])
    tangents = [(slope(keys, i, keys[i][2], "in", 0), slope(keys, i, keys[i][3], "out", 0)) for i in range(4)]
    times = np.linspace(0.01, 3.99, 37)
    out = run_cli("eval", anim, "--derivative", "--times", ",".join(repr(float(t)) for t in times))
    got = [float(line.split()[1]) for line in out.splitlines()]
    for t, g in zip(times, got):
        i = max(j for j in range(4) if keys[j][0] <= t)
        s = CubicHermiteSpline([keys[i][0], keys[i + 1][0]], [keys[i][1], keys[i + 1][1]], [tangents[i][1], tangents[i + 1][0]])
        assert math.isclose(g, float(s.derivative()(t)), rel_tol=1e-10, abs_tol=1e-10)


def test_continuous_keys_are_scipys_clamped_cubic_spline(tmp_path, run_cli):
    """`continuous` keys (Blender's continuous acceleration) against
    scipy.interpolate.CubicSpline with clamped (zero-slope) ends: the C2 spline."""
    from scipy.interpolate import CubicSpline

    rng = random.Random(5)
    for case in range(10):
        times = [float(t) for t in np.cumsum([rng.uniform(0.1, 1.5) for _ in range(3 + case)])]
        values = [rng.uniform(-2, 2) for _ in times]
        body = "\n".join(f"      {t!r} {v!r} continuous continuous" for t, v in zip(times, values))
        path = tmp_path / f"c{case}.anim"
        path.write_text(f"animation {{\n  channel {{\n    keys {len(times)} {{\n{body}\n    }}\n  }}\n}}\n")
        probe = np.linspace(times[0], times[-1], 97)
        out = run_cli("eval", path, "--times", ",".join(repr(float(t)) for t in probe))
        ours = np.array([float(line.split()[1]) for line in out.splitlines()])
        want = CubicSpline(times, values, bc_type="clamped")(probe)
        assert np.max(np.abs(ours - want)) <= 1e-9, f"case {case}"


def test_looped_continuous_keys_are_scipys_periodic_cubic_spline(tmp_path, run_cli):
    """Every key `continuous` on a channel that cycles on both sides with loop tangents:
    one run around the loop, scipy.interpolate.CubicSpline with periodic ends (the
    closed loop: first value = last value), inside the range and two copies out."""
    from scipy.interpolate import CubicSpline

    rng = random.Random(8)
    for case in range(10):
        times = [float(t) for t in np.cumsum([rng.uniform(0.1, 1.5) for _ in range(3 + case)])]
        values = [rng.uniform(-2, 2) for _ in times]
        values[-1] = values[0]
        body = "\n".join(f"      {t!r} {v!r} continuous continuous" for t, v in zip(times, values))
        path = tmp_path / f"p{case}.anim"
        path.write_text(
            "animation {\n  version 2\n  channel {\n    extrapolate cycle cycle\n    tangents loop\n"
            f"    keys {len(times)} {{\n{body}\n    }}\n  }}\n}}\n"
        )
        period = times[-1] - times[0]
        probe = np.linspace(times[0] - 2 * period, times[-1] + 2 * period, 301)
        out = run_cli("eval", path, "--times", ",".join(repr(float(t)) for t in probe))
        ours = np.array([float(line.split()[1]) for line in out.splitlines()])
        want = CubicSpline(times, values, bc_type="periodic")(times[0] + np.mod(probe - times[0], period))
        assert np.max(np.abs(ours - want)) <= 1e-9, f"case {case}: {np.max(np.abs(ours - want))}"
