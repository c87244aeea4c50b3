#!/usr/bin/env python3
"""Writes testdata/walker.skel and testdata/walker.anim: the project's own demo rig and
its one-second walk cycle (y up, z forward). Run once; the outputs are committed."""
import math
import pathlib

OUT = pathlib.Path(__file__).resolve().parents[1] / "testdata"

# name, parent, offset, (box half-widths)
JOINTS = [
    ("pelvis", None, (0, 0, 0)),
    ("spine", "pelvis", (0, 0.1, 0)),
    ("chest", "spine", (0, 0.25, 0)),
    ("head", "chest", (0, 0.3, 0)),
    ("shoulder_l", "chest", (0.2, 0.22, 0)),
    ("elbow_l", "shoulder_l", (0, -0.28, 0)),
    ("wrist_l", "elbow_l", (0, -0.25, 0)),
    ("shoulder_r", "chest", (-0.2, 0.22, 0)),
    ("elbow_r", "shoulder_r", (0, -0.28, 0)),
    ("wrist_r", "elbow_r", (0, -0.25, 0)),
    ("hip_l", "pelvis", (0.11, -0.05, 0)),
    ("knee_l", "hip_l", (0, -0.42, 0)),
    ("ankle_l", "knee_l", (0, -0.42, 0)),
    ("hip_r", "pelvis", (-0.11, -0.05, 0)),
    ("knee_r", "hip_r", (0, -0.42, 0)),
    ("ankle_r", "knee_r", (0, -0.42, 0)),
]
LIMITS = {"knee_l": (0, 2.4), "knee_r": (0, 2.4), "elbow_l": (-2.4, 0), "elbow_r": (-2.4, 0)}


def skel():
    children = {}
    for name, parent, _ in JOINTS:
        children.setdefault(parent, []).append(name)
    info = {name: off for name, _, off in JOINTS}
    lines = []

    def write(name, depth):
        pad = "  " * depth
        ox, oy, oz = info[name]
        lines.append(f"{pad}balljoint {name} {{")
        lines.append(f"{pad}  offset {ox} {oy} {oz}")
        lines.append(f"{pad}  boxmin -0.04 -0.04 -0.04")
        lines.append(f"{pad}  boxmax 0.04 0.04 0.04")
        if name in LIMITS:
            lo, hi = LIMITS[name]
            lines.append(f"{pad}  rotxlimit {lo} {hi}")
        lines.append(f"{pad}  pose 0 0 0")
        for c in children.get(name, []):
            write(c, depth + 1)
        lines.append(f"{pad}}}")

    write("pelvis", 0)
    return "\n".join(lines) + "\n"


def channel(ex_in, ex_out, keys):
    out = [f"    extrapolate {ex_in} {ex_out}", f"    keys {len(keys)} {{"]
    for k in keys:
        t, v, tin, tout = k if len(k) == 4 else (k[0], k[1], "smooth", "smooth")
        out.append(f"      {t} {v} {tin} {tout}")
    return out + ["    }"]


def cycle(values, rule="smooth"):
    n = len(values)
    return [(round(i / (n - 1), 4), v, rule, rule) for i, v in enumerate(values)]


def anim():
    chans = {}
    chans["root.tx"] = channel("constant", "constant", [(0, 0)])
    chans["root.ty"] = channel("cycle", "cycle", cycle([0.9, 0.93, 0.9, 0.93, 0.9]))
    chans["root.tz"] = channel("cycle_offset", "cycle_offset", [(0, 0, "linear", "linear"), (1, 1.3, "linear", "linear")])
    rot = {name: [[(0, 0)], [(0, 0)], [(0, 0)]] for name, _, _ in JOINTS}
    rot["pelvis"][1] = cycle([0.12, 0, -0.12, 0, 0.12])
    rot["spine"][1] = cycle([-0.1, 0, 0.1, 0, -0.1])
    rot["chest"][0] = [(0, 0.08)]
    rot["head"][0] = [(0, -0.08)]
    rot["hip_l"][0] = cycle([-0.45, -0.1, 0.35, 0.0, -0.45], "clamped")
    rot["hip_r"][0] = cycle([0.35, 0.0, -0.45, -0.1, 0.35], "clamped")
    rot["knee_l"][0] = [(0, 0.05, "flat", "flat"), (0.2, 0.25, "smooth", "smooth"), (0.5, 0.1, "smooth", "smooth"), (0.75, 1.1, "mean", "mean"), (1, 0.05, "flat", "flat")]
    rot["knee_r"][0] = [(0, 0.1, "smooth", "smooth"), (0.25, 1.1, "mean", "mean"), (0.5, 0.05, "flat", "flat"), (0.7, 0.25, "smooth", "smooth"), (1, 0.1, "smooth", "smooth")]
    rot["shoulder_l"][0] = cycle([0.35, 0.1, -0.35, -0.1, 0.35])
    rot["shoulder_r"][0] = cycle([-0.35, -0.1, 0.35, 0.1, -0.35])
    rot["shoulder_l"][2] = [(0, 0.12)]
    rot["shoulder_r"][2] = [(0, -0.12)]
    rot["elbow_l"][0] = cycle([-0.3, -0.5, -0.7, -0.5, -0.3])
    rot["elbow_r"][0] = cycle([-0.7, -0.5, -0.3, -0.5, -0.7])
    rot["ankle_l"][0] = cycle([-0.2, 0.1, 0.3, -0.3, -0.2])
    rot["ankle_r"][0] = cycle([0.3, -0.3, -0.2, 0.1, 0.3])
    lines = ["animation {", "  range 0 1", f"  numchannels {3 + 3 * len(JOINTS)}"]
    index = 0
    for name in ["root.tx", "root.ty", "root.tz"]:
        lines += [f"  channel {index} {{", *chans[name], "  }"]
        index += 1
    for name, _, _ in JOINTS:
        for axis in range(3):
            keys = rot[name][axis]
            mode = "cycle" if len(keys) > 1 else "constant"
            lines += [f"  channel {index} {{", *channel(mode, mode, keys), "  }"]
            index += 1
    lines.append("}")
    return "\n".join(lines) + "\n"


(OUT / "walker.skel").write_text(skel())
(OUT / "walker.anim").write_text(anim())
print("wrote", OUT / "walker.skel", OUT / "walker.anim")
