"""Blender's own glTF importer and exporter (`io_scene_gltf2`, shipped inside bpy) against
animcurve's glTF, pose for pose: Blender plays the files animcurve writes, and animcurve
plays the files Blender writes.

Run by `make blender-test` with the F-curve tests beside it. Blender is Z-up and glTF
Y-up: a Blender point (x, y, z) is the glTF point (x, z, -y). Blender places a glTF time
`t` at frame `24 t` (the scene's rate) and evaluates in float32, so the bounds here are
float32's, scaled by the rig's size.

What Blender's importer leaves out, and these tests therefore do not ask of it: a
CUBICSPLINE sampler's tangents (`animation_node.py` keeps every third value, the keys, and
gives them Blender's AUTO handles), so between keys Blender plays another curve than the
file's; for such files only the keys Blender made are compared, each with the value the
file gives at its time (`rate=` / `convert --rate` writes samples instead, which Blender
plays exactly at them). Between a LINEAR sampler's samples Blender turns a rotation
component by component, where glTF slerps: sampled files are compared at their samples.
"""
import math
import os
import pathlib

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import animcurve  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = pathlib.Path(os.environ.get("ANIMCURVE_SHARED_DATA", ROOT.parent / "shared" / "data"))
FPS = 24


def y_up(v):
    """A Blender (Z-up) point as glTF's (Y-up)."""
    return (v[0], v[2], -v[1])


def at_time(scene, t):
    """Moves Blender's scene to time `t` seconds (a frame and its float32 subframe)."""
    frame = t * FPS
    whole = math.floor(frame)
    scene.frame_set(whole, subframe=frame - whole)


def import_into_blender(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.context.scene.render.fps, bpy.context.scene.render.fps_base = FPS, 1.0
    assert bpy.ops.import_scene.gltf(filepath=str(path)) == {"FINISHED"}
    return {o.name: o for o in bpy.data.objects}


def bvh(name):
    if name == "tiny.bvh":
        return ROOT / "testdata" / name
    path = SHARED / "bvh" / name
    if not path.exists():
        pytest.skip(f"SKIP: {path} is absent (the shared data is not here; set ANIMCURVE_SHARED_DATA)")
    return path


@pytest.mark.filterwarnings("ignore:.*sampled Euler angles written as LINEAR")
@pytest.mark.parametrize("source", ["tiny.bvh", "131_01.bvh"])
def test_blender_plays_animcurves_sampled_gltf(source, tmp_path):
    """A BVH written as glTF by animcurve (its samples as LINEAR samplers) and imported by
    Blender: every joint's world position at sample times, Blender's against animcurve's
    own pose of the BVH, within float32's reach (5e-7 of the rig's size, a few float32 steps
    through the joint chain, and at least 1e-6)."""
    path = bvh(source)
    clip, rig = animcurve.load(path), animcurve.load_rig(path)
    out = tmp_path / "motion.glb"
    clip.save(out, rig=rig)
    objects = import_into_blender(out)
    missing = [j for j in rig.joint_names if j not in objects]
    assert not missing, f"Blender made no object for joints {missing}"

    start, end = clip.range
    # About 150 of the BVH's sample times, then one past its end (held, constant). Only
    # sample times: between them Blender turns a LINEAR rotation component by component
    # (its F-curves are one a component), where glTF, and animcurve, slerp.
    samples = len(clip[0])
    stride = max(1, samples // 150)
    times = [start + k * (end - start) / (samples - 1) for k in range(0, samples, stride)] + [end + 0.5]
    ours = rig.pose(clip, times)
    size = max(1.0, float(np.abs(ours).max()))
    bound = max(1e-6, 5e-7 * size)
    scene, worst = bpy.context.scene, 0.0
    for t, joints in zip(times, ours):
        at_time(scene, t)
        for name, p in zip(rig.joint_names, joints):
            gap = float(np.abs(np.array(y_up(objects[name].matrix_world.translation)) - p).max())
            worst = max(worst, gap)
            assert gap <= bound, f"{source}: {name} at t={t}: Blender {y_up(objects[name].matrix_world.translation)}, animcurve {p}"
    print(f"{source}: {len(times)} times, {len(rig.joint_names)} joints, worst gap {worst:.1e} (size {size:.3g})")


@pytest.mark.filterwarnings("ignore:.*written out as keys")
def test_blender_makes_animcurves_cubic_keys(tmp_path):
    """The bundled walker written as glTF (CUBICSPLINE samplers, its cycles written out) and
    imported by Blender: Blender's keys for every node (translation, rotation) sit at the
    file's key times, with the values animcurve reads there (the importer drops the
    tangents: see the module notes)."""
    clip = animcurve.load(ROOT / "testdata" / "walker.anim")
    rig = animcurve.load_rig(ROOT / "testdata" / "walker.skel")
    out = tmp_path / "walker.glb"
    clip.save(out, rig=rig, range=(0.0, 3.0))
    written = animcurve.load(out)
    objects = import_into_blender(out)

    checked, worst = 0, 0.0
    for obj in objects.values():
        anim = obj.animation_data
        if anim is None or anim.action is None:
            continue
        bag = anim.action.layers[0].strips[0].channelbag(anim.action_slot)
        for fc in bag.fcurves:
            if fc.data_path == "location":
                # Blender's location index i is glTF's component (x, -z, y)[i].
                component, sign = [("x", 1.0), ("z", -1.0), ("y", 1.0)][fc.array_index]
                channel = written[f"{obj.name}.translation.{component}"]
                ours = lambda t: sign * channel.evaluate(t)  # noqa: E731
                keys = len(channel)
            elif fc.data_path == "rotation_quaternion":
                # Blender's (w, x, y, z) is glTF's (w, x, -z, y).
                track = written.rotation(f"{obj.name}.rotation")
                component, sign = [(0, 1.0), (1, 1.0), (3, -1.0), (2, 1.0)][fc.array_index]
                ours = lambda t: sign * track.evaluate([t])[0][component]  # noqa: E731
                keys = len(track)
            else:
                continue
            assert len(fc.keyframe_points) == keys, f"{obj.name} {fc.data_path}[{fc.array_index}]"
            for kp in fc.keyframe_points:
                frame, value = kp.co
                gap = abs(ours(frame / FPS) - value)
                worst = max(worst, gap)
                assert gap <= 1e-6, f"{obj.name} {fc.data_path}[{fc.array_index}] at frame {frame}: {value} vs {ours(frame / FPS)}"
                checked += 1
    assert checked > 500, f"only {checked} keys compared"
    print(f"walker: {checked} of Blender's keys, worst gap {worst:.1e}")


@pytest.mark.filterwarnings("ignore:.*sampled Euler angles written as LINEAR")
def test_blender_plays_animcurves_gltf_sampled_at_its_frame_rate(tmp_path):
    """The walker written with `rate=24` (`convert --rate 24`: LINEAR samplers at Blender's
    frames instead of keys with tangents, which its importer drops): Blender's pose at
    every frame of the three seconds, cycles included, is animcurve's pose of the walker
    itself, within float32's reach (5e-7 of the figure)."""
    clip = animcurve.load(ROOT / "testdata" / "walker.anim")
    rig = animcurve.load_rig(ROOT / "testdata" / "walker.skel")
    out = tmp_path / "walker.glb"
    clip.save(out, rig=rig, range=(0.0, 3.0), rate=FPS)
    objects = import_into_blender(out)
    frames = list(range(3 * FPS + 1))
    ours = rig.pose(clip, [f / FPS for f in frames])
    scene, worst = bpy.context.scene, 0.0
    for frame, joints in zip(frames, ours):
        scene.frame_set(frame)
        for name, p in zip(rig.joint_names, joints):
            gap = float(np.abs(np.array(y_up(objects[name].matrix_world.translation)) - p).max())
            worst = max(worst, gap)
            assert gap <= 1e-6, f"{name} at frame {frame}: Blender {y_up(objects[name].matrix_world.translation)}, animcurve {tuple(p)}"
    print(f"walker sampled at {FPS} fps: {len(frames)} frames, worst gap {worst:.1e}")


def blender_scene():
    """A scene animated the ways Blender files are: a parent empty moved, turned (Euler
    XYZ) and scaled unevenly, a child empty turned in quaternions, and an armature whose
    two bones bend (Euler, pose space), every key Bezier with Blender's default handles."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = FPS, 1.0
    scene.frame_start, scene.frame_end = 0, 48
    parent = bpy.data.objects.new("parent", None)
    child = bpy.data.objects.new("child", None)
    for o in (parent, child):
        scene.collection.objects.link(o)
    child.parent, child.location, child.rotation_mode = parent, (0.0, 0.0, 1.5), "QUATERNION"
    for frame, loc, rot, s in [(0, (0, 0, 0), (0, 0, 0), 1.0), (20, (1, 2, 0.5), (0.3, 0.8, -0.4), 1.5), (48, (-1, 0.5, 0), (1.2, -0.2, 2.0), 0.7)]:
        parent.location, parent.rotation_euler, parent.scale = loc, rot, (s, 1.0, 2.0 - s)
        for prop in ("location", "rotation_euler", "scale"):
            parent.keyframe_insert(prop, frame=frame)
    for frame, q in [(0, (1, 0, 0, 0)), (30, (0.8, 0.5, 0.1, 0.3)), (48, (0.6, -0.4, 0.2, 0.0))]:
        child.rotation_quaternion = q
        child.rotation_quaternion.normalize()
        child.keyframe_insert("rotation_quaternion", frame=frame)

    rig = bpy.data.objects.new("rig", bpy.data.armatures.new("rig"))
    scene.collection.objects.link(rig)
    rig.location = (2.0, 0.0, 0.0)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    bones = rig.data.edit_bones
    upper = bones.new("upper")
    upper.head, upper.tail = (0, 0, 0), (0, 0.3, 1)
    lower = bones.new("lower")
    lower.head, lower.tail, lower.parent, lower.use_connect = (0, 0.3, 1), (0.2, 0.3, 2), upper, True
    bpy.ops.object.mode_set(mode="POSE")
    for frame, r_upper, r_lower in [(0, (0, 0, 0), (0, 0, 0)), (24, (0.5, 0.2, 0), (0, 0.7, 0.3)), (48, (-0.3, 0, 0.6), (0.4, 0, 0))]:
        for name, r in (("upper", r_upper), ("lower", r_lower)):
            bone = rig.pose.bones[name]
            bone.rotation_mode, bone.rotation_euler = "XYZ", r
            bone.keyframe_insert("rotation_euler", frame=frame)
    bpy.ops.object.mode_set(mode="OBJECT")

    def world():
        at = {"parent": parent.matrix_world.translation, "child": child.matrix_world.translation, "rig": rig.matrix_world.translation}
        for name in ("upper", "lower"):
            at[name] = rig.matrix_world @ rig.pose.bones[name].head
        return {name: y_up(p) for name, p in at.items()}

    return scene, world


def test_animcurve_plays_blenders_gltf(tmp_path):
    """Blender's glTF export of `blender_scene` (one animation of every object's active
    action, sampled at each frame as Blender's exporter does by default) read by animcurve:
    every node's world position at every frame, animcurve's pose against Blender's own
    scene, within 1e-5 (float32 samples)."""
    scene, world = blender_scene()
    out = tmp_path / "blender.glb"
    assert bpy.ops.export_scene.gltf(filepath=str(out), export_animation_mode="ACTIVE_ACTIONS") == {"FINISHED"}
    assert animcurve.animation_names(out) and len(animcurve.animation_names(out)) == 1
    clip, rig = animcurve.load(out), animcurve.load_rig(out)
    frames = list(range(0, 49)) + [60]
    ours = rig.pose(clip, [f / FPS for f in frames])
    worst = 0.0
    for frame, joints in zip(frames, ours):
        scene.frame_set(min(frame, 48))  # Blender holds the last key; the file's last sample is held
        theirs = world()
        assert set(theirs) <= set(rig.joint_names), f"animcurve's rig {rig.joint_names} lacks some of {sorted(theirs)}"
        for name, p in zip(rig.joint_names, joints):
            if name not in theirs:
                continue
            gap = float(np.abs(np.array(theirs[name]) - p).max())
            worst = max(worst, gap)
            assert gap <= 1e-5, f"{name} at frame {frame}: Blender {theirs[name]}, animcurve {tuple(p)}"
    print(f"Blender's export: {len(frames)} frames, worst gap {worst:.1e}")


def test_animcurve_plays_blenders_cubic_keys(tmp_path):
    """The same scene exported with its keys as they are (`export_force_sampling=False`:
    CUBICSPLINE samplers from Blender's Bezier keys, at frames 0, 20 and 48, so the spans
    differ in length and a tangent's scaling by its span shows): the parent's location and
    scale channels as animcurve plays them against Blender's own F-curves, at every quarter
    frame, within 1e-6 (Blender's AUTO handles are a third of their span, as a cubic
    Hermite's are, so the curves are the same). Rotations are left out: the exporter makes
    quaternion splines of Euler curves, which is not the same curve between keys."""
    scene, _ = blender_scene()
    out = tmp_path / "keys.glb"
    assert bpy.ops.export_scene.gltf(filepath=str(out), export_animation_mode="ACTIVE_ACTIONS", export_force_sampling=False) == {"FINISHED"}
    clip = animcurve.load(out)
    parent = bpy.data.objects["parent"]
    assert len(clip["parent.translation.x"]) == 3, "Blender wrote its three keys, not samples"
    times = [f / (4 * FPS) for f in range(4 * 48 + 1)]
    ours = {name: clip[name].evaluate(np.array(times)) for name in clip.names}
    worst = 0.0
    for i, t in enumerate(times):
        at_time(scene, t)
        for path, prop in (("translation", parent.location), ("scale", parent.scale)):
            # glTF's (x, y, z) is Blender's (x, -z, y) for a point, (x, z, y) for a scale.
            theirs = y_up(prop) if path == "translation" else (prop[0], prop[2], prop[1])
            for c, value in zip("xyz", theirs):
                gap = abs(ours[f"parent.{path}.{c}"][i] - value)
                worst = max(worst, gap)
                assert gap <= 1e-6, f"parent.{path}.{c} at t={t}: Blender {value}, animcurve {ours[f'parent.{path}.{c}'][i]}"
    print(f"Blender's keys: {len(times)} times, worst gap {worst:.1e}")


@pytest.mark.parametrize("source", ["walker", "131_01.bvh"])
def test_blender_poses_animcurves_usdskel_as_animcurve(source, tmp_path):
    """A rig written by animcurve as a UsdSkel skeleton (`.usda` with a rig: per-frame
    joint samples, Y up in meters; a BVH at its own frame rate) and imported by Blender's
    USD importer as an armature: every joint's world position at the samples, Blender's
    bone heads against animcurve's own pose, within float32's reach (as the glTF test
    above). A layer that left out its units was shown a hundredth of its size (USD's
    fallback is centimetres)."""
    if source == "walker":
        clip = animcurve.load(ROOT / "testdata" / "walker.anim")
        rig, rate = animcurve.load_rig(ROOT / "testdata" / "walker.skel"), 24.0
        start, end = clip.range
        samples = int(round((end - start) * rate)) + 1
    else:
        path = bvh(source)
        clip, rig, rate = animcurve.load(path), animcurve.load_rig(path), None
        start, end = clip.range
        samples = len(clip[0])
    out = tmp_path / "character.usda"
    clip.save(out, rig=rig, rate=rate)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    assert bpy.ops.wm.usd_import(filepath=str(out)) == {"FINISHED"}
    armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    scene = bpy.context.scene
    # Blender plays the layer's time codes (24 a second) as its frames.
    assert scene.render.fps / scene.render.fps_base == FPS
    stride = max(1, samples // 120)
    times = [start + k * (end - start) / (samples - 1) for k in range(0, samples, stride)]
    ours = rig.pose(clip, times)
    size = max(1.0, float(np.abs(ours).max()))
    bound = max(1e-6, 5e-7 * size)
    worst = 0.0
    for t, joints in zip(times, ours):
        at_time(scene, t)
        for name, p in zip(rig.joint_names, joints):
            head = y_up(armature.matrix_world @ armature.pose.bones[name].head)
            gap = float(np.abs(np.array(head) - p).max())
            worst = max(worst, gap)
            assert gap <= bound, f"{source}: {name} at t={t}: Blender {head}, animcurve {tuple(p)}"
    print(f"{source} as UsdSkel: {len(times)} times, {len(rig.joint_names)} joints, worst gap {worst:.1e} (size {size:.3g})")


def test_animcurve_plays_blenders_usdskel(tmp_path):
    """Blender's USD export of `blender_scene` (`wm.usd_export`, a `.usda` text layer, Z up):
    its armature a UsdSkel skeleton with a SkelAnimation, read by animcurve as a rig and
    clip. Every bone's head at every frame, in the armature's own space (what holds the
    skeleton, the armature object's transform, is not read), animcurve's pose against
    Blender's, Blender's Z up turned to Y up as the reader turns it, within 1e-5."""
    scene, _ = blender_scene()
    out = tmp_path / "blender.usda"
    assert bpy.ops.wm.usd_export(filepath=str(out), export_animation=True) == {"FINISHED"}
    clip, rig = animcurve.load(out), animcurve.load_rig(out)
    assert rig.joint_names == ["upper", "lower"]
    armature = bpy.data.objects["rig"]
    frames = list(range(0, 49)) + [60]
    ours = rig.pose(clip, [f / FPS for f in frames])
    worst = 0.0
    for frame, joints in zip(frames, ours):
        scene.frame_set(min(frame, 48))
        for name, p in zip(rig.joint_names, joints):
            head = y_up(armature.pose.bones[name].head)
            gap = float(np.abs(np.array(head) - p).max())
            worst = max(worst, gap)
            assert gap <= 1e-5, f"{name} at frame {frame}: Blender {head}, animcurve {tuple(p)}"
    print(f"Blender's USD export: {len(frames)} frames, worst gap {worst:.1e}")
