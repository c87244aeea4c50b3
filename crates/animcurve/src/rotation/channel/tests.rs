//! Rotation channels against hand-worked rotations: slerp, velocities, the spline, extrapolation.

use super::*;
use crate::rotation::angle_between;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

fn about_z(angle: f64) -> DQuat {
    DQuat::from_rotation_z(angle)
}

fn quarter_turn() -> RotationChannel {
    RotationChannel::new(vec![0.0, 1.0], vec![DQuat::IDENTITY, about_z(FRAC_PI_2)]).unwrap()
}

#[test]
fn velocities_at_the_range_ends_are_the_extrapolations() {
    use crate::extrapolation::Query::{Derivative, DerivativeLeft};
    let w = DVec3::new(0.0, 0.0, FRAC_PI_2);
    let held = quarter_turn();
    let turning = quarter_turn().with_extrapolation(Extrapolation::Linear, Extrapolation::Linear);
    // From outside the range: the extrapolation's rate (0 when held).
    assert_eq!(held.sample(0.0, DerivativeLeft).1, DVec3::ZERO);
    assert_eq!(held.sample(1.0, Derivative).1, DVec3::ZERO);
    assert!((turning.sample(0.0, DerivativeLeft).1 - w).length() < 1e-15);
    assert!((turning.sample(1.0, Derivative).1 - w).length() < 1e-15);
    // From inside: the span's.
    assert!((held.sample(0.0, Derivative).1 - w).length() < 1e-15);
    assert!((held.sample(1.0, DerivativeLeft).1 - w).length() < 1e-15);
}

#[test]
fn slerp_turns_at_a_constant_rate_on_the_shorter_arc() {
    let ch = quarter_turn();
    assert!(angle_between(ch.evaluate(0.5), about_z(FRAC_PI_4)) < 1e-15);
    let w = ch.angular_velocity(0.25);
    assert!((w - DVec3::new(0.0, 0.0, FRAC_PI_2)).length() < 1e-15, "{w}");
    // The second key written as -q is the same rotation: still the short way round.
    let flipped = RotationChannel::new(vec![0.0, 1.0], vec![DQuat::IDENTITY, -about_z(FRAC_PI_2)]).unwrap();
    assert!(angle_between(flipped.evaluate(0.5), about_z(FRAC_PI_4)) < 1e-15);
}

#[test]
fn extrapolation_holds_continues_and_composes_copies() {
    use Extrapolation::*;
    let ch = quarter_turn();
    assert!(angle_between(ch.evaluate(5.0), about_z(FRAC_PI_2)) < 1e-15);
    assert!(angle_between(ch.evaluate(-5.0), DQuat::IDENTITY) < 1e-15);
    let linear = quarter_turn().with_extrapolation(Linear, Linear);
    assert!(angle_between(linear.evaluate(2.0), about_z(PI)) < 1e-14);
    assert!(angle_between(linear.evaluate(-1.0), about_z(-FRAC_PI_2)) < 1e-14);
    // Copy k of cycle_offset: the net quarter turn k times, then the copy.
    let offset = quarter_turn().with_extrapolation(CycleOffset, CycleOffset);
    assert!(angle_between(offset.evaluate(1.5), about_z(PI - FRAC_PI_4)) < 1e-14);
    assert!(angle_between(offset.evaluate(2.0), about_z(PI)) < 1e-14);
    assert!(angle_between(offset.evaluate(-0.5), about_z(-FRAC_PI_4)) < 1e-14);
    let cycle = quarter_turn().with_extrapolation(Cycle, Bounce);
    assert!(angle_between(cycle.evaluate(-0.75), about_z(FRAC_PI_2 / 4.0)) < 1e-14);
    // Bounce: the copy after runs backwards, and so does its velocity.
    assert!(angle_between(cycle.evaluate(1.25), about_z(0.75 * FRAC_PI_2)) < 1e-14);
    assert!((cycle.angular_velocity(1.25).z + FRAC_PI_2).abs() < 1e-14);
}

#[test]
fn jumps_step_and_odd_input() {
    let ch = RotationChannel::with_interpolation(
        vec![0.0, 1.0, 1.0, 2.0],
        vec![DQuat::IDENTITY, about_z(0.5), about_z(2.0), about_z(2.5)],
        RotationInterpolation::Step,
    )
    .unwrap();
    assert!(angle_between(ch.evaluate(1.0), about_z(2.0)) < 1e-15);
    // A step holds the key before it up to the jump: that is the limit from the left.
    assert!(angle_between(ch.evaluate_left(1.0), DQuat::IDENTITY) < 1e-15);
    assert!(angle_between(ch.evaluate(0.99), DQuat::IDENTITY) < 1e-15);
    let slerped = RotationChannel::new(vec![0.0, 1.0, 1.0, 2.0], ch.values().to_vec()).unwrap();
    assert!(angle_between(slerped.evaluate_left(1.0), about_z(0.5)) < 1e-15);
    assert!(angle_between(slerped.evaluate(1.0), about_z(2.0)) < 1e-15);
    assert!(ch.evaluate(f64::NAN).w.is_nan());
    let empty = RotationChannel::new(vec![], vec![]).unwrap();
    assert_eq!(empty.evaluate(3.0), DQuat::IDENTITY);
    // Keys of any length are normalized; none of zero length or going back in time.
    let long = RotationChannel::new(vec![0.0], vec![DQuat::from_xyzw(0.0, 0.0, 3.0, 4.0)]).unwrap();
    assert!((long.values()[0].length() - 1.0).abs() < 1e-15);
    assert!(matches!(
        RotationChannel::new(vec![0.0], vec![DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)]),
        Err(RotationError::NotARotation { index: 0, .. })
    ));
    assert!(matches!(
        RotationChannel::new(vec![1.0, 0.0], vec![DQuat::IDENTITY; 2]),
        Err(RotationError::BadTime { index: 1, .. })
    ));
    assert!(matches!(
        RotationChannel::new(vec![1.0; 3], vec![DQuat::IDENTITY; 3]),
        Err(RotationError::ThreeKeysAtTime { index: 0, .. })
    ));
    // Nor tangents that are not finite, of either kind.
    let two = || RotationChannel::new(vec![0.0, 1.0], vec![DQuat::IDENTITY; 2]).unwrap();
    let nan = DQuat::from_xyzw(0.0, f64::NAN, 0.0, 0.0);
    let e = two().with_tangents(vec![(DQuat::IDENTITY, DQuat::IDENTITY), (nan, DQuat::IDENTITY)]);
    assert_eq!(
        e.unwrap_err().to_string(),
        "key 1: its in tangent must be finite, found x 0 y NaN z 0 w 0"
    );
    let fixed = AngularTangent::Fixed(DVec3::new(0.0, 0.0, f64::INFINITY));
    let e = two().with_angular_tangents(vec![
        (AngularTangent::Flat, fixed),
        (AngularTangent::Flat, AngularTangent::Flat),
    ]);
    assert!(
        matches!(&e, Err(RotationError::BadTangent { index: 0, side: "out", found }) if found.contains("inf")),
        "{e:?}"
    );
}

fn keys() -> (Vec<f64>, Vec<DQuat>) {
    let times = vec![0.0, 0.5, 1.25, 2.0];
    let values = vec![
        DQuat::IDENTITY,
        DQuat::from_euler(glam::EulerRot::ZYX, 0.7, 0.2, -0.4),
        DQuat::from_euler(glam::EulerRot::ZYX, 1.6, -0.5, 0.3),
        DQuat::from_euler(glam::EulerRot::ZYX, 2.0, 0.1, 1.2),
    ];
    (times, values)
}

/// The local angular velocity from the rotations just before and after `t`.
fn numeric_velocity(ch: &RotationChannel, t: f64) -> DVec3 {
    let h = 1e-6;
    rotation_vector(ch.evaluate(t - h).conjugate() * ch.evaluate(t + h)) / (2.0 * h)
}

#[test]
fn the_spline_of_two_smooth_keys_is_slerp() {
    let slerp = quarter_turn();
    let spline = quarter_turn()
        .with_angular_tangents(vec![(AngularTangent::Smooth, AngularTangent::Smooth); 2])
        .unwrap();
    for k in 0..=20 {
        let t = k as f64 / 20.0;
        assert!(angle_between(spline.evaluate(t), slerp.evaluate(t)) < 1e-14, "{t}");
    }
}

#[test]
fn smooth_keys_are_c1_and_rules_set_the_velocity_at_keys() {
    let (times, values) = keys();
    let smooth = RotationChannel::new(times.clone(), values.clone())
        .unwrap()
        .with_angular_tangents(vec![(AngularTangent::Smooth, AngularTangent::Smooth); 4])
        .unwrap();
    for (t, q) in times.iter().zip(&values) {
        assert!(angle_between(smooth.evaluate(*t), *q) < 1e-14, "through the key at {t}");
    }
    for &t in &times[1..3] {
        let (left, right) = (smooth.angular_velocity(t - 1e-9), smooth.angular_velocity(t + 1e-9));
        assert!((left - right).length() < 1e-6, "C1 at {t}: {left} vs {right}");
    }
    // The analytic velocity is the derivative of the curve.
    for t in [0.1, 0.4, 0.8, 1.5, 1.9] {
        let (w, n) = (smooth.angular_velocity(t), numeric_velocity(&smooth, t));
        assert!((w - n).length() < 1e-6, "{t}: {w} vs {n}");
    }
    let fixed = DVec3::new(0.5, -1.0, 2.0);
    let ruled = RotationChannel::new(times, values)
        .unwrap()
        .with_angular_tangents(vec![
            (AngularTangent::Smooth, AngularTangent::Flat),
            (AngularTangent::Fixed(fixed), AngularTangent::Fixed(fixed)),
            (AngularTangent::Linear, AngularTangent::Linear),
            (AngularTangent::Smooth, AngularTangent::Smooth),
        ])
        .unwrap();
    assert!(ruled.angular_velocity(0.0).length() < 1e-12, "flat");
    assert!(
        (ruled.angular_velocity(0.5) - fixed).length() < 1e-12,
        "fixed, out side"
    );
    assert!(
        (numeric_velocity(&ruled, 0.5) - fixed).length() < 1e-5,
        "fixed, both sides"
    );
    // Linear: each side turns as the slerp of its span does.
    let slerp = RotationChannel::new(vec![0.5, 1.25, 2.0], ruled.values()[1..].to_vec()).unwrap();
    assert!((ruled.angular_velocity(1.25) - slerp.angular_velocity(1.25)).length() < 1e-12);
    assert!(
        (ruled.sample(1.25, Query::DerivativeLeft).1 - slerp.sample(1.25, Query::DerivativeLeft).1).length() < 1e-12
    );
}
