"""animcurve pose on the course's wasp walk against an independent forward kinematics.

The skeleton is read here with a separate tokenizer, and world positions are computed
with numpy from the course's rule (local = T(offset) Rz Ry Rx, rotations clamped to the
joint limits, channels 0-2 translating the root). Channel values come from
`animcurve eval`, which the scipy cross-check covers.
"""
import json
import pathlib
import re

import numpy as np
import pytest

from conftest import ROOT

DATA = ROOT.parent / "shared" / "data" / "cse169" / "wasp_walk"


def read_skel(path):
    tokens = re.findall(r"[{}]|[^\s{}]+", path.read_text())
    joints, stack, i = [], [], 0
    while i < len(tokens):
        tok = tokens[i]
        if tok == "balljoint":
            joints.append({"name": tokens[i + 1], "parent": stack[-1] if stack else None, "offset": np.zeros(3),
                           "limits": [(-1e5, 1e5)] * 3})
            stack.append(len(joints) - 1)
            i += 3
        elif tok == "}":
            stack.pop()
            i += 1
        elif tok in ("offset", "boxmin", "boxmax", "pose"):
            if tok == "offset":
                joints[stack[-1]]["offset"] = np.array([float(x) for x in tokens[i + 1:i + 4]])
            i += 4
        elif tok.startswith("rot") and tok.endswith("limit"):
            axis = "xyz".index(tok[3])
            limits = list(joints[stack[-1]]["limits"])
            limits[axis] = (float(tokens[i + 1]), float(tokens[i + 2]))
            joints[stack[-1]]["limits"] = limits
            i += 3
        else:
            raise ValueError(tok)
    return joints


def rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    m = np.eye(4)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def positions(joints, dofs):
    world = []
    for k, j in enumerate(joints):
        angles = [min(max(dofs[3 + 3 * k + a], j["limits"][a][0]), j["limits"][a][1]) for a in range(3)]
        t = np.eye(4)
        t[:3, 3] = j["offset"] + (np.array(dofs[:3]) if j["parent"] is None else 0)
        local = t @ rot(2, angles[2]) @ rot(1, angles[1]) @ rot(0, angles[0])
        world.append(local if j["parent"] is None else world[j["parent"]] @ local)
    return [w[:3, 3] for w in world]


@pytest.mark.skipif(not DATA.is_dir(), reason=f"shared data not found at {DATA}")
@pytest.mark.parametrize("time", [0.0, 0.37, 1.25, 3.9, 7.5])
def test_wasp_walk_joint_positions_match_numpy(run_cli, time):
    skel, anim = DATA / "wasp.skel", DATA / "wasp_walk.anim"
    joints = read_skel(skel)
    values = [float(v) for v in run_cli("eval", anim, "--times", repr(time)).split()[1:]]
    assert len(values) == 3 + 3 * len(joints)
    want = positions(joints, values)
    got = json.loads(run_cli("pose", skel, anim, "--time", repr(time), "--json"))
    assert [g["name"] for g in got] == [j["name"] for j in joints]
    for g, w in zip(got, want):
        np.testing.assert_allclose(g["position"], w, rtol=1e-12, atol=1e-12, err_msg=g["name"])
    # The walk moves: the root advances along z with cycle_offset.
    if time > 0:
        assert got[0]["position"] != positions(joints, [0.0] * len(values))[0].tolist()
