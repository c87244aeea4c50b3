//! Curve fitting: cases with known answers, and the tolerance guarantee.

use animcurve::fit::{fit, FitError};
use animcurve::TangentRule;
use proptest::prelude::*;

fn frames(n: usize, fps: f64) -> Vec<f64> {
    (0..n).map(|i| i as f64 / fps).collect()
}

fn max_error(ch: &animcurve::Channel, t: &[f64], y: &[f64]) -> f64 {
    t.iter()
        .zip(y)
        .map(|(&t, &y)| (ch.evaluate(t) - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_cubic_needs_exactly_two_keys() {
    let t = frames(240, 120.0);
    let y: Vec<f64> = t.iter().map(|t| 3.0 * t * t * t - 2.0 * t * t + 0.5).collect();
    let (ch, report) = fit(&t, &y, 1e-9).unwrap();
    assert_eq!(ch.len(), 2);
    assert!(report.max_error <= 1e-9 && max_error(&ch, &t, &y) <= 1e-9);
}

#[test]
fn a_step_becomes_a_jump_not_a_cluster() {
    let t = frames(100, 30.0);
    let y: Vec<f64> = (0..100).map(|i| if i < 40 { 1.0 } else { 5.0 }).collect();
    let (ch, report) = fit(&t, &y, 0.01).unwrap();
    assert_eq!(report.jumps, 1);
    assert_eq!(ch.len(), 2, "{:?}", ch.keys());
    assert_eq!(ch.keys()[0].rule_out, TangentRule::Step);
    assert_eq!(ch.evaluate(t[39]), 1.0);
    assert_eq!(ch.evaluate(t[40]), 5.0);
}

#[test]
fn noise_below_the_tolerance_is_one_key() {
    let t = frames(500, 60.0);
    let mut state = 1u64;
    let y: Vec<f64> = (0..500)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            2.0 + 0.05 * (((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0)
        })
        .collect();
    let (ch, report) = fit(&t, &y, 0.06).unwrap();
    assert_eq!(ch.len(), 1);
    assert!(report.max_error <= 0.06);
}

#[test]
fn smooth_motion_is_far_fewer_keys_than_samples() {
    let t = frames(600, 120.0);
    let y: Vec<f64> = t
        .iter()
        .map(|t| 30.0 * (1.3 * t).sin() + 10.0 * (4.1 * t).cos())
        .collect();
    let (ch, report) = fit(&t, &y, 0.01).unwrap();
    assert!(report.max_error <= 0.01);
    assert!(ch.len() < 40, "{} keys for 600 samples", ch.len());
}

#[test]
fn fitting_is_deterministic_and_refuses_bad_input() {
    let t = frames(50, 24.0);
    let y: Vec<f64> = t.iter().map(|t| (3.0 * t).sin()).collect();
    assert_eq!(fit(&t, &y, 1e-3).unwrap(), fit(&t, &y, 1e-3).unwrap());
    assert_eq!(fit(&t, &y, -1.0).unwrap_err(), FitError::BadTolerance(-1.0));
    assert!(matches!(fit(&t, &y[..3], 0.1), Err(FitError::LengthMismatch { .. })));
    let mut bad = y.clone();
    bad[7] = f64::NAN;
    assert_eq!(
        fit(&t, &bad, 0.1).unwrap_err().to_string(),
        "sample 7: time 0.2916666666666667 and value NaN must be finite"
    );
    let backwards = [0.0, 1.0, 1.0];
    assert!(matches!(
        fit(&backwards, &[0.0; 3], 0.1),
        Err(FitError::BadSample { index: 2, .. })
    ));
    assert_eq!(fit(&[], &[], 0.1).unwrap().0.len(), 0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]
    #[test]
    fn the_tolerance_holds_on_every_sample(values in prop::collection::vec(-50.0f64..50.0, 1..200), tol in 0.0f64..5.0, smooth in any::<bool>()) {
        // Random walks (smoothed or raw) with occasional big steps.
        let mut y = values.clone();
        if smooth {
            for i in 1..y.len() { y[i] = 0.9 * y[i - 1] + 0.1 * values[i]; }
        }
        let t = frames(y.len(), 30.0);
        let (ch, report) = fit(&t, &y, tol).unwrap();
        prop_assert!(max_error(&ch, &t, &y) <= tol, "max error {} > {}", max_error(&ch, &t, &y), tol);
        prop_assert!(ch.len() <= y.len());
        prop_assert_eq!(report.keys, ch.len());
    }
}
