"""Plots of channels and clips with matplotlib (an optional dependency: pip install matplotlib)."""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import numpy as np

from ._animcurve import Channel, Clip


def plot(
    what: Union[Channel, Clip],
    ax: Any = None,
    start: Optional[float] = None,
    end: Optional[float] = None,
    channels: Optional[Sequence[Union[int, str]]] = None,
    samples: int = 2000,
    show_keys: bool = True,
    show_tangents: bool = True,
) -> Any:
    """Draw a channel (or a clip's channels) with keys and tangent handles; returns the axes.

    The key range is drawn solid and the extrapolated parts dashed, as ``animcurve demo`` does.

    >>> import animcurve, matplotlib
    >>> matplotlib.use("Agg")
    >>> ch = animcurve.Channel([animcurve.Key(0, 0), animcurve.Key(1, 1)], after="cycle")
    >>> ax = animcurve.plot(ch)
    >>> len(ax.lines) >= 3
    True
    """
    if not isinstance(what, (Channel, Clip)):
        raise TypeError(f"plot: expected a Channel or a Clip, found {type(what).__name__}")
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - exercised only without matplotlib
        raise ImportError("animcurve.plot needs matplotlib: pip install matplotlib") from e
    if ax is None:
        _, ax = plt.subplots(figsize=(10, 4))
    if isinstance(what, Clip):
        picked = channels if channels is not None else range(len(what))
        items = [(str(what.names[c]) if isinstance(c, int) else c, what[c]) for c in picked]
    else:
        items = [("channel", what)]
    for name, ch in items:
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
    if len(items) > 1:
        ax.legend()
    return ax
