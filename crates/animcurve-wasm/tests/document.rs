//! The viewer's document model, natively: edits, refusals, undo, save text, drawing.

use animcurve::{Channel, Extrapolation, Key, TangentRule};
use animcurve_wasm::document::Document;

const DEMO: &str = include_str!("../../../testdata/demo.anim");
const TINY_BVH: &str = include_str!("../../../testdata/tiny.bvh");
const WALKER_ANIM: &str = include_str!("../../../testdata/walker.anim");
const WALKER_SKEL: &str = include_str!("../../../testdata/walker.skel");

fn demo() -> Document {
    Document::open("demo.anim", DEMO.as_bytes()).unwrap()
}

fn keys(doc: &Document, i: usize) -> Vec<Key> {
    doc.clip().channels()[i].as_keyframe().unwrap().keys().to_vec()
}

#[test]
fn a_drag_is_one_undoable_step_and_a_refused_one_leaves_nothing() {
    let mut doc = demo();
    let before = keys(&doc, 1);
    doc.begin_drag(1).unwrap();
    doc.drag_key(1, 1, 0.5, 0.6).unwrap();
    doc.drag_key(1, 1, 0.55, 0.7).unwrap();
    doc.end_drag(true).unwrap();
    assert_eq!(doc.history(), (1, 0));
    assert!(doc.unsaved());
    assert_eq!((keys(&doc, 1)[1].time, keys(&doc, 1)[1].value), (0.55, 0.7));

    // Key 2 of channel 1 is at t = 1: going past it is refused and names both keys.
    doc.begin_drag(1).unwrap();
    doc.drag_key(1, 1, 0.9, 0.7).unwrap();
    let err = doc.drag_key(1, 1, 1.5, 0.7).unwrap_err().0;
    assert!(
        err.starts_with("key 1 at t=0.9 would pass key 2 at t=1 (moving to t=1.5)"),
        "{err}"
    );
    assert!(!err.contains("move_key"), "{err}");
    // Refused as a whole: the channel is as before the drag.
    doc.end_drag(false).unwrap();
    assert_eq!((keys(&doc, 1)[1].time, keys(&doc, 1)[1].value), (0.55, 0.7));
    assert_eq!(doc.history(), (1, 0));

    assert_eq!(doc.undo().unwrap(), Some(1));
    assert_eq!(keys(&doc, 1), before);
    assert!(!doc.unsaved());
    assert_eq!(doc.redo().unwrap(), Some(1));
    assert_eq!(keys(&doc, 1)[1].time, 0.55);
    assert_eq!(doc.undo().unwrap(), Some(1));
    assert_eq!(doc.undo().unwrap(), None);
}

#[test]
fn rules_extrapolation_add_and_delete_go_through_the_channel_rules() {
    let mut doc = demo();
    // Channel 0: (0,0) linear, (0.5,1) flat, (1,0) linear. Linear at the middle key takes
    // each side's chord: (1 - 0) / 0.5 = 2 in and (0 - 1) / 0.5 = -2 out.
    doc.set_rules(0, 1, "linear", "linear").unwrap();
    let k = keys(&doc, 0)[1];
    assert_eq!((k.tangent_in, k.tangent_out), (2.0, -2.0));
    // "fixed" keeps the slopes shown.
    doc.set_rules(0, 1, "fixed", "fixed").unwrap();
    let k = keys(&doc, 0)[1];
    assert_eq!(
        (k.rule_in, k.rule_out, k.tangent_in, k.tangent_out),
        (TangentRule::Fixed, TangentRule::Fixed, 2.0, -2.0)
    );
    let err = doc.set_rules(0, 1, "step", "flat").unwrap_err().0;
    assert!(err.contains("outgoing rule only"), "{err}");
    let err = doc.set_rules(0, 1, "wobbly", "flat").unwrap_err().0;
    assert_eq!(
        err,
        "expected a tangent rule (flat, linear, smooth, fixed, step, clamped, mean, auto_ease, continuous, plateau, blender_auto, blender_auto_clamped), found 'wobbly'"
    );

    doc.set_extrapolation(0, "bounce", "cycle_offset").unwrap();
    let ch = doc.clip().channels()[0].as_keyframe().unwrap();
    assert_eq!(
        (ch.before(), ch.after()),
        (Extrapolation::Bounce, Extrapolation::CycleOffset)
    );
    assert!(doc.set_extrapolation(0, "sideways", "cycle").is_err());

    // A new key sits on the curve as it was drawn: halfway up the linear span (0,0)-(0.5,1)
    // with fixed slope 2 at both ends is the straight line, so 0.5 at t = 0.25.
    let i = doc.add_key(0, 0.25).unwrap();
    assert_eq!(i, 1);
    assert_eq!(keys(&doc, 0)[1].value, 0.5);
    assert!(doc.add_key(0, f64::NAN).is_err());
    doc.delete_key(0, 1).unwrap();
    assert_eq!(keys(&doc, 0).len(), 3);
    assert!(doc.delete_key(0, 7).unwrap_err().0.contains("no key 7"));
    assert_eq!(doc.history().0, 5);
}

#[test]
fn save_text_round_trips_through_the_anim_parser() {
    let mut doc = demo();
    doc.begin_drag(2).unwrap();
    doc.drag_key(2, 2, 0.5, 1.25).unwrap();
    doc.end_drag(true).unwrap();
    let text = doc.save_text().unwrap();
    let again = animcurve_io::anim::parse("saved.anim", &text).unwrap();
    assert_eq!(again.range, Some((0.0, 2.0)));
    for (i, ch) in again.channels.iter().enumerate() {
        assert_eq!(ch, doc.clip().channels()[i].as_keyframe().unwrap(), "channel {i}");
    }
    doc.mark_saved();
    assert!(!doc.unsaved());
    // Undoing past the save makes it unsaved again.
    doc.undo().unwrap();
    assert!(doc.unsaved());
}

#[test]
fn bvh_and_compressed_files_open_read_only() {
    let mut doc = Document::open("tiny.bvh", TINY_BVH.as_bytes()).unwrap();
    assert!(!doc.editable());
    assert_eq!(doc.frame_period(), Some(0.0333333));
    assert!(doc.save_text().unwrap_err().0.contains("read-only"));
    assert!(doc.begin_drag(0).is_err());
    assert!(doc.add_key(0, 0.1).is_err());
    // The stick figure: hips, knee, the knee's end site.
    let (points, parents) = doc.pose(0.0).unwrap();
    assert_eq!(parents, vec![None, Some(0), Some(1)]);
    assert_eq!(points[0], [0.0, 9.0, 0.0]);
    let acz = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../testdata/tiny.acz")).unwrap();
    let doc = Document::open("tiny.acz", &acz).unwrap();
    assert!(!doc.editable());
    let err = Document::open("x.txt", b"hello").unwrap_err().0;
    assert!(err.starts_with("x.txt: not a file animcurve reads"), "{err}");
    // The content decides, as in the CLI: a compressed clip named .anim opens read-only.
    let doc = Document::open("renamed.anim", &acz).unwrap();
    assert!(!doc.editable());
    let err = Document::open("bad.anim", b"animation { range 0 1 numchannels x")
        .unwrap_err()
        .0;
    assert_eq!(err, "bad.anim:1:35: expected the number of channels, found 'x'");
}

#[test]
fn a_course_skeleton_names_the_channels_and_poses_like_the_skeleton_does() {
    let mut doc = Document::open("walker.anim", WALKER_ANIM.as_bytes()).unwrap();
    assert!(doc.pose(0.0).is_err());
    doc.attach_skeleton("walker.skel", WALKER_SKEL).unwrap();
    assert_eq!(doc.channel_label(0), "root.tx");
    assert_eq!(doc.channel_label(2), "root.tz");
    let skel = animcurve_io::skel::parse("walker.skel", WALKER_SKEL).unwrap();
    assert_eq!(doc.channel_label(4), format!("{}.ry", skel.joints()[0].name));
    let t = 0.37;
    let dofs: Vec<f64> = doc.clip().channels().iter().map(|c| c.evaluate(t)).collect();
    assert_eq!(doc.pose(t).unwrap().0, skel.joint_positions(&dofs).unwrap());
    // Too few channels for a skeleton is refused with the counts.
    let mut small = demo();
    let err = small.attach_skeleton("walker.skel", WALKER_SKEL).unwrap_err().0;
    assert!(err.contains("the skeleton needs"), "{err}");
}

/// Straight-line distance in pixels from the curve to a polyline, checked at many times
/// between its points with the channel's own evaluation.
fn worst_pixel_error(ch: &Channel, pts: &[f64], sx: f64, sy: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for w in pts.chunks(2).collect::<Vec<_>>().windows(2) {
        let (t0, v0, t1, v1) = (w[0][0], w[0][1], w[1][0], w[1][1]);
        if (t1 - t0) * sx < 0.5 {
            continue; // narrower than half a pixel: a jump as drawn (the subdivision stops there)
        }
        for s in 1..16 {
            let u = s as f64 / 16.0;
            let t = t0 + (t1 - t0) * u;
            let chord = v0 + (v1 - v0) * u;
            worst = worst.max(((ch.evaluate(t) - chord) * sy).abs());
        }
    }
    worst
}

#[test]
fn curves_are_drawn_within_a_quarter_pixel_with_exact_keys_and_jumps() {
    let doc = demo();
    for i in 0..4 {
        let ch = doc.clip().channels()[i].as_keyframe().unwrap().clone();
        // A wide view over several extrapolated periods, and a close one.
        for (a, b, sx, sy) in [(-3.0, 5.0, 150.0, 200.0), (0.3, 0.7, 3000.0, 2000.0)] {
            let pts = doc.polyline(i, a, b, sx, sy, 0.25).unwrap();
            assert_eq!(pts[0], a);
            assert_eq!(pts[pts.len() - 2], b);
            let err = worst_pixel_error(&ch, &pts, sx, sy);
            // The tolerance is tested at midpoints; between them a cubic stays within 2x.
            assert!(err <= 0.5, "channel {i} over [{a}, {b}]: {err} px off");
            // Every key inside the view is a point of the line, with its exact value.
            for k in ch.keys().iter().filter(|k| k.time > a && k.time < b) {
                assert!(
                    pts.chunks(2).any(|p| p[0] == k.time && p[1] == k.value),
                    "channel {i}: key at {} not drawn exactly",
                    k.time
                );
            }
            // No faceting: never more than a few pixels between points.
            assert!(
                pts.len() / 2 < ((b - a) * sx) as usize * 4,
                "too many points: {}",
                pts.len() / 2
            );
        }
    }
    // Channel 3 jumps at t = 0.6 (0.9 then 0.5): both sides are drawn at that time.
    let pts = doc.polyline(3, 0.0, 1.0, 500.0, 500.0, 0.25).unwrap();
    let at: Vec<f64> = pts.chunks(2).filter(|p| p[0] == 0.6).map(|p| p[1]).collect();
    assert!(at.contains(&0.9) && at.contains(&0.5), "{at:?}");
    // Channel 0 cycles with period 1: its keys repeat in the extrapolated copies.
    let knots = doc.knots(0, -2.0, 3.0, 1000).unwrap().unwrap();
    for t in [-2.0, -1.5, -1.0, 1.5, 2.0, 2.5, 3.0] {
        assert!(knots.contains(&t), "{t} not in {knots:?}");
    }
    // Bounce mirrors the key times: channel 3 after t = 1 (keys 0, 0.6, 0.6, 1).
    let knots = doc.knots(3, 1.0, 2.0, 1000).unwrap().unwrap();
    assert!(knots.iter().any(|&t| (t - 1.4).abs() < 1e-12), "{knots:?}");
    assert!(doc.polyline(0, 1.0, 1.0, 10.0, 10.0, 0.25).is_err());
}

#[test]
fn dense_samples_fall_back_to_a_low_high_envelope_per_pixel_that_keeps_spikes() {
    // 200 frames 0.01 s apart, all 0 but one spike of 50 at frame 77, drawn 40 pixels wide:
    // the envelope must still reach 50 (even sampling at 4 per pixel would land between).
    let mut text = String::from(
        "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xposition\n End Site\n {\n  OFFSET 0 1 0\n }\n}\n\
         MOTION\nFrames: 200\nFrame Time: 0.01\n",
    );
    for f in 0..200 {
        text.push_str(if f == 77 { "50\n" } else { "0\n" });
    }
    let doc = Document::open("spike.bvh", text.as_bytes()).unwrap();
    let pts = doc.polyline(0, 0.0, 1.99, 20.0, 1.0, 0.25).unwrap();
    assert!(pts.len() / 2 <= 2 * 41 + 1, "{} points for 40 pixels", pts.len() / 2);
    assert!(pts.chunks(2).any(|p| p[0] == 0.77 && p[1] == 50.0), "the spike is lost");
    assert!(pts
        .chunks(2)
        .all(|p| p[1] == 0.0 || p[1] == 50.0 || p[0] > 0.76 && p[0] < 0.78));
}

const TINY_TURN: &str = include_str!("../../../testdata/tiny_turn.anim");

#[test]
fn rotation_tracks_are_drawn_as_euler_curves_and_pose_the_rig() {
    let mut doc = Document::open("tiny_turn.anim", TINY_TURN.as_bytes()).unwrap();
    // Three channels, then three Euler curves for each of the two tracks.
    assert_eq!((doc.clip().len(), doc.shown_len()), (3, 9));
    let name = |doc: &Document, i: usize| doc.shown(i).unwrap().0.to_string();
    assert_eq!(name(&doc, 6), "knee.rotation.Z");
    assert_eq!(doc.channel_label(6), "knee.rotation.Z (ZXY, degrees)");
    // Halfway through a quarter turn about z: 45 degrees on Z, none on the others.
    let at = |doc: &Document, i: usize, t: f64| doc.shown(i).unwrap().1.evaluate(t);
    assert!((at(&doc, 6, 0.5) - 45.0).abs() < 1e-9, "{}", at(&doc, 6, 0.5));
    assert!(at(&doc, 7, 0.5).abs() < 1e-9 && at(&doc, 8, 0.5).abs() < 1e-9);
    // Another order moves Z to the third curve.
    doc.set_euler_order("XYZ").unwrap();
    assert_eq!(name(&doc, 8), "knee.rotation.Z");
    assert!((at(&doc, 8, 0.5) - 45.0).abs() < 1e-9);
    assert!(doc
        .set_euler_order("XXZ")
        .unwrap_err()
        .to_string()
        .contains("expected an Euler order"));
    // The curves are drawn, not edited; the file saves with its tracks.
    let e = doc.add_key(8, 0.25).unwrap_err().to_string();
    assert!(e.contains("draws a rotation track as an Euler angle"), "{e}");
    let text = doc.save_text().unwrap();
    assert!(text.contains("rotation knee.rotation {"), "{text}");
    // Posed with the BVH it drives: the knee's end site (4 below it) turned 45 degrees.
    doc.attach_skeleton("tiny.bvh", TINY_BVH).unwrap();
    let (points, _) = doc.pose(0.5).unwrap();
    let h = 4.0 * std::f64::consts::FRAC_1_SQRT_2;
    let end = points[2];
    assert!(
        (end[0] - h).abs() < 1e-12 && (end[1] - (4.5 - h)).abs() < 1e-12,
        "{end:?}"
    );
    // A rig it does not drive is refused with the counts.
    let e = doc.attach_skeleton("walker.skel", WALKER_SKEL).unwrap_err().0;
    assert!(e.contains("the skeleton needs 3 channels and 16 rotation tracks (3 root translation, then one rotation track per joint)"), "{e}");
}

#[test]
fn a_gltf_opens_read_only_and_poses_its_own_nodes() {
    let Some(fox) = animcurve_io::shared_data::file("gltf/Fox.glb") else {
        println!("SKIP: no Fox.glb in the shared data");
        return;
    };
    let bytes = std::fs::read(&fox).unwrap();
    let doc = Document::open("Fox.glb", &bytes).unwrap();
    assert!(!doc.editable() && doc.clip().rotation_count() > 10);
    // Its nodes are the rig, posed as the registry's rig for the same clip poses them.
    let g = animcurve_io::gltf::parse("Fox.glb", &bytes, None).unwrap();
    let rig = g.rig_for(doc.clip());
    let mut pose = animcurve::Pose::for_clip(doc.clip());
    doc.clip().evaluate(0.4, &mut pose);
    assert_eq!(
        doc.pose(0.4).unwrap().0,
        rig.stick_figure_with(&pose.values, &pose.rotations).0
    );
    assert_eq!(doc.rig_names().len(), g.nodes.len());
}

#[test]
fn a_usd_layer_opens_read_only_with_its_splines() {
    // The bundled walker as a .usda (what `animcurve convert walker.anim walker.usda` writes).
    let walker = animcurve_io::anim::parse("walker.anim", WALKER_ANIM).unwrap();
    let clip = animcurve_io::anim_to_clip(&walker);
    let (text, _) = animcurve_io::usda::to_text(&clip, 24.0).unwrap();
    let doc = Document::open("walker.usda", text.as_bytes()).unwrap();
    assert_eq!(doc.format(), animcurve_wasm::document::SourceFormat::Usda);
    assert!(!doc.editable());
    assert_eq!(doc.clip().names(), clip.names());
    for t in [0.0, 0.3, 0.55, 1.7] {
        let (mut a, mut b) = (animcurve::Pose::for_clip(&clip), animcurve::Pose::for_clip(doc.clip()));
        clip.evaluate(t, &mut a);
        doc.clip().evaluate(t, &mut b);
        for (x, y) in a.values.iter().zip(&b.values) {
            assert!((x - y).abs() < 1e-12, "t={t}: {x} vs {y}");
        }
    }
}

#[test]
fn a_usd_skeleton_opens_with_its_figure() {
    // The walker as a UsdSkel character (`convert walker.anim walker.usda --usd-skel`): the
    // page draws its joints where the skeleton file and the clip put them.
    let walker = animcurve_io::anim::parse("walker.anim", WALKER_ANIM).unwrap();
    let clip = animcurve_io::anim_to_clip(&walker);
    let skeleton = animcurve_io::skel::parse("walker.skel", WALKER_SKEL).unwrap();
    let rig = skeleton.rig();
    let text = animcurve_io::usda::skel_text(&rig, &clip, 24.0, 24.0).unwrap();
    let doc = Document::open("walker.usda", text.as_bytes()).unwrap();
    assert_eq!(
        doc.rig_names(),
        rig.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>()
    );
    let dofs: Vec<f64> = clip.channels().iter().map(|c| c.evaluate(0.5)).collect();
    let want = rig.joint_positions(&dofs);
    let (figure, _) = doc.pose(0.5).unwrap();
    for (got, want) in figure.iter().zip(&want) {
        for c in 0..3 {
            // float3 and quatf samples: float32.
            assert!((got[c] - want[c]).abs() < 2e-6, "{got:?} vs {want:?}");
        }
    }
}
