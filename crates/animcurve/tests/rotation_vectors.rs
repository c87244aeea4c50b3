//! A clip's rotation tracks as rotation vectors (`rig::rotation_tracks_as_vectors`, what
//! `compress` makes of a glTF's tracks), worked by hand: a slerp about one axis has a
//! rotation vector along that axis whose length grows linearly with time.

use animcurve::rig::{is_rotation_vector_clip, rotation_tracks_as_vectors, RigError};
use animcurve::rotation::{angle_between, exp_map, RotationChannel};
use animcurve::{Channel, Clip, Extrapolation, Key};
use glam::DQuat;
use std::f64::consts::PI;

/// A clip of one scalar channel and a slerp about z from 0 to 300 degrees over 1 s (keys
/// at 0, 0.5 and 1: 0, 150 and 300 degrees), cycled after; a marker at 0.5.
fn spinning_clip(after: Extrapolation) -> Clip {
    let mut clip = Clip::new((0.0, 1.0));
    let height = Channel::from_keys([Key::new(0.0, 1.0), Key::new(1.0, 2.0)]).unwrap();
    clip.push("hips.translation.y", height).unwrap();
    let degrees = [0.0f64, 150.0, 300.0];
    let track = RotationChannel::new(
        vec![0.0, 0.5, 1.0],
        degrees.iter().map(|d| DQuat::from_rotation_z(d.to_radians())).collect(),
    )
    .unwrap()
    .with_extrapolation(Extrapolation::Constant, after);
    clip.push_rotation("hips.rotation", track).unwrap();
    clip.add_markers(vec![("step".to_string(), 0.5)]).unwrap();
    clip
}

#[test]
fn a_turn_about_one_axis_is_a_vector_along_it_growing_with_time() {
    let clip = spinning_clip(Extrapolation::Cycle);
    // 0.3 s does not divide the second: the period is shortened to 0.25 s, so the last
    // key is a sample (four steps).
    let vectors = rotation_tracks_as_vectors(&clip, 0.3).unwrap();
    assert!(is_rotation_vector_clip(&vectors));
    assert_eq!(vectors.rotation_count(), 0);
    assert_eq!(
        vectors.names(),
        ["hips.translation.y", "hips.rotvec.x", "hips.rotvec.y", "hips.rotvec.z"]
    );
    assert_eq!(vectors.range(), (0.0, 1.0));
    assert_eq!(vectors.markers().len(), 1);
    let (x, y, z) = (&vectors.channels()[1], &vectors.channels()[2], &vectors.channels()[3]);
    for k in 0..=4 {
        let t = k as f64 * 0.25;
        // Slerp about z: the angle is 300 degrees times t, past the half turn too (the
        // vector stays continuous instead of flipping to -60 degrees at t = 1).
        let want = 300f64.to_radians() * t;
        assert!(
            (z.evaluate(t) - want).abs() < 1e-12,
            "t={t}: {} vs {want}",
            z.evaluate(t)
        );
        assert!(x.evaluate(t).abs() < 1e-12 && y.evaluate(t).abs() < 1e-12);
    }
    // Linear between the samples: halfway from 0.25 to 0.5, the mean of their angles.
    assert!((z.evaluate(0.375) - 300f64.to_radians() * 0.375).abs() < 1e-12);
    // The track's cycle carried over: 1.25 s plays 0.25 s.
    assert!((z.evaluate(1.25) - 75f64.to_radians()).abs() < 1e-12);
    // The scalar channel is the same channel.
    assert_eq!(vectors.channels()[0].evaluate(0.3), clip.channels()[0].evaluate(0.3));
}

#[test]
fn every_sample_has_the_tracks_rotation() {
    // A track that turns about a moving axis: at each sample, exp(v) is the track's rotation.
    let times: Vec<f64> = (0..=8).map(|k| k as f64 / 8.0).collect();
    let values: Vec<DQuat> = times
        .iter()
        .map(|&t| DQuat::from_axis_angle(glam::DVec3::new(1.0, t, 2.0 * t).normalize(), 3.0 * PI * t))
        .collect();
    let mut clip = Clip::new((0.0, 1.0));
    clip.push_rotation("arm.rotation", RotationChannel::new(times, values).unwrap())
        .unwrap();
    let track = &clip.rotations()[0];
    let vectors = rotation_tracks_as_vectors(&clip, 1.0 / 60.0).unwrap();
    for k in 0..=60 {
        let t = k as f64 / 60.0;
        let v = glam::DVec3::new(
            vectors.channels()[0].evaluate(t),
            vectors.channels()[1].evaluate(t),
            vectors.channels()[2].evaluate(t),
        );
        let gap = angle_between(exp_map(v), track.evaluate(t));
        assert!(gap < 1e-9, "t={t}: {gap} rad from the track");
    }
}

#[test]
fn an_extrapolation_that_turns_on_is_refused_naming_the_joint() {
    for mode in [Extrapolation::Linear, Extrapolation::CycleOffset] {
        let e = rotation_tracks_as_vectors(&spinning_clip(mode), 0.25).unwrap_err();
        assert!(
            matches!(e, RigError::Vector { ref joint, .. } if joint == "hips"),
            "{e:?}"
        );
        let said = e.to_string();
        assert!(
            said.contains(&format!(
                "its after extrapolation '{}' turns on past the keys",
                mode.name()
            )),
            "{said}"
        );
    }
    // A period that gives no count is refused, not looped on.
    let e = rotation_tracks_as_vectors(&spinning_clip(Extrapolation::Cycle), 0.0).unwrap_err();
    assert!(e.to_string().starts_with("joint hips: "), "{e}");
}

#[test]
fn a_clip_with_any_rotation_vector_component_is_a_rotation_vector_clip() {
    let line = || Channel::from_keys([Key::new(0.0, 0.0), Key::new(1.0, 1.0)]).unwrap();
    let named = |names: &[&str]| {
        let mut clip = Clip::new((0.0, 1.0));
        for name in names {
            clip.push(*name, line()).unwrap();
        }
        clip
    };
    // Any of the three components names one, as the suffixes list them; a name that only
    // ends like one (no joint before a dot) or another channel does not.
    assert!(is_rotation_vector_clip(&named(&[
        "hips.translation.x",
        "hips.rotvec.y"
    ])));
    assert!(is_rotation_vector_clip(&named(&["arm.rotvec.z"])));
    assert!(!is_rotation_vector_clip(&named(&[
        "hips.translation.x",
        "rotvec.x",
        "hipsrotvec.y"
    ])));
}

#[test]
fn a_layout_mismatch_counts_in_words() {
    use animcurve::rig::channels_and_tracks;
    assert_eq!(channels_and_tracks(1, 1), "1 channel and 1 rotation track");
    assert_eq!(channels_and_tracks(3, 0), "3 channels and 0 rotation tracks");
}
