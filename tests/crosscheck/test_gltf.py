"""glTF import against the specification's formulas, implemented here independently with
numpy from the file's own JSON and buffers: every sampler (STEP, LINEAR, CUBICSPLINE) on
every path of the Khronos InterpolationTest, the Fox's three clips, box_animated and
SimpleSkin, at the keys, between them and outside the key range (clamped)."""
import base64
import json
import pathlib
import struct

import numpy as np
import pytest

SHARED = pathlib.Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "gltf"
FILES = ["InterpolationTest/interpolation_test.gltf", "Fox.glb", "box_animated.gltf", "SimpleSkin.gltf"]

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
TYPES = {5120: ("b", 127.0), 5121: ("B", 255.0), 5122: ("h", 32767.0), 5123: ("H", 65535.0), 5126: ("f", None)}


def read_gltf(path):
    data = path.read_bytes()
    if data[:4] == b"glTF":
        length = struct.unpack_from("<I", data, 12)[0]
        doc = json.loads(data[20:20 + length])
        offset = 20 + length
        blob = data[offset + 8: offset + 8 + struct.unpack_from("<I", data, offset)[0]]
    else:
        doc, blob = json.loads(data), None
    buffers = []
    for b in doc["buffers"]:
        uri = b.get("uri")
        if uri is None:
            buffers.append(blob)
        elif uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            buffers.append((path.parent / uri).read_bytes())
    return doc, buffers


def accessor(doc, buffers, i):
    a = doc["accessors"][i]
    view = doc["bufferViews"][a["bufferView"]]
    fmt, norm = TYPES[a["componentType"]]
    n = COMPONENTS[a["type"]]
    size = struct.calcsize("<" + fmt)
    stride = view.get("byteStride", size * n)
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    raw = buffers[view["buffer"]]
    out = np.array([struct.unpack_from("<" + fmt * n, raw, start + k * stride) for k in range(a["count"])], dtype=np.float64)
    if norm is not None and a.get("normalized", fmt != "f"):
        out = np.maximum(out / norm, -1.0)
    return out.astype(np.float32).astype(np.float64)  # the decoded f32, as readers hold it


def slerp(a, b, u):
    if np.dot(a, b) < 0:
        b = -b
    d = np.clip(np.dot(a, b), -1.0, 1.0)
    th = np.arccos(d)
    if th < 1e-12:
        return a
    return (np.sin((1 - u) * th) * a + np.sin(u * th) * b) / np.sin(th)


def sample(times, values, how, t, rotation):
    """The specification's sampler at time t (clamped outside the keys)."""
    cubic = how == "CUBICSPLINE"
    v = values.reshape(len(times), 3, -1) if cubic else values.reshape(len(times), 1, -1)
    if rotation:
        # Keys a few 1e-4 off unit (SimpleSkin's) are normalized first, as animcurve
        # documents for every rotation key; tangents are derivatives and stay as they are.
        v = v.copy()
        k = 1 if cubic else 0
        v[:, k] /= np.linalg.norm(v[:, k], axis=-1, keepdims=True)
    k = 1 if cubic else 0
    if t <= times[0]:
        out = v[0, k]
    elif t >= times[-1]:
        out = v[-1, k]
    else:
        i = np.searchsorted(times, t, side="right") - 1
        d = times[i + 1] - times[i]
        u = (t - times[i]) / d
        if how == "STEP":
            out = v[i, 0]
        elif how == "LINEAR":
            out = slerp(v[i, 0], v[i + 1, 0], u) if rotation else v[i, 0] * (1 - u) + v[i + 1, 0] * u
        else:
            u2, u3 = u * u, u * u * u
            out = ((2 * u3 - 3 * u2 + 1) * v[i, 1] + d * (u3 - 2 * u2 + u) * v[i, 2]
                   + (-2 * u3 + 3 * u2) * v[i + 1, 1] + d * (u3 - u2) * v[i + 1, 0])
    if rotation:
        out = out / np.linalg.norm(out)
    return out


@pytest.mark.parametrize("name", FILES)
def test_every_sampler_is_the_specifications(name, run_cli):
    path = SHARED / name
    if not path.exists():
        pytest.skip(f"{path} is not in the shared data")
    doc, buffers = read_gltf(path)
    compared = 0
    for a, anim in enumerate(doc["animations"]):
        for c, channel in enumerate(anim["channels"]):
            sampler = anim["samplers"][channel["sampler"]]
            times = accessor(doc, buffers, sampler["input"])[:, 0]
            values = accessor(doc, buffers, sampler["output"])
            how = sampler.get("interpolation", "LINEAR")
            node = doc["nodes"][channel["target"]["node"]].get("name", f"node{channel['target']['node']}")
            prop = channel["target"]["path"]
            rotation = prop == "rotation"
            probe = np.concatenate([times, (times[:-1] + times[1:]) / 2, times[:-1] + 0.3 * np.diff(times),
                                    [times[0] - 1.0, times[-1] + 1.0]])
            channel_name = f"{node}.rotation" if rotation else f"{node}.{prop}.{'x' if prop != 'weights' else '0'}"
            text = run_cli("eval", f"{path}#{a}", "--times", ",".join(repr(float(t)) for t in probe),
                           "--channel", channel_name)
            for line, t in zip(text.splitlines(), probe):
                got = np.array([float(x) for x in line.split()[1:]])
                want = sample(times, values, how, t, rotation)
                if rotation:
                    want = np.array([want[3], want[0], want[1], want[2]])  # w x y z
                    if np.dot(got, want) < 0:
                        want = -want
                else:
                    want = want[:1]
                assert np.allclose(got, want, rtol=1e-9, atol=1e-9), (name, anim.get("name"), channel_name, t, got, want)
                compared += 1
    assert compared > 0


def test_bad_gltf_files_say_what_and_where(tmp_path, animcurve_bin):
    import subprocess

    path = SHARED / "box_animated.gltf"
    if not path.exists():
        pytest.skip(f"{path} is not in the shared data")
    doc = json.loads(path.read_text())

    def refused(mutate):
        d = json.loads(json.dumps(doc))
        mutate(d)
        f = tmp_path / "bad.gltf"
        f.write_text(json.dumps(d))
        out = subprocess.run([str(animcurve_bin), "info", str(f)], capture_output=True, text=True)
        assert out.returncode != 0 and "panicked" not in out.stderr
        return out.stderr.strip()

    sampler = doc["animations"][0]["samplers"][0]
    # Fewer outputs than times.
    e = refused(lambda d: d["accessors"][d["animations"][0]["samplers"][0]["output"]].update(count=1))
    assert "output accessor" in e and "elements for" in e, e
    # A buffer shorter than it says.
    e = refused(lambda d: d["buffers"][0].update(byteLength=d["buffers"][0]["byteLength"] * 4))
    assert "declares" in e and "bytes but holds" in e, e
    # An index past the accessors.
    e = refused(lambda d: d["animations"][0]["samplers"][0].update(input=999))
    assert "not a valid glTF" in e, e
    assert sampler  # the original is untouched


def quat_matrix(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


@pytest.mark.parametrize("name,animation", [("Fox.glb", 2), ("box_animated.gltf", 0), ("SimpleSkin.gltf", 0),
                                            ("InterpolationTest/interpolation_test.gltf", 4)])
def test_pose_is_the_node_hierarchy_posed_by_the_specification(name, animation, run_cli):
    """World positions of every node: T * R * S down the hierarchy, each property the
    animation's sample where it animates one, the node's own otherwise."""
    path = SHARED / name
    if not path.exists():
        pytest.skip(f"{path} is not in the shared data")
    doc, buffers = read_gltf(path)
    nodes = doc["nodes"]
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}
    anim = doc["animations"][animation]
    for t in [0.0, 0.37, 1.1]:
        local = []
        for i, n in enumerate(nodes):
            trs = {"translation": np.array(n.get("translation", [0, 0, 0]), dtype=np.float32).astype(float),
                   "rotation": np.array(n.get("rotation", [0, 0, 0, 1]), dtype=np.float32).astype(float),
                   "scale": np.array(n.get("scale", [1, 1, 1]), dtype=np.float32).astype(float)}
            for ch in anim["channels"]:
                if ch["target"]["node"] == i and ch["target"]["path"] in trs:
                    s = anim["samplers"][ch["sampler"]]
                    times = accessor(doc, buffers, s["input"])[:, 0]
                    values = accessor(doc, buffers, s["output"])
                    trs[ch["target"]["path"]] = sample(times, values, s.get("interpolation", "LINEAR"), t,
                                                       ch["target"]["path"] == "rotation")
            m = np.eye(4)
            q = trs["rotation"] / np.linalg.norm(trs["rotation"])
            m[:3, :3] = quat_matrix(q) @ np.diag(trs["scale"])
            m[:3, 3] = trs["translation"]
            local.append(m)
        world = {}

        def world_of(i):
            if i not in world:
                world[i] = (world_of(parent[i]) @ local[i]) if i in parent else local[i]
            return world[i]

        lines = run_cli("pose", path, f"{path}#{animation}", "--time", repr(t)).splitlines()
        assert len(lines) == len(nodes)
        names = [n.get("name", f"node{i}") for i, n in enumerate(nodes)]
        for line in lines:
            parts = line.split()
            joint = " ".join(parts[:-3])
            i = names.index(joint.split("#")[0]) if "#" not in joint else int(joint.split("#")[1])
            got = np.array([float(x) for x in parts[-3:]])
            want = world_of(i)[:3, 3]
            assert np.allclose(got, want, rtol=1e-9, atol=1e-9), (name, t, joint, got, want)
