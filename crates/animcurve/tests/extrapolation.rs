//! Extrapolation modes, seams, non-finite times and precision, worked by hand.
//!
//! The fixture is a straight line through (1, 1) and (3, 5): slope 2, D = 2, P0 = 1, P1 = 5,
//! so every expected value below is simple arithmetic.

use animcurve::{Channel, Extrapolation, Key, TangentRule};
use Extrapolation::*;

fn line(before: Extrapolation, after: Extrapolation) -> Channel {
    Channel::from_keys([Key::new(1.0, 1.0), Key::new(3.0, 5.0)])
        .unwrap()
        .with_extrapolation(before, after)
}

#[test]
fn values_on_each_side_for_every_mode() {
    // (mode, t, expected value)
    let table = [
        (Constant, -10.0, 1.0),
        (Constant, 10.0, 5.0),
        (Linear, 0.0, -1.0),
        (Linear, 4.0, 7.0),
        (Cycle, 4.0, 3.0),  // local 2
        (Cycle, 5.0, 5.0),  // seam after belongs to P1
        (Cycle, 0.0, 3.0),  // local 2
        (Cycle, -1.0, 1.0), // seam before belongs to P0
        (Cycle, 6.5, 4.0),  // second copy, local 1 + 1.5
        (CycleOffset, 4.0, 7.0),
        (CycleOffset, 0.0, -1.0),
        (CycleOffset, 9.0, 17.0), // seam of the third copy: P1 + 3 * 4
        (CycleOffset, -5.0, -11.0),
        (Bounce, 4.0, 3.0),  // mirrored: local 3 - 1 = 2
        (Bounce, 4.5, 2.0),  // local 1.5
        (Bounce, 5.0, 1.0),  // the mirrored copy ends at P0
        (Bounce, 6.0, 3.0),  // forward again
        (Bounce, 0.5, 2.0),  // mirrored before: local 1 + 0.5
        (Bounce, -1.0, 5.0), // the mirrored copy before ends at P1
    ];
    for (mode, t, want) in table {
        let ch = line(mode, mode);
        assert_eq!(ch.evaluate(t), want, "{mode} at t={t}");
    }
}

#[test]
fn cycle_offset_of_a_line_is_the_whole_line() {
    let ch = line(CycleOffset, CycleOffset);
    for i in -200..200 {
        let t = i as f64 * 0.37;
        let want = 1.0 + 2.0 * (t - 1.0);
        assert!((ch.evaluate(t) - want).abs() <= 1e-12 * want.abs().max(1.0), "t={t}");
        assert!((ch.derivative(t) - 2.0).abs() < 1e-9, "t={t}");
    }
}

#[test]
fn derivatives_and_left_limits_at_seams() {
    let cycle = line(Cycle, Cycle);
    assert_eq!(cycle.evaluate(5.0), 5.0);
    assert_eq!(cycle.evaluate_left(5.0), 5.0);
    assert_eq!(cycle.evaluate(5.0 + 1e-12), cycle.evaluate(1.0 + 1e-12)); // just past the seam: the next copy's start
    assert_eq!(
        cycle.evaluate_left(1.0),
        5.0,
        "left of T0 with cycle is the end of the copy before"
    );
    assert_eq!(cycle.evaluate_left(-1.0), 5.0);
    assert_eq!(cycle.derivative(3.0), 2.0);
    let bounce = line(Bounce, Bounce);
    assert_eq!(bounce.derivative(4.0), -2.0, "a mirrored copy's derivative is negated");
    assert_eq!(
        bounce.derivative(3.0),
        -2.0,
        "the right derivative at T1 is the mirrored copy's"
    );
    assert_eq!(bounce.derivative_left(3.0), 2.0);
    assert_eq!(bounce.derivative(0.0), -2.0);
    let constant = line(Constant, Constant);
    assert_eq!(
        constant.derivative(3.0),
        0.0,
        "the right derivative at T1 is the constant side's"
    );
    assert_eq!(constant.derivative_left(3.0), 2.0);
    let linear = line(Linear, Linear);
    assert_eq!(linear.derivative(-100.0), 2.0);
    assert_eq!(linear.derivative(100.0), 2.0);
}

#[test]
fn linear_uses_the_outer_tangents_and_a_fixed_one_may_kink() {
    let ch = Channel::from_keys([
        Key::fixed(0.0, 0.0, -1.0, 1.0),
        Key::new(1.0, 1.0).rules(TangentRule::Smooth, TangentRule::Flat),
    ])
    .unwrap()
    .with_extrapolation(Linear, Linear);
    assert_eq!(ch.evaluate(-2.0), 2.0); // 0 + (-1) * (-2)
    assert_eq!(ch.evaluate(5.0), 1.0); // flat outgoing: stays at P1
}

#[test]
fn non_finite_times() {
    for mode in Extrapolation::ALL {
        let ch = line(mode, mode);
        assert!(ch.evaluate(f64::NAN).is_nan(), "{mode}");
        assert!(ch.derivative(f64::NAN).is_nan(), "{mode}");
        let (lo, hi) = (ch.evaluate(f64::NEG_INFINITY), ch.evaluate(f64::INFINITY));
        match mode {
            Constant => assert_eq!((lo, hi), (1.0, 5.0)),
            Linear => assert_eq!((lo, hi), (f64::NEG_INFINITY, f64::INFINITY)),
            _ => assert!(lo.is_nan() && hi.is_nan(), "{mode}"),
        }
    }
    // Linear with a zero slope gives the end value, not inf * 0 = NaN.
    let flat = Channel::from_keys([
        Key::new(0.0, 1.0).rules(TangentRule::Flat, TangentRule::Flat),
        Key::new(1.0, 2.0).rules(TangentRule::Flat, TangentRule::Flat),
    ])
    .unwrap()
    .with_extrapolation(Linear, Linear);
    assert_eq!(flat.evaluate(f64::INFINITY), 2.0);
    assert_eq!(flat.evaluate(f64::NEG_INFINITY), 1.0);
}

#[test]
fn a_zero_length_range_cycles_as_constant() {
    for mode in [Cycle, CycleOffset, Bounce] {
        let one = Channel::from_keys([Key::new(2.0, 7.0)])
            .unwrap()
            .with_extrapolation(mode, mode);
        assert_eq!(
            (one.evaluate(-5.0), one.evaluate(2.0), one.evaluate(9.0)),
            (7.0, 7.0, 7.0),
            "{mode}"
        );
        let jump = Channel::from_keys([Key::new(2.0, 7.0), Key::new(2.0, 8.0)])
            .unwrap()
            .with_extrapolation(mode, mode);
        assert_eq!(
            (
                jump.evaluate(-5.0),
                jump.evaluate(2.0),
                jump.evaluate_left(2.0),
                jump.evaluate(9.0)
            ),
            (8.0, 8.0, 8.0, 8.0),
            "{mode}"
        );
        assert!(
            one.evaluate(f64::INFINITY) == 7.0,
            "constant behaviour, so inf is the end value"
        );
    }
}

/// A smooth non-trivial cycle to test precision far from zero.
fn wave() -> Channel {
    let keys = [(0.25, 0.0), (0.5, 1.0), (0.9, -0.5), (1.3, 0.2), (1.75, 0.0)].map(|(t, v)| Key::new(t, v));
    Channel::from_keys(keys).unwrap().with_extrapolation(Cycle, Cycle)
}

#[test]
fn cycling_does_not_drift_far_from_zero() {
    let ch = wave();
    let (t0, t1) = ch.key_range().unwrap();
    let period = t1 - t0;
    let mut state = 12345u64;
    for _ in 0..2000 {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let local = t0 + period * ((state >> 11) as f64 / (1u64 << 53) as f64);
        let k = ((state >> 20) % 600_000_000) as f64 + 1.0; // up to ~1e9 s
        for sign in [1.0, -1.0] {
            let t = local + sign * k * period;
            // t carries the rounding of `k * period` and of the sum: a few ulps of t.
            let slack = 4.0 * f64::EPSILON * t.abs();
            let want = ch.evaluate(local);
            let slope = ch.derivative(local).abs().max(ch.derivative_left(local).abs());
            let bound = slope * slack + 1e-9 * want.abs().max(1.0) + 1e-12;
            assert!(
                (ch.evaluate(t) - want).abs() <= bound,
                "t={t}: {} vs {want}",
                ch.evaluate(t)
            );
        }
    }
}

#[test]
fn offsets_stay_exact_far_from_zero() {
    let ch = line(CycleOffset, CycleOffset);
    for t in [1e9 + 0.5, -1e9 + 0.25, 987654321.125] {
        let want = 1.0 + 2.0 * (t - 1.0);
        assert!((ch.evaluate(t) - want).abs() <= 1e-9 * want.abs(), "t={t}");
    }
}

#[test]
fn a_negative_zero_key_reads_back_as_negative_zero_at_both_ends_and_in_every_copy() {
    // Found by the dense-batch property test: the range ends went through `v + 0.0`.
    let ch = Channel::from_keys([Key::new(0.0, -0.0), Key::new(1.0, 1.0), Key::new(2.0, -0.0)]).unwrap();
    for mode in Extrapolation::ALL {
        let c = ch.clone().with_extrapolation(mode, mode);
        for t in [0.0, 2.0] {
            assert_eq!(c.evaluate(t).to_bits(), (-0.0f64).to_bits(), "{mode:?} at t={t}");
        }
    }
    // A cycled copy lands on key 0 again, with no offset added: -0.0 still.
    let cycled = ch.clone().with_extrapolation(Cycle, Cycle);
    assert_eq!(cycled.evaluate(4.0).to_bits(), (-0.0f64).to_bits());
    assert_eq!(cycled.evaluate(-2.0).to_bits(), (-0.0f64).to_bits());
}
