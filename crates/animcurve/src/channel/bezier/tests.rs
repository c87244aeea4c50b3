//! The weighted span's solve against the bracketed one, its ends, and its builds.

use super::*;
use crate::test_units::units;

#[test]
fn thirds_are_the_hermite_cubic() {
    // Hermite p0 = 1, p1 = 3, slopes 2 and -1 over 2 s: h(u) at u = t / 2.
    let b = BezierSpan::new(2.0, 1.0, 2.0, None, 3.0, -1.0, None);
    for i in 0..=20 {
        let t = i as f64 * 0.1;
        let u = t / 2.0;
        let (h00, h10, h01, h11) = (
            2.0 * u.powi(3) - 3.0 * u * u + 1.0,
            u.powi(3) - 2.0 * u * u + u,
            -2.0 * u.powi(3) + 3.0 * u * u,
            u.powi(3) - u * u,
        );
        let want = h00 * 1.0 + h10 * 2.0 * 2.0 + h01 * 3.0 - h11 * 2.0;
        assert!((b.value(t) - want).abs() < 1e-14, "t={t}: {} vs {want}", b.value(t));
    }
}

#[test]
fn a_long_handle_pulls_the_curve_and_keeps_its_end_slope() {
    // A flat start with a handle 0.9 of the way: the curve stays low longer.
    let long = BezierSpan::new(1.0, 0.0, 0.0, Some(0.9), 1.0, 0.0, None);
    let short = BezierSpan::new(1.0, 0.0, 0.0, Some(0.1), 1.0, 0.0, None);
    assert!(long.value(0.5) < short.value(0.5));
    // End values and slopes are the keys'.
    for b in [long, short] {
        assert_eq!(b.value(0.0), 0.0);
        assert!((b.value(1.0) - 1.0).abs() < 1e-15);
        assert!(b.slope(0.0).abs() < 1e-12 && b.slope(1.0).abs() < 1e-9);
    }
    // A zero-length handle still has a slope: the other handle's direction.
    let zero = BezierSpan::new(1.0, 0.0, 5.0, Some(0.0), 1.0, 0.0, None);
    assert!(zero.slope(0.0).is_finite());
}

#[test]
fn regression_is_the_ellipse_and_keep_ratio_lands_on_it() {
    // Contained, or outside the square but inside the ellipse: not regressive.
    assert!(!is_regressive(1.0, 1.0) && !is_regressive(1.2, 0.2));
    assert!(is_regressive(1.5, 1.0) && is_regressive(0.0, 1.2));
    // Keep ratio: the ratio kept, the pair just inside the limit.
    let (a, b) = keep_ratio(3.0, 1.5);
    assert!((a / b - 2.0).abs() < 1e-4, "{a} {b}");
    let limit = |x: f64, y: f64| x * x + y * y - 2.0 * (x + y) + x * y + 1.0;
    assert!(limit(a, b) < 0.0 && limit(a + 2e-5, b + 2e-5) > 0.0, "{a} {b}");
    assert!(!is_regressive(a, b));
    // Its time is then monotone: no value twice.
    let s = BezierSpan::new(1.0, 0.0, 1.0, Some(3.0), 1.0, 1.0, Some(1.5));
    let xs: Vec<f64> = (0..=1000).map(|i| s.time_at(i as f64 / 1000.0)).collect();
    assert!(xs.windows(2).all(|w| w[1] >= w[0] - 1e-12));
}

#[test]
fn the_guided_step_is_as_accurate_as_the_bracketed_solve() {
    // Random handle pairs (contained, long, near-zero): the fast path's parameter
    // within 1e-12 of the bracketed solve's to a few ulps, and its value within 1e-12
    // of the cubic's size from the value there.
    let mut unit = units(7);
    let (mut worst_parameter, mut worst_value) = (0.0f64, 0.0f64);
    let mut trusted = 0;
    for case in 0..2000 {
        let pick = |u: f64| match case % 4 {
            0 => 0.05 + 0.5 * u,
            1 => 1.3 * u,
            2 => 1e-9 * u,
            _ => u,
        };
        let (l0, l1) = (pick(unit()), pick(unit()));
        let b = BezierSpan::new(2.0, 0.0, 3.0 * unit() - 1.5, Some(2.0 * l0), 1.0, 1.0, Some(2.0 * l1));
        let size = b.y[1].abs() + b.y[2].abs() + b.y[3].abs();
        for j in 1..200 {
            let target = (j as f64 / 200.0 + 1e-3 * unit()).min(1.0);
            let exact = b.solve(target, (0.0, 1.0), 0.5);
            worst_parameter = worst_parameter.max((b.parameter(target * 2.0) - exact).abs());
            worst_value = worst_value.max((b.value(target * 2.0) - b.value_at(exact)).abs() / size);
            if case % 4 == 0 {
                let step = b.step::<true>(target * 2.0, b.parts_per_second);
                let by_estimate = || estimate_trusts(step.newton(), step.half_curvature, step.rate, b.x_seconds[2]);
                trusted += (step.within_limit() || by_estimate()) as usize;
            }
        }
    }
    assert!(worst_parameter <= 1e-12, "worst parameter gap {worst_parameter:e}");
    assert!(worst_value <= 1e-12, "worst value gap {worst_value:e}");
    // For handles inside their span, the one step is the usual path.
    assert!(trusted > 500 * 199 * 9 / 10, "{trusted} trusted steps of {}", 500 * 199);
}

#[test]
fn every_build_of_the_solve_gives_the_same_bits() {
    // The solve inlined here is this test's baseline build (`mul_add` the C library's
    // `fma`); the dispatched functions run the AVX2 and FMA build where the processor
    // has it. A product and a sum where a fused operation belongs would differ.
    let mut unit = units(3);
    for _ in 0..200 {
        let d = 0.1 + 2.0 * unit();
        let b = BezierSpan::new(
            d,
            unit(),
            4.0 * unit() - 2.0,
            Some(d * unit()),
            unit(),
            1.0,
            Some(d * unit()),
        );
        for _ in 0..50 {
            let t = d * (1e-3 + 0.998 * unit());
            let inline = b.value_inside::<false>(t, b.parts_per_second).to_bits();
            assert_eq!(inline, value_inside_met(&b, t, b.parts_per_second).to_bits(), "t={t}");
            assert_eq!(inline, value_inside_resident(&b, t).to_bits(), "t={t}");
            let u = b.parameter_inside::<false>(t, b.parts_per_second);
            assert_eq!(u.to_bits(), parameter_inside_met(&b, t).to_bits(), "t={t}");
        }
    }
}

#[test]
fn times_off_the_inside_are_the_ends_or_nan() {
    let b = BezierSpan::new(2.0, 1.0, 0.5, Some(1.5), 3.0, -1.0, Some(0.2));
    assert_eq!((b.value(0.0), b.value(-1.0)), (1.0, 1.0));
    assert!((b.value(2.0) - 3.0).abs() < 1e-15 && b.value(2.0) == b.value(5.0));
    assert_eq!((b.parameter(0.0), b.parameter(2.0)), (0.0, 1.0));
    assert!(b.value(f64::NAN).is_nan() && b.parameter(f64::NAN).is_nan());
}

#[test]
fn the_solve_lands_on_the_time_asked() {
    let b = BezierSpan::new(3.0, 0.0, 1.0, Some(2.5), 2.0, -4.0, Some(2.9));
    for i in 1..300 {
        let t = i as f64 * 0.01;
        let u = b.parameter(t);
        assert!((b.time_at(u) * 3.0 - t).abs() < 1e-12, "t={t}");
    }
}

#[test]
fn short_handles_of_every_size_solve_as_the_bracketed_solve() {
    // Handles from 1e-7 to 1e-2 of the span (log-uniform) on one side, the other or
    // both: where x' nearly vanishes at an end, the guide is far off and its part's
    // limit must send the time to the safer paths. Every parameter within 1e-12.
    let mut unit = units(11);
    let short = |u: f64| 10f64.powf(-7.0 + 5.0 * u);
    for case in 0..3000 {
        let (l0, l1) = match case % 3 {
            0 => (short(unit()), unit()),
            1 => (unit(), short(unit())),
            _ => (short(unit()), short(unit())),
        };
        let b = BezierSpan::new(2.0, 0.0, 3.0 * unit() - 1.5, Some(2.0 * l0), 1.0, 1.0, Some(2.0 * l1));
        for j in 1..400 {
            let target = (j as f64 / 400.0 + 1e-3 * unit()).min(1.0);
            let exact = b.solve(target, (0.0, 1.0), 0.5);
            let gap = (b.parameter(target * 2.0) - exact).abs();
            assert!(gap <= 1e-12, "handles {l0:e} and {l1:e}, at {target}: {gap:e} off");
        }
    }
}

#[test]
fn where_the_rate_vanishes_the_values_are_the_bracketed_ones() {
    // A handle of no length makes x' vanish at its end, and two handles each the span's
    // length make it vanish in the middle (x' = 3 (1 - 2u)^2): there the guide's part
    // has no trust at all, and a time whose guess lands exactly on the curve (a miss of
    // 0, as at the middle's time) must still go the safe way, not divide by the
    // vanished rate.
    let cases = [
        (Some(0.0), None),
        (None, Some(0.0)),
        (Some(0.0), Some(0.0)),
        (Some(0.0), Some(1.5)),
        (Some(1.5), Some(1.5)),
    ];
    for (w0, w1) in cases {
        let b = BezierSpan::new(1.5, 0.2, 1.0, w0, -0.4, 2.0, w1);
        for j in 1..3000 {
            let t = 1.5 * j as f64 / 3000.0;
            let exact = b.solve(t / 1.5, (0.0, 1.0), 0.5);
            let (u, v) = (b.parameter(t), b.value(t));
            assert!((u - exact).abs() <= 1e-12, "{w0:?} {w1:?} at {t}: {u} against {exact}");
            assert!((v - b.value_at(exact)).abs() <= 1e-12, "{w0:?} {w1:?} at {t}: {v}");
        }
    }
}
