"""Every error path raises a Python exception with the CLI's message."""
import pathlib

import numpy as np
import pytest

import animcurve
from animcurve import AnimcurveError, Channel, Clip, Key
from conftest import ROOT, cli


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: Key(0, 0, "smoth"), "expected a tangent rule"),
        (lambda: Key(0, 0, "fixed"), "a 'fixed' rule needs tangent_in"),
        (lambda: Channel([Key(1, 0), Key(1, 1), Key(1, 2)]), "three keys at t=1"),
        (lambda: Channel([Key(0, 0, "step", "flat")]), "'step' is an outgoing rule only"),
        (lambda: Channel([Key(float("nan"), 0)]), "time must be a finite number"),
        (lambda: Channel([(0, 0)], before="sideways"), "expected an extrapolation mode"),
        (lambda: Channel.expression("sin(t"), r"column 6: expected '\)' closing sin"),
        (lambda: Channel.from_numpy([1.0, float("inf")], rate=10), "sample 1 must be a finite number"),
        (lambda: Channel.from_numpy([1.0], rate=-1), "rate: expected frames per second, a finite number > 0, found -1"),
        (lambda: Clip([("a", Channel()), ("a", Channel())]), "already in the clip"),
        (lambda: Clip(range=(1.0, 0.0)), "a clip range must be finite"),
        (lambda: Clip({"a": Channel([(0, 0)])}).fit(-1.0), "tolerance: expected a finite tolerance >= 0, found -1"),
        (lambda: Clip({"a": Channel([(0, 0)])}).bake(0.0), "bake rate must be a positive"),
        # A rotation track would be lost: compression holds scalar channels.
        (
            lambda: Clip({"a": Channel([(0, 0)])})
            .with_rotation("r", animcurve.RotationChannel([0, 1], [[1, 0, 0, 0], [0, 0, 0, 1]]))
            .compress(0.1),
            "Clip.compress: compression holds scalar channels and this clip has 1 rotation track ",
        ),
        # A tangent that is not finite would make every sample of its spans NaN.
        (
            lambda: animcurve.RotationChannel(
                [0.0, 1.0],
                [[1, 0, 0, 0], [1, 0, 0, 0]],
                interpolation="cubic",
                tangents=[[[0, 0, 0, 0], [0, float("nan"), 0, 0]], [[0, 0, 0, 0], [0, 0, 0, 0]]],
            ),
            "key 0: its out tangent must be finite",
        ),
        # As C and npm refuse it: a player's speed must be a number it can move by.
        (lambda: Clip({"a": Channel([(0, 0)])}).player(speed=float("nan")), "speed: expected a finite number, found NaN"),
    ],
)
def test_library_errors_are_animcurve_errors(make, match):
    with pytest.raises(AnimcurveError, match=match) as info:
        make()
    assert isinstance(info.value, ValueError)


def test_type_errors_and_missing_files(tmp_path):
    # What plot cannot draw says so before a figure is made (it was an AttributeError).
    with pytest.raises(TypeError, match="plot: expected a Channel, a RotationChannel or a Clip, found str"):
        animcurve.plot("walk.anim")
    with pytest.raises(TypeError):
        Channel.from_numpy([1.0], rate=1.0, period=1.0)
    with pytest.raises(TypeError):
        Channel([(1, 2, 3)])
    with pytest.raises(FileNotFoundError, match="no such file"):
        animcurve.load(tmp_path / "missing.anim")
    with pytest.raises(FileNotFoundError):
        animcurve.load(tmp_path / "missing.xyz")


def test_bad_files_give_the_cli_message_exactly():
    bad = ROOT / "testdata" / "bad_rule.anim"
    with pytest.raises(AnimcurveError) as info:
        animcurve.load(bad)
    code, _, stderr = cli("info", bad)
    assert code != 0
    assert stderr.strip() == f"animcurve: {info.value}"
    assert ":7:11: expected a tangent rule" in str(info.value)


def test_an_output_past_memory_is_a_memory_error():
    # Ten million times of forty thousand channels would be 2980 GiB: refused as numpy
    # refuses it (a MemoryError saying how much), and the process goes on.
    policy = pathlib.Path("/proc/sys/vm/overcommit_memory")
    if policy.exists() and policy.read_text().strip() == "1":
        pytest.skip("this kernel grants any allocation (vm.overcommit_memory=1)")
    ch = Channel([Key(0, 0), Key(1, 1)])
    wide = Clip({f"c{i}": ch for i in range(40_000)})
    with pytest.raises(MemoryError, match=r"10000000 times x 40000 values a time \(2980\.2 GiB\) cannot be allocated"):
        wide.evaluate(np.zeros(10_000_000))
    assert wide.evaluate([1.0]).shape == (1, 40_000)
