//! `.anim` version 2: channel names and rotation tracks, their round trips and errors; a
//! course file stays a course file.

use animcurve::rotation::{angle_between, AngularTangent, RotationChannel, RotationInterpolation};
use animcurve::{Channel, Clip, Extrapolation, Key};
use animcurve_io::anim::{self, AnimFile, NamedRotation};
use glam::{DQuat, DVec3};
use proptest::prelude::*;

const QUARTER: &str = "animation {
  version 2
  range 0 1
  numchannels 1
  channel 0 {
    name hip.Yposition
    keys 1 { 0 90 flat flat }
  }
  numrotations 1
  rotation hip.rotation {
    interpolation linear
    extrapolate constant cycle
    keys 2 {
      0 1 0 0 0
      1 0.7071067811865476 0 0 0.7071067811865476
    }
  }
}
";

#[test]
fn a_version_2_file_plays_its_rotation_track() {
    let a = anim::parse("q.anim", QUARTER).unwrap();
    assert_eq!(a.names, ["hip.Yposition"]);
    let clip = animcurve_io::anim_to_clip(&a);
    assert_eq!(clip.names(), ["hip.Yposition"]);
    assert_eq!(clip.rotation_names(), ["hip.rotation"]);
    // Halfway through a quarter turn about z: an eighth turn (hand calculation).
    let half = clip.rotations()[0].evaluate(0.5);
    assert!(angle_between(half, DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4)) < 1e-15);
    // Cycled after the range: t = 1.5 is t = 0.5 again.
    assert!(angle_between(clip.rotations()[0].evaluate(1.5), half) < 1e-15);
    // Written back, it is the same file content.
    assert_eq!(anim::parse("q.anim", &anim::to_string(&a)).unwrap(), a);
}

#[test]
fn course_files_stay_course_files() {
    let a = AnimFile::course(
        Some((0.0, 1.0)),
        vec![Channel::from_keys([Key::new(0.0, 1.0)]).unwrap()],
    );
    let text = anim::to_string(&a);
    assert!(!text.contains("version") && !text.contains("name"), "{text}");
    // A clip of scalar channels with names (a BVH's) saves as a course file too.
    let mut clip = Clip::new((0.0, 1.0));
    clip.push("hip.Xposition", Channel::from_keys([Key::new(0.0, 1.0)]).unwrap())
        .unwrap();
    let text = anim::to_string(&anim::from_clip(&clip, None).unwrap());
    assert!(!text.contains("version") && !text.contains("hip"), "{text}");
    // A marker or a weighted handle makes it version 2, which then keeps the names too
    // (they were dropped: saved and read back, `hip.Xposition` was not there).
    let mut marked = clip.clone();
    marked.add_marker("step", 0.5).unwrap();
    let mut weighted = Clip::new((0.0, 1.0));
    let handle = Key::new(0.0, 1.0).weights(None, Some(0.25));
    weighted
        .push(
            "hip.Xposition",
            Channel::from_keys([handle, Key::new(1.0, 0.0)]).unwrap(),
        )
        .unwrap();
    // With a rotation track it is version 2 and keeps the names.
    let mut tracked = clip.clone();
    tracked
        .push_rotation(
            "hip.rotation",
            RotationChannel::new(vec![0.0], vec![DQuat::IDENTITY]).unwrap(),
        )
        .unwrap();
    for clip in [marked, weighted, tracked] {
        let text = anim::to_string(&anim::from_clip(&clip, None).unwrap());
        assert!(
            text.starts_with("animation {\n  version 2\n") && text.contains("name hip.Xposition"),
            "{text}"
        );
        let back = animcurve_io::anim_to_clip(&anim::parse("x.anim", &text).unwrap());
        assert_eq!(back, clip);
    }
}

#[test]
fn bad_version_2_input_says_where_and_what() {
    let cases: [(&str, &str); 8] = [
        (
            "animation { numrotations 1 }",
            "x.anim:1:13: expected 'range', 'numchannels', 'channel' or '}' ('numrotations' needs 'version 2' first in the file), found 'numrotations'",
        ),
        (
            "animation { version 3 }",
            "x.anim:1:21: expected version 1 or 2 (a newer animcurve may read version 3), found '3'",
        ),
        (
            "animation { version 2 rotation r { keys 1 { 0 1 0 0 } } }",
            "x.anim:1:53: expected the rotation's z, found '}'",
        ),
        (
            "animation { version 2 rotation r { keys 1 { 0 0 0 0 0 } } }",
            "x.anim:1:45: expected a rotation key (key 0: a rotation needs a quaternion of non-zero finite length, found length 0), found '0'",
        ),
        (
            "animation { version 2 rotation r { interpolation squad } }",
            "x.anim:1:50: expected a rotation interpolation (step, linear, nlerp, cubicspline, spline), found 'squad'",
        ),
        (
            "animation { version 2 rotation r { keys 0 { } interpolation step } }",
            "x.anim:1:47: expected 'extrapolate' or '}' ('interpolation' comes before 'keys'), found 'interpolation'",
        ),
        (
            "animation { version 2 channel { name a } channel { name a } }",
            "x.anim:1:57: expected a name no other channel has (channel 0 is called this), found 'a'",
        ),
        (
            "animation { version 2 numrotations 2 rotation r { } }",
            "x.anim:1:53: expected rotation track 1 of 2 (numrotations 2), found '}'",
        ),
    ];
    for (text, want) in cases {
        assert_eq!(anim::parse("x.anim", text).unwrap_err().to_string(), want, "{text}");
    }
    // A name that is not one token is refused before anything is written.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("n.anim");
    let mut a = AnimFile::course(None, vec![]);
    a.rotations.push(NamedRotation {
        name: "left hand".into(),
        channel: RotationChannel::new(vec![0.0], vec![DQuat::IDENTITY]).unwrap(),
    });
    let e = anim::save(&path, &a).unwrap_err().to_string();
    assert!(e.contains("the name 'left hand' cannot be written"), "{e}");
    assert!(!path.exists());
}

fn unit_quat() -> impl Strategy<Value = DQuat> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, 0.1f64..1.0).prop_map(|(x, y, z, w)| DQuat::from_xyzw(x, y, z, w))
}

fn track() -> impl Strategy<Value = RotationChannel> {
    let interpolation = prop::sample::select(RotationInterpolation::ALL.to_vec());
    let mode = prop::sample::select(vec![
        Extrapolation::Constant,
        Extrapolation::Linear,
        Extrapolation::Cycle,
        Extrapolation::CycleOffset,
        Extrapolation::Bounce,
    ]);
    (
        prop::collection::vec((0.001f64..2.0, unit_quat(), unit_quat(), unit_quat()), 1..6),
        interpolation,
        mode.clone(),
        mode,
    )
        .prop_map(|(keys, how, before, after)| {
            let mut t = 0.0;
            let times: Vec<f64> = keys
                .iter()
                .map(|k| {
                    t += k.0;
                    t
                })
                .collect();
            let values = keys.iter().map(|k| k.1).collect();
            let ch = RotationChannel::with_interpolation(times, values, how).unwrap();
            let ch = match how {
                RotationInterpolation::CubicSpline => {
                    ch.with_tangents(keys.iter().map(|k| (k.2, k.3)).collect()).unwrap()
                }
                RotationInterpolation::Spline => ch
                    .with_angular_tangents(
                        keys.iter()
                            .map(|k| {
                                (
                                    AngularTangent::Fixed(DVec3::new(k.2.x, k.2.y, k.2.z)),
                                    AngularTangent::Smooth,
                                )
                            })
                            .collect(),
                    )
                    .unwrap(),
                _ => ch,
            };
            ch.with_extrapolation(before, after)
        })
}

proptest! {
    #[test]
    fn rotation_tracks_save_and_load_bit_identically(tracks in prop::collection::vec(track(), 1..4)) {
        let mut a = AnimFile::course(None, vec![]);
        for (i, channel) in tracks.into_iter().enumerate() {
            a.rotations.push(NamedRotation { name: format!("joint{i}.rotation"), channel });
        }
        let back = anim::parse("rt.anim", &anim::to_string(&a)).unwrap();
        // The range line is written from the keys; everything else is as it was.
        prop_assert_eq!(&back.rotations, &a.rotations);
        for (x, y) in a.rotations.iter().zip(&back.rotations) {
            for t in [-1.0, 0.3, 1.7, 4.2, 11.0] {
                let (p, q) = (x.channel.evaluate(t), y.channel.evaluate(t));
                prop_assert!(p.to_array() == q.to_array() || (p.is_nan() && q.is_nan()));
            }
        }
    }
}

#[test]
fn loop_tangents_are_written_and_read_as_a_channel_line() {
    let text = "animation {\n  version 2\n  range 0 1\n  numchannels 1\n  channel 0 {\n    extrapolate cycle cycle\n    tangents loop\n    keys 3 {\n      0 0 smooth smooth\n      0.5 1 smooth smooth\n      1 0 smooth smooth\n    }\n  }\n}\n";
    let file = animcurve_io::anim::parse("loop.anim", text).unwrap();
    let ch = &file.channels[0];
    assert!(ch.loop_tangents());
    // Across the seam the first key's neighbours are (-0.5, 1) and (0.5, 1): flat.
    assert_eq!(ch.keys()[0].tangent_out, 0.0);
    let again = animcurve_io::anim::to_string(&file);
    assert!(again.contains("    tangents loop\n"), "{again}");
    assert_eq!(animcurve_io::anim::parse("again.anim", &again).unwrap(), file);
    // Version 1 (the course's) has no such line.
    let course = text.replace("  version 2\n", "");
    let e = animcurve_io::anim::parse("course.anim", &course)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("course.anim:6:5: expected 'extrapolate', 'keys' or '}', found 'tangents'"),
        "{e}"
    );
}
