"""Plots of channels and clips with matplotlib (an optional dependency: pip install matplotlib)."""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import numpy as np

from ._animcurve import Channel, Clip, RotationChannel, euler_filter, quat_to_euler

# w grey; x, y, z (a quaternion's or an Euler order's axes) red, green, blue, as the CLI's plot.
_AXIS_COLORS = {"w": "0.35", "x": "tab:red", "y": "tab:green", "z": "tab:blue"}


def _plot_rotation(ax: Any, name: str, rot: RotationChannel, start, end, samples, show_keys, euler) -> None:
    """A rotation track's w x y z, or with ``euler`` its angles in degrees unrolled along
    the curve (each sample the equivalent triple nearest the one before)."""
    lo, hi = rot.key_range or (0.0, 1.0)
    span = (hi - lo) or 1.0
    t0 = lo - 0.5 * span if start is None else start
    t1 = hi + 0.5 * span if end is None else end
    keys = rot.times
    t = np.union1d(np.linspace(t0, t1, samples), keys[(keys >= t0) & (keys <= t1)])
    q = rot.evaluate(t)
    if euler is None:
        parts, labels = q, list("wxyz")
    else:
        parts = euler_filter(quat_to_euler(q, euler, degrees=True), degrees=True)
        labels = list(euler)
    at_key = np.isin(t, keys)
    inside = (t >= lo) & (t <= hi)
    for c, label in enumerate(labels):
        color = _AXIS_COLORS[label.lower()]
        shown = f"{name} {label}" + ("" if euler is None else " (deg)")
        ax.plot(np.where(inside, t, np.nan), np.where(inside, parts[:, c], np.nan), color=color, label=shown)
        ax.plot(np.where(~inside, t, np.nan), np.where(~inside, parts[:, c], np.nan), "--", color=color, alpha=0.6)
        if show_keys:
            ax.plot(t[at_key], parts[at_key, c], "o", color=color, markersize=4)


def plot(
    what: Union[Channel, RotationChannel, Clip],
    ax: Any = None,
    start: Optional[float] = None,
    end: Optional[float] = None,
    channels: Optional[Sequence[Union[int, str]]] = None,
    samples: int = 2000,
    show_keys: bool = True,
    show_tangents: bool = True,
    euler: Optional[str] = None,
) -> Any:
    """Draw a channel (or a clip's channels) with keys and tangent handles; returns the axes.

    The key range is drawn solid and the extrapolated parts dashed, as ``animcurve demo`` does.
    A rotation track (a ``RotationChannel``, or a clip's track named in ``channels``) is
    drawn as its quaternion's w x y z, or with ``euler`` an order ("ZXY", "xyz"...) as
    Euler angles in degrees, unrolled along the curve so a turn past 180 degrees stays one
    line.

    >>> import animcurve, matplotlib
    >>> matplotlib.use("Agg")
    >>> ch = animcurve.Channel([animcurve.Key(0, 0), animcurve.Key(1, 1)], after="cycle")
    >>> ax = animcurve.plot(ch)
    >>> len(ax.lines) >= 3
    True
    """
    if not isinstance(what, (Channel, RotationChannel, Clip)):
        raise TypeError(f"plot: expected a Channel, a RotationChannel or a Clip, found {type(what).__name__}")
    if isinstance(what, Clip):
        picked = channels if channels is not None else range(len(what))
        items = [
            (c, what.rotation(c)) if isinstance(c, str) and c in what.rotation_names
            else (str(what.names[c]) if isinstance(c, int) else c, what[c])
            for c in picked
        ]
    else:
        items = [("rotation" if isinstance(what, RotationChannel) else "channel", what)]
    rotations = sum(isinstance(ch, RotationChannel) for _, ch in items)
    if euler is not None and not rotations:
        raise ValueError("plot: euler draws rotation tracks as angles, and none is drawn here")
    if euler is not None:
        quat_to_euler(np.array([[1.0, 0.0, 0.0, 0.0]]), euler)  # a bad order is refused before drawing
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - exercised only without matplotlib
        raise ImportError("animcurve.plot needs matplotlib: pip install matplotlib") from e
    if ax is None:
        _, ax = plt.subplots(figsize=(10, 4))
    for name, ch in items:
        if isinstance(ch, RotationChannel):
            _plot_rotation(ax, name, ch, start, end, samples, show_keys, euler)
            continue
        lo, hi = ch.key_range or (0.0, 1.0)
        span = (hi - lo) or 1.0
        t0 = lo - 0.5 * span if start is None else start
        t1 = hi + 0.5 * span if end is None else end
        t = np.linspace(t0, t1, samples)
        v = ch.evaluate(t)
        inside = (t >= lo) & (t <= hi)
        (line,) = ax.plot(np.where(inside, t, np.nan), np.where(inside, v, np.nan), label=name)
        ax.plot(np.where(~inside, t, np.nan), np.where(~inside, v, np.nan), "--", color=line.get_color(), alpha=0.6)
        keys = ch.keys
        if show_keys and keys:
            ax.plot([k.time for k in keys], [k.value for k in keys], "o", color="black", markersize=4)
        if show_tangents and keys:
            for i, k in enumerate(keys):
                d = (keys[i + 1].time - k.time) if i + 1 < len(keys) else ((k.time - keys[i - 1].time) if i > 0 else 0.3)
                d = (d or 0.3) / 3
                ax.plot([k.time - d, k.time], [k.value - k.tangent_in * d, k.value], color="tab:red", linewidth=0.8)
                if k.rule_out != "step":
                    ax.plot([k.time, k.time + d], [k.value, k.value + k.tangent_out * d], color="tab:red", linewidth=0.8)
    ax.set_xlabel("time (s)")
    if len(items) > 1 or rotations:
        ax.legend()
    return ax
