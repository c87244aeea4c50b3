"""Against scipy.interpolate.CubicHermiteSpline on random curves (in range), fixed tangents."""
import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from animcurve import Channel, Key


@pytest.mark.parametrize("seed", range(25))
def test_random_fixed_tangent_curves_match_scipy(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 40))
    t = np.cumsum(rng.uniform(0.05, 2.0, n)) + rng.uniform(-100, 100)
    v = rng.uniform(-10, 10, n)
    slope = rng.uniform(-5, 5, n)
    ch = Channel([Key(float(a), float(b), tangent_in=float(s), tangent_out=float(s)) for a, b, s in zip(t, v, slope)])
    ref = CubicHermiteSpline(t, v, slope)
    x = np.sort(rng.uniform(t[0], t[-1], 2000))
    np.testing.assert_allclose(ch.evaluate(x), ref(x), rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(ch.derivative(x), ref.derivative()(x), rtol=1e-9, atol=1e-9)
    assert np.array_equal(ch.evaluate(t), v), "keys are hit exactly"


def test_smooth_rule_matches_scipy_with_catmull_rom_slopes():
    t = np.array([0.0, 0.5, 1.25, 2.0, 3.5])
    v = np.array([0.0, 1.0, -0.5, 0.25, 2.0])
    # The contract's smooth rule: (p[i+1] - p[i-1]) / (t[i+1] - t[i-1]), secants at the ends.
    s = np.empty_like(v)
    s[1:-1] = (v[2:] - v[:-2]) / (t[2:] - t[:-2])
    s[0], s[-1] = (v[1] - v[0]) / (t[1] - t[0]), (v[-1] - v[-2]) / (t[-1] - t[-2])
    ch = Channel([Key(float(a), float(b)) for a, b in zip(t, v)])
    x = np.linspace(0, 3.5, 777)
    np.testing.assert_allclose(ch.evaluate(x), CubicHermiteSpline(t, v, s)(x), rtol=1e-12, atol=1e-12)
