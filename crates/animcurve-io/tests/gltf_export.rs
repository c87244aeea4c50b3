//! glTF export: the numbers in the file checked by hand (decoded here from the JSON and
//! the base64 buffer, not by our reader), and import(export(x)) giving x's local
//! transforms on the bundled walker, the course's wasp, every shared BVH and every shared
//! glTF sample. (The Khronos validator and three.js check the same files in
//! tests/interchange.)

use std::collections::HashMap;

use animcurve::rig::{Binding, Motion, PositionChannels, Rig, RigJoint};
use animcurve::rotation::{angle_between, Axis};
use animcurve::{AnyChannel, Channel, Clip, Extrapolation, Key, Pose, TangentRule};
use animcurve_io::gltf::export::Interpolation;
use animcurve_io::gltf::{self, export, ExportOptions};
use animcurve_io::{anim, shared_data, skel};
use base64::Engine as _;
use glam::{DQuat, DVec3};
use serde_json::Value;

fn options(range: Option<(f64, f64)>) -> ExportOptions {
    ExportOptions {
        name: "test".into(),
        range,
        sample_rate: None,
    }
}

/// The float32 numbers of accessor `i` of a `.gltf` with one data-URI buffer.
fn accessor(doc: &Value, i: usize) -> Vec<f32> {
    let uri = doc["buffers"][0]["uri"].as_str().unwrap();
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(uri.split_once(',').unwrap().1)
        .unwrap();
    let a = &doc["accessors"][i];
    let view = &doc["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let offset = view["byteOffset"].as_u64().unwrap() as usize;
    let width = match a["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC3" => 3,
        "VEC4" => 4,
        other => panic!("type {other}"),
    };
    let n = a["count"].as_u64().unwrap() as usize * width;
    bytes[offset..offset + 4 * n]
        .chunks(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// One joint at offset (1, 0, 0) translated along x and y by channels 0 and 1.
fn sliding_joint() -> Rig {
    Rig {
        joints: vec![RigJoint {
            name: "root".into(),
            offset: [1.0, 0.0, 0.0],
            channels: vec![
                Binding {
                    motion: Motion::Translate(Axis::X),
                    dof: 0,
                },
                Binding {
                    motion: Motion::Translate(Axis::Y),
                    dof: 1,
                },
            ],
            ..RigJoint::default()
        }],
        degrees: false,
        positions: PositionChannels::AddToOffset,
        association: Default::default(),
    }
}

fn clip_of(channels: Vec<Channel>) -> Clip {
    let mut clip = Clip::new((0.0, 1.0));
    for (i, c) in channels.into_iter().enumerate() {
        clip.push(format!("c{i}"), c).unwrap();
    }
    clip
}

fn linear(keys: &[(f64, f64)]) -> Channel {
    Channel::from_keys(
        keys.iter()
            .map(|&(t, v)| Key::new(t, v).rules(TangentRule::Linear, TangentRule::Linear)),
    )
    .unwrap()
}

#[test]
fn straight_channels_are_linear_keys_with_the_offset_added() {
    let clip = clip_of(vec![
        linear(&[(0.0, 0.0), (1.0, 2.0)]),
        linear(&[(0.0, 5.0), (1.0, 5.0)]),
    ]);
    let out = export(&sliding_joint(), &clip, &options(None)).unwrap();
    let doc: Value = serde_json::from_str(&out.to_gltf()).unwrap();
    let sampler = &doc["animations"][0]["samplers"][0];
    assert_eq!(sampler["interpolation"], "LINEAR");
    assert_eq!(doc["animations"][0]["channels"][0]["target"]["path"], "translation");
    assert_eq!(accessor(&doc, 0), vec![0.0, 1.0]);
    // x = 1 + c0, y = c1, z = 0.
    assert_eq!(accessor(&doc, 1), vec![1.0, 5.0, 0.0, 3.0, 5.0, 0.0]);
    assert_eq!(doc["accessors"][0]["min"][0], 0.0);
    assert_eq!(doc["accessors"][0]["max"][0], 1.0);
}

#[test]
fn a_hermite_channel_is_written_exactly_as_cubicspline_tangents() {
    // Slopes 0.5 and -2 at t = 0 and 1 (per second, as glTF's tangents are).
    let x = Channel::from_keys([Key::fixed(0.0, 0.0, 0.5, 0.5), Key::fixed(1.0, 1.0, -2.0, -2.0)]).unwrap();
    let clip = clip_of(vec![x, linear(&[(0.0, 0.0), (1.0, 0.0)])]);
    let out = export(&sliding_joint(), &clip, &options(None)).unwrap();
    let doc: Value = serde_json::from_str(&out.to_gltf()).unwrap();
    assert_eq!(doc["animations"][0]["samplers"][0]["interpolation"], "CUBICSPLINE");
    // Per key: in-tangent, value, out-tangent (vec3 each); y's slope is 0.
    assert_eq!(
        accessor(&doc, 1),
        vec![0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 0.0, -2.0, 0.0, 0.0, 2.0, 0.0, 0.0, -2.0, 0.0, 0.0]
    );
}

#[test]
fn cycled_copies_are_written_out_over_the_range_and_said() {
    let x =
        linear(&[(0.0, 0.0), (0.5, 1.0), (1.0, 0.0)]).with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle);
    let clip = clip_of(vec![x, linear(&[(0.0, 0.0), (1.0, 0.0)])]);
    let out = export(&sliding_joint(), &clip, &options(Some((0.0, 2.25)))).unwrap();
    let doc: Value = serde_json::from_str(&out.to_gltf()).unwrap();
    assert_eq!(accessor(&doc, 0), vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.25]);
    let xs: Vec<f32> = accessor(&doc, 1).chunks(3).map(|v| v[0]).collect();
    assert_eq!(xs, vec![1.0, 2.0, 1.0, 2.0, 1.0, 1.5]);
    // One channel cycles (the other holds): the note counts it in the singular.
    assert!(
        out.notes
            .iter()
            .any(|n| n.starts_with("1 channel extrapolating past the keys") && n.contains("copies from 0 to 2.25")),
        "{:?}",
        out.notes
    );
}

#[test]
fn channels_that_move_no_node_are_noted_by_count_and_name() {
    let still = || linear(&[(0.0, 0.0), (1.0, 0.0)]);
    let clip = clip_of(vec![still(), still(), still()]);
    let out = export(&sliding_joint(), &clip, &options(None)).unwrap();
    assert!(
        out.notes
            .iter()
            .any(|n| n == "1 channel moving no node, not written ('c2')"),
        "{:?}",
        out.notes
    );
}

#[test]
fn markers_round_trip_through_the_animations_extras_and_keep_the_range_they_need() {
    // 0.7 as float32 is 0.699999988..., below 0.7: the marker at the clip's end comes back
    // at 0.7, the range widened to hold it. The channels hold still after 0.5; the file's
    // keys still reach the clip's end.
    let mut clip = Clip::new((0.0, 0.7));
    clip.push("c0", linear(&[(0.0, 0.0), (0.5, 2.0)])).unwrap();
    clip.push("c1", linear(&[(0.0, 0.0), (0.5, 0.0)])).unwrap();
    clip.add_marker("step", 0.3).unwrap();
    clip.add_marker("end", 0.7).unwrap();
    clip.add_marker("also", 0.3).unwrap();
    clip.add_marker("late", 0.6).unwrap();
    let out = export(&sliding_joint(), &clip, &options(None)).unwrap();
    let doc: Value = serde_json::from_str(&out.to_gltf()).unwrap();
    assert_eq!(
        doc["animations"][0]["extras"]["markers"],
        serde_json::json!([
            {"name": "step", "time": 0.3}, {"name": "also", "time": 0.3},
            {"name": "late", "time": 0.6}, {"name": "end", "time": 0.7}
        ])
    );
    assert_eq!(doc["accessors"][0]["max"][0], f64::from(0.7f32));
    let back = gltf::parse("m.gltf", out.to_gltf().as_bytes(), None).unwrap();
    let clip_back = &back.animations[0].clip;
    let markers: Vec<(&str, f64)> = clip_back.markers().iter().map(|m| (m.name.as_str(), m.time)).collect();
    assert_eq!(markers, [("step", 0.3), ("also", 0.3), ("late", 0.6), ("end", 0.7)]);
    assert_eq!(clip_back.range(), (0.0, 0.7));
    // A .glb holds the same.
    let glb = gltf::parse("m.glb", &out.to_glb(), None).unwrap();
    assert_eq!(glb.animations[0].clip.markers(), clip_back.markers());
}

#[test]
fn the_keys_reach_both_ends_of_the_range_where_the_curves_hold() {
    // Keyed from 0.5 to 1 in a clip of 0 to 2, held outside: three.js takes an animation's
    // length from its keys, so the first sampler gets a held key at 0 and at 2. A Hermite
    // key's tangent on the held side, unused before, becomes 0 (the span to the new key
    // holds).
    let x = Channel::from_keys([Key::fixed(0.5, 0.0, 0.5, 0.5), Key::fixed(1.0, 1.0, -2.0, -2.0)]).unwrap();
    let mut clip = Clip::new((0.0, 2.0));
    clip.push("c0", x).unwrap();
    clip.push("c1", linear(&[(0.5, 0.0), (1.0, 0.0)])).unwrap();
    let out = export(&sliding_joint(), &clip, &options(None)).unwrap();
    let doc: Value = serde_json::from_str(&out.to_gltf()).unwrap();
    assert_eq!(doc["animations"][0]["samplers"][0]["interpolation"], "CUBICSPLINE");
    assert_eq!(accessor(&doc, 0), vec![0.0, 0.5, 1.0, 2.0]);
    assert_eq!(
        (
            doc["accessors"][0]["min"][0].as_f64(),
            doc["accessors"][0]["max"][0].as_f64()
        ),
        (Some(0.0), Some(2.0))
    );
    assert_eq!(
        doc["accessors"][1]["count"], 12,
        "in-tangent, value, out-tangent for 4 keys"
    );
    #[rustfmt::skip]
    let expected = vec![
        0.0, 0.0, 0.0,   1.0, 0.0, 0.0,   0.0, 0.0, 0.0,
        0.0, 0.0, 0.0,   1.0, 0.0, 0.0,   0.5, 0.0, 0.0,
        -2.0, 0.0, 0.0,  2.0, 0.0, 0.0,   0.0, 0.0, 0.0,
        0.0, 0.0, 0.0,   2.0, 0.0, 0.0,   0.0, 0.0, 0.0,
    ];
    assert_eq!(accessor(&doc, 1), expected);
    assert_eq!(out.samplers[0].keys, 4);
    // Read back: the clip's range, and its values everywhere (held outside the keys).
    let back = gltf::parse("r.gltf", out.to_gltf().as_bytes(), None).unwrap();
    let read = &back.animations[0].clip;
    assert_eq!(read.range(), (0.0, 2.0));
    for t in [0.0, 0.25, 0.5, 0.6, 0.75, 0.9, 1.0, 1.5, 2.0] {
        let want = 1.0 + clip.channels()[0].evaluate(t);
        let got = read.channels()[0].evaluate(t);
        assert!((got - want).abs() < 1e-6, "t={t}: {got} vs {want}");
    }
}

#[test]
fn a_step_channel_is_step_and_a_jump_in_a_curve_is_a_one_float32_ramp() {
    let held = Channel::from_keys([
        Key::new(0.0, 1.0).rules(TangentRule::Flat, TangentRule::Step),
        Key::new(1.0, 4.0).rules(TangentRule::Flat, TangentRule::Step),
    ])
    .unwrap();
    let clip = clip_of(vec![held.clone(), held]);
    let out = export(&sliding_joint(), &clip, &options(None)).unwrap();
    assert_eq!(out.samplers[0].interpolation, Interpolation::Step);
    assert_eq!(out.samplers[0].keys, 2);
    // A line that jumps at 0.5: two keys at one time.
    let jump = linear(&[(0.0, 0.0), (0.5, 1.0), (0.5, 3.0), (1.0, 3.0)]);
    let clip = clip_of(vec![jump, linear(&[(0.0, 0.0), (1.0, 0.0)])]);
    let out = export(&sliding_joint(), &clip, &options(None)).unwrap();
    let doc: Value = serde_json::from_str(&out.to_gltf()).unwrap();
    assert_eq!(accessor(&doc, 0), vec![0.0, 0.5f32.next_down(), 0.5, 1.0]);
    let xs: Vec<f32> = accessor(&doc, 1).chunks(3).map(|v| v[0]).collect();
    assert!((xs[1] - 2.0).abs() < 1e-6 && xs[2] == 4.0, "{xs:?}");
}

#[test]
fn bad_requests_are_refused_with_what_was_expected() {
    let clip = clip_of(vec![linear(&[(0.0, 0.0), (1.0, 2.0)])]);
    let e = export(&sliding_joint(), &clip, &options(None)).unwrap_err().to_string();
    assert!(
        e.contains("joint 'root'") && e.contains("the clip has 1 channel;"),
        "{e}"
    );
    let clip = clip_of(vec![
        linear(&[(0.0, 0.0), (1.0, 2.0)]),
        linear(&[(0.0, 0.0), (1.0, 2.0)]),
    ]);
    let e = export(&sliding_joint(), &clip, &options(Some((1.0, 0.0))))
        .unwrap_err()
        .to_string();
    assert!(e.contains("start <= end"), "{e}");
    let nan = AnyChannel::Expression(animcurve::ExpressionChannel::parse("sqrt(t - 0.5)").unwrap());
    let mut clip = Clip::new((0.0, 1.0));
    clip.push("c0", nan).unwrap();
    clip.push("c1", linear(&[(0.0, 0.0), (1.0, 0.0)])).unwrap();
    let e = export(&sliding_joint(), &clip, &options(None)).unwrap_err().to_string();
    assert!(e.contains("not finite"), "{e}");
}

/// Every joint's local translation, rotation and scale, by name.
type Locals = HashMap<String, (DVec3, DQuat, DVec3)>;

fn locals(rig: &Rig, clip: &Clip, t: f64, pose: &mut Pose) -> Locals {
    clip.evaluate(t, pose);
    rig.joints
        .iter()
        .map(|j| {
            (
                j.name.clone(),
                (
                    rig.local_translation(j, &pose.values),
                    rig.local_rotation(j, &pose.values, &pose.rotations),
                    rig.local_scale(j, &pose.values),
                ),
            )
        })
        .collect()
}

/// Export `clip` on `rig`, read the `.glb` back and compare every joint's local
/// transform at `times`, each `(the clip's time, the file's time)`: translations within
/// `1e-6 (1 + |p|)`, rotations within `angle` radians. Returns the worst of each.
fn round_trip(rig: &Rig, clip: &Clip, times: &[TimePair], angle: f64, label: &str) -> (f64, f64) {
    let out = export(rig, clip, &options(None)).unwrap_or_else(|e| panic!("{label}: {e}"));
    let back = gltf::parse(label, &out.to_glb(), None).unwrap_or_else(|e| panic!("{label}: {e}"));
    let back_clip = &back.animations[0].clip;
    let back_rig = back.rig_for(back_clip);
    let (mut pose, mut back_pose) = (Pose::for_clip(clip), Pose::for_clip(back_clip));
    let (mut worst_t, mut worst_r) = (0.0f64, 0.0f64);
    for &(t, file_t) in times {
        let want = locals(rig, clip, t, &mut pose);
        let got = locals(&back_rig, back_clip, file_t, &mut back_pose);
        for (name, (tw, rw, sw)) in &want {
            let (tg, rg, sg) = got.get(name).unwrap_or_else(|| panic!("{label}: no node '{name}'"));
            for (w, g) in [(tw, tg), (sw, sg)] {
                worst_t = worst_t.max(((*w - *g).abs() / (DVec3::ONE + w.abs())).max_element());
            }
            worst_r = worst_r.max(angle_between(*rw, *rg));
        }
    }
    assert!(
        worst_t <= 1e-6,
        "{label}: translation or scale off by {worst_t:e} (relative)"
    );
    assert!(worst_r <= angle, "{label}: rotation off by {worst_r:e} rad");
    (worst_t, worst_r)
}

/// A time in the clip and the time in the file where the file holds the same value.
type TimePair = (f64, f64);

/// Times at which the clip and the file are the same: the file's keys are the clip's
/// breakpoints rounded to float32, so a key time maps to its float32, a time between two
/// keys to the same fraction between their float32s.
fn at_keys_and_between(keys: &[f64]) -> (Vec<TimePair>, Vec<TimePair>) {
    let file = |t: f64| t as f32 as f64;
    let at = keys.iter().map(|&t| (t, file(t))).collect();
    let between = keys
        .windows(2)
        .map(|w| (0.5 * (w[0] + w[1]), 0.5 * (file(w[0]) + file(w[1]))))
        .collect();
    (at, between)
}

/// Times far from any float32 rounding that matters (keys on binary fractions, or times
/// early in a clip): the same in the clip and the file.
fn same(times: Vec<f64>) -> Vec<TimePair> {
    times.into_iter().map(|t| (t, t)).collect()
}

/// Frame times and the midpoints between them.
fn frames_and_midpoints(start: f64, period: f64, frames: usize) -> Vec<f64> {
    (0..2 * frames - 1).map(|i| start + i as f64 * period / 2.0).collect()
}

#[test]
fn the_bundled_walker_comes_back_with_its_local_transforms() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let skeleton = skel::load(root.join("testdata/walker.skel")).unwrap();
    let file = anim::load(root.join("testdata/walker.anim")).unwrap();
    let clip = animcurve_io::anim_to_clip(&file);
    let rig = skeleton.rig();
    let (t0, t1) = clip.range();
    let times = frames_and_midpoints(t0, (t1 - t0) / 60.0, 61);
    // Euler keyframe channels: CUBICSPLINE halved to within 1e-6 rad, float32 on top.
    round_trip(&rig, &clip, &same(times), 2e-6, "walker");
}

#[test]
fn the_course_wasp_comes_back_with_its_local_transforms() {
    let (Some(s), Some(a)) = (
        shared_data::file("cse169/wasp_walk/wasp.skel"),
        shared_data::file("cse169/wasp_walk/wasp_walk.anim"),
    ) else {
        println!("SKIP: the course's wasp is not in the shared data");
        return;
    };
    let rig = skel::load(&s).unwrap().rig();
    let clip = animcurve_io::anim_to_clip(&anim::load(&a).unwrap());
    let (t0, t1) = clip.range();
    round_trip(
        &rig,
        &clip,
        &same(frames_and_midpoints(t0, (t1 - t0) / 120.0, 121)),
        2e-6,
        "wasp",
    );
}

#[test]
fn every_shared_bvh_comes_back_equal_at_its_frames_and_slerped_between() {
    for (path, b) in shared_data::bvhs() {
        let (rig, clip) = (b.rig(), b.to_clip().unwrap());
        let frames: Vec<f64> = b.frame_times();
        let label = path.display().to_string();
        // Samples go out as they are: every sampler LINEAR, one key per frame.
        let out = export(&rig, &clip, &options(None)).unwrap();
        for s in &out.samplers {
            assert_eq!(
                (s.interpolation, s.keys),
                (Interpolation::Linear, b.frames()),
                "{label}: {s:?}"
            );
        }
        let (at, between) = at_keys_and_between(&frames);
        // At the frames, the file's own rotations (float32).
        round_trip(&rig, &clip, &at, 1e-6, &label);
        // Between them, slerp of those: the clip of rotation tracks keyed at the frames.
        let (track_rig, tracks) = rig.rotation_clip(&clip, &frames).unwrap();
        round_trip(&track_rig, &tracks, &between, 1e-6, &label);
    }
}

#[test]
fn every_shared_gltf_animation_comes_back_with_its_numbers() {
    let mut files = shared_data::files("gltf", "gltf");
    files.extend(shared_data::files("gltf", "glb"));
    if files.is_empty() {
        println!("SKIP: no glTF files in the shared data");
        return;
    }
    for path in &files {
        let g = gltf::load(path).unwrap();
        for a in &g.animations {
            let rig = g.rig_for(&a.clip);
            let (t0, t1) = a.clip.range();
            let times = frames_and_midpoints(t0, (t1 - t0).max(1e-3) / 200.0, 201);
            let label = format!("{}#{}", path.display(), a.name);
            round_trip(&rig, &a.clip, &same(times), 1e-6, &label);
            // Rotation samplers stay what they were: as many keys.
            let out = export(&rig, &a.clip, &options(None)).unwrap();
            for s in out.samplers.iter().filter(|s| s.path == "rotation") {
                let name = format!("{}.rotation", rig.joints[s.joint].name);
                let Some(animcurve::Track::Rotation(r)) = a.clip.track(&name) else {
                    panic!("{label}: no track {name}");
                };
                let track = &a.clip.rotations()[r];
                assert_eq!(s.keys, track.len(), "{label}: keys of {}", rig.joints[s.joint].name);
            }
        }
    }
}
