"""animcurve: animation channels and keyframes, from Python and numpy.

The compiled core (``animcurve._animcurve``) is the same code the ``animcurve`` command
runs, so both give the same numbers (``format_float`` prints them the same way too).

>>> import numpy as np
>>> import animcurve
>>> ch = animcurve.Channel([animcurve.Key(0.0, 0.0, "linear", "linear"), animcurve.Key(2.0, 1.0, "linear", "linear")])
>>> float(ch.evaluate(1.0))
0.5
>>> ch.evaluate(np.linspace(0.0, 2.0, 5)).round(4).tolist()
[0.0, 0.25, 0.5, 0.75, 1.0]
>>> animcurve.format_float(0.1 + 0.2)
'0.30000000000000004'

Errors are ``AnimcurveError`` (a ``ValueError``) with the CLI's messages, and
``FileNotFoundError`` for a missing file.
"""

from ._animcurve import (
    AnimcurveError,
    BakedClip,
    Channel,
    Clip,
    CompiledClip,
    CompiledMixer,
    CompressionReport,
    FitReport,
    Key,
    Mixer,
    Player,
    Rig,
    RotationChannel,
    animation_names,
    euler_filter,
    euler_to_quat,
    format_float,
    frame_times,
    load,
    load_rig,
    quat_to_euler,
    retime,
    shutter_times,
)
from .plot import plot

__all__ = [
    "AnimcurveError",
    "BakedClip",
    "Channel",
    "Clip",
    "CompiledClip",
    "CompiledMixer",
    "CompressionReport",
    "FitReport",
    "Key",
    "Mixer",
    "Player",
    "Rig",
    "RotationChannel",
    "animation_names",
    "euler_filter",
    "euler_to_quat",
    "format_float",
    "frame_times",
    "load",
    "load_rig",
    "quat_to_euler",
    "retime",
    "shutter_times",
    "plot",
]
