//! Fitting a rotation track: few keys (a subset of the samples) such that the rotation
//! angle between the fitted curve and every sample is at most the tolerance,
//! guaranteed: the bound is checked on the channel as built, through its own evaluation,
//! against the samples as the channel stores them (normalized).
//!
//! Three curves: `Linear` (slerp between kept samples), `Spline` (the Kim-Kim-Shin spline:
//! the fewer keys of two fits, each checked at every sample: spans grown greedily with
//! both end velocities solved by least squares, a key's in and out velocities from its two
//! spans; and the split below with each kept key at the angular velocity the samples have
//! there, the time-weighted mean of the slerp velocities of its two sample spans, as
//! `AngularTangent::Fixed`) and `CubicSpline`
//! (glTF's: the components' Hermite, normalized, each kept key's tangent the derivative
//! `q w / 2` of the same velocity, the samples first made one continuous path of
//! quaternions, each in its predecessor's hemisphere, since the components' Hermite does
//! not choose a hemisphere). Either way a span
//! depends on its two keys only, so keys are chosen by splitting at the worst sample (Douglas-Peucker on the rotation
//! angle), with an explicit stack rather than recursion, until every span holds; then the
//! built channel is evaluated at every sample, and any sample rounding pushed past the
//! tolerance becomes a key too.

use glam::{DQuat, DVec3};

use super::channel::{AngularTangent, RotationChannel, RotationError, RotationInterpolation};

/// What a rotation fit kept and achieved.
#[derive(Clone, Debug, PartialEq)]
pub struct RotationFitReport {
    /// Samples given.
    pub samples: usize,
    /// Keys kept.
    pub keys: usize,
    /// The largest angle (radians) between the fitted curve and a sample.
    pub max_error: f64,
    /// The time of that sample.
    pub worst_time: f64,
    /// The tolerance asked for (radians).
    pub tolerance: f64,
}

/// The angle (radians) of the rotation from `a` to `b`; `atan2`, so exact near 0.
pub fn angle_between(a: DQuat, b: DQuat) -> f64 {
    let r = a.conjugate() * b;
    2.0 * DVec3::new(r.x, r.y, r.z).length().atan2(r.w.abs())
}

/// Keys from `values` sampled at `times` (in order, strictly increasing) so that every
/// sample is within `tolerance` radians of the fitted channel; `how` is `Linear`,
/// `CubicSpline` or `Spline` (any other is taken as `Spline`).
pub fn fit_rotations(
    times: &[f64],
    values: &[DQuat],
    tolerance: f64,
    how: RotationInterpolation,
) -> Result<(RotationChannel, RotationFitReport), RotationError> {
    let n = values.len();
    let full = RotationChannel::new(times.to_vec(), values.to_vec())?;
    if let Some(index) = (1..n).find(|&i| times[i] <= times[i - 1]) {
        return Err(RotationError::BadTime {
            index,
            time: times[index],
        });
    }
    let cubic = how == RotationInterpolation::CubicSpline;
    let mut values = full.values().to_vec();
    if cubic {
        for i in 1..n {
            if values[i].dot(values[i - 1]) < 0.0 {
                values[i] = -values[i];
            }
        }
    }
    let spline = how != RotationInterpolation::Linear;
    // The samples' own angular velocity at each sample (the smooth rule over all samples).
    let velocities: Vec<DVec3> = if spline {
        let smooth = full
            .clone()
            .with_angular_tangents(vec![(AngularTangent::Smooth, AngularTangent::Smooth); n])?;
        times.iter().map(|&t| smooth.angular_velocity(t)).collect()
    } else {
        Vec::new()
    };
    // The channel through the samples `keys`.
    let build = |keys: &[usize]| -> Result<RotationChannel, RotationError> {
        let ch = RotationChannel::new(
            keys.iter().map(|&i| times[i]).collect(),
            keys.iter().map(|&i| values[i]).collect(),
        )?;
        if cubic {
            // The derivative of q(t) turning at local angular velocity w: q (0, w) / 2.
            let tangent = |i: usize| {
                let w = velocities[i];
                values[i] * DQuat::from_xyzw(w.x, w.y, w.z, 0.0) * 0.5
            };
            ch.with_tangents(keys.iter().map(|&i| (tangent(i), tangent(i))).collect())
        } else if spline {
            ch.with_angular_tangents(
                keys.iter()
                    .map(|&i| {
                        (
                            AngularTangent::Fixed(velocities[i]),
                            AngularTangent::Fixed(velocities[i]),
                        )
                    })
                    .collect(),
            )
        } else {
            Ok(ch)
        }
    };
    if n <= 2 || tolerance.is_nan() || tolerance < 0.0 {
        let report = RotationFitReport {
            samples: n,
            keys: n,
            max_error: 0.0,
            worst_time: times.first().copied().unwrap_or(0.0),
            tolerance,
        };
        return Ok((full, report));
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        let span = build(&[a, b])?;
        let worst = (a + 1..b)
            .map(|i| (angle_between(span.evaluate(times[i]), values[i]), i))
            .fold((0.0, a), |w, e| if e.0 > w.0 { e } else { w });
        if worst.0 > tolerance {
            let m = worst.1;
            keep[m] = true;
            stack.push((a, m));
            stack.push((m, b));
        }
    }
    // For the spline, spans grown greedily with their velocities solved too (usually far
    // fewer keys); kept when it holds and keeps fewer.
    let solved = if how == RotationInterpolation::Spline {
        solved_spline(times, &values, tolerance, &velocities)?
    } else {
        None
    };
    loop {
        let idx: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
        if let Some((ch, report)) = solved.as_ref().filter(|(ch, _)| ch.len() < idx.len()) {
            return Ok((ch.clone(), report.clone()));
        }
        let ch = build(&idx)?;
        let (max_error, at) = (0..n)
            .map(|i| (angle_between(ch.evaluate(times[i]), values[i]), i))
            .fold((0.0, 0), |w, e| if e.0 > w.0 { e } else { w });
        // Done when the bound holds; also when the worst sample is a key already (its
        // error is the rounding of normalizing; nothing more to keep, so this never loops).
        if max_error <= tolerance || keep[at] {
            let report = RotationFitReport {
                samples: n,
                keys: idx.len(),
                max_error,
                worst_time: times[at],
                tolerance,
            };
            return Ok((ch, report));
        }
        keep[at] = true;
    }
}

/// The spline through samples `values` with keys chosen greedily, each span as long as
/// it can be, its two end velocities solved by least squares (the Kim-Kim-Shin span in
/// rotation vectors about its start, to first order `r(u) = b2 R + (b1 - b2) w1 +
/// (b3 - b2) w3`, linear in `w1` and `w3`), then checked through the channel's own
/// evaluation at every sample in it. A key's in and out velocities come from its two spans
/// (so they may differ a little, as the scalar fit's tangents do). `None` when the whole
/// channel, checked again at every sample, misses the tolerance anywhere.
fn solved_spline(
    times: &[f64],
    values: &[DQuat],
    tolerance: f64,
    velocities: &[DVec3],
) -> Result<Option<(RotationChannel, RotationFitReport)>, RotationError> {
    let n = values.len();
    let span = |a: usize, b: usize, out_a: DVec3, in_b: DVec3| {
        RotationChannel::new(vec![times[a], times[b]], vec![values[a], values[b]])?.with_angular_tangents(vec![
            (AngularTangent::Fixed(out_a), AngularTangent::Fixed(out_a)),
            (AngularTangent::Fixed(in_b), AngularTangent::Fixed(in_b)),
        ])
    };
    // The span (a, b) with solved velocities, if it holds every sample in it: the first
    // order solve, then two corrections solved the same way from what the real span
    // misses by (Gauss-Newton with the first-order Jacobian).
    let fitted = |a: usize, b: usize| -> Result<Option<(DVec3, DVec3)>, RotationError> {
        let (t0, d) = (times[a], times[b] - times[a]);
        let start = values[a].conjugate();
        let whole = super::log_map(start * values[b]);
        let basis = |i: usize| {
            let u = (times[i] - t0) / d;
            let (b1, b2, b3) = (1.0 - (1.0 - u).powi(3), u * u * (3.0 - 2.0 * u), u * u * u);
            (b1 - b2, b2, b3 - b2)
        };
        let mut g = [0.0f64; 3];
        for i in a + 1..b {
            let (f1, _, f3) = basis(i);
            g[0] += f1 * f1;
            g[1] += f1 * f3;
            g[2] += f3 * f3;
        }
        let det = g[0] * g[2] - g[1] * g[1];
        if b - a < 3 || det.abs() <= 1e-12 * (g[0] * g[2]).max(1e-300) {
            let ch = span(a, b, velocities[a], velocities[b])?;
            let holds = (a + 1..b).all(|i| angle_between(ch.evaluate(times[i]), values[i]) <= tolerance);
            return Ok(holds.then_some((velocities[a], velocities[b])));
        }
        // Least squares of `miss(i)` on the two basis functions.
        let solve = |miss: &dyn Fn(usize) -> DVec3| {
            let (mut r1, mut r3) = (DVec3::ZERO, DVec3::ZERO);
            for i in a + 1..b {
                let (f1, _, f3) = basis(i);
                let e = miss(i);
                r1 += f1 * e;
                r3 += f3 * e;
            }
            ((g[2] * r1 - g[1] * r3) / det, (g[0] * r3 - g[1] * r1) / det)
        };
        let (mut w1, mut w3) = solve(&|i| super::log_map(start * values[i]) - basis(i).1 * whole);
        let mut ch = span(a, b, 3.0 * w1 / d, 3.0 * w3 / d)?;
        for _ in 0..2 {
            // What the span misses by, as a rotation vector in its start's frame.
            let (d1, d3) = solve(&|i| {
                let fit = ch.evaluate(times[i]);
                super::log_map(start * values[i]) - super::log_map(start * fit)
            });
            (w1, w3) = (w1 + d1, w3 + d3);
            ch = span(a, b, 3.0 * w1 / d, 3.0 * w3 / d)?;
        }
        let holds = (a + 1..b).all(|i| angle_between(ch.evaluate(times[i]), values[i]) <= tolerance);
        Ok(holds.then_some((3.0 * w1 / d, 3.0 * w3 / d)))
    };
    let (mut keys, mut sides) = (vec![0usize], vec![(DVec3::ZERO, DVec3::ZERO)]);
    let mut a = 0;
    while a < n - 1 {
        // The farthest end that holds: doubling, then bisection between the last that held
        // and the first that did not. The next sample always holds (no sample between).
        let mut good = (a + 1, fitted(a, a + 1)?.unwrap_or((velocities[a], velocities[a + 1])));
        let mut bad = None;
        let mut step = 2;
        while a + step < n {
            match fitted(a, a + step)? {
                Some(v) => good = (a + step, v),
                None => {
                    bad = Some(a + step);
                    break;
                }
            }
            step *= 2;
        }
        let mut hi = bad.unwrap_or(n);
        if bad.is_none() && good.0 < n - 1 {
            // Past the last doubling: try the last sample itself.
            match fitted(a, n - 1)? {
                Some(v) => good = (n - 1, v),
                None => hi = n - 1,
            }
        }
        while hi - good.0 > 1 {
            let mid = (good.0 + hi) / 2;
            match fitted(a, mid)? {
                Some(v) => good = (mid, v),
                None => hi = mid,
            }
        }
        let (b, (out_a, in_b)) = good;
        sides.last_mut().expect("a key").1 = out_a;
        keys.push(b);
        sides.push((in_b, in_b));
        a = b;
    }
    // The first key's in and the last key's out: their other side (for extrapolation).
    sides[0].0 = sides[0].1;
    let ch = RotationChannel::new(
        keys.iter().map(|&i| times[i]).collect(),
        keys.iter().map(|&i| values[i]).collect(),
    )?
    .with_angular_tangents(
        sides
            .iter()
            .map(|&(i, o)| (AngularTangent::Fixed(i), AngularTangent::Fixed(o)))
            .collect(),
    )?;
    let (max_error, at) = (0..n)
        .map(|i| (angle_between(ch.evaluate(times[i]), values[i]), i))
        .fold((0.0, 0), |w, e| if e.0 > w.0 { e } else { w });
    if max_error > tolerance {
        return Ok(None);
    }
    let report = RotationFitReport {
        samples: n,
        keys: keys.len(),
        max_error,
        worst_time: times[at],
        tolerance,
    };
    Ok(Some((ch, report)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_turn_keeps_its_ends_and_a_kink_keeps_its_corner() {
        let times: Vec<f64> = (0..=20).map(|i| i as f64 * 0.1).collect();
        let steady: Vec<DQuat> = times.iter().map(|t| DQuat::from_rotation_z(0.5 * t)).collect();
        let (ch, r) = fit_rotations(&times, &steady, 1e-9, RotationInterpolation::Linear).unwrap();
        assert_eq!((r.keys, ch.times()), (2, &[0.0, 2.0][..]));
        // Turn about z, then about x from t = 1: the corner is kept.
        let kinked: Vec<DQuat> = times
            .iter()
            .map(|&t| {
                if t <= 1.0 {
                    DQuat::from_rotation_z(t)
                } else {
                    DQuat::from_rotation_z(1.0) * DQuat::from_rotation_x(t - 1.0)
                }
            })
            .collect();
        let (ch, r) = fit_rotations(&times, &kinked, 1e-6, RotationInterpolation::Linear).unwrap();
        assert!(ch.times().contains(&1.0), "{:?}", ch.times());
        assert!(r.max_error <= 1e-6 && r.keys == 3, "{r:?}");
    }

    #[test]
    fn a_spline_span_sampled_is_fitted_by_few_keys() {
        // One Kim-Kim-Shin span (a turn of about 0.85 rad with different angular velocities
        // at its ends) sampled 241 times: the solved fit's velocities come from the samples
        // by least squares, so a few keys hold 1e-5 rad where keys with the samples' own
        // velocities (their smooth rule, which does not know the span) need 16.
        let span = RotationChannel::new(
            vec![0.0, 2.0],
            vec![
                DQuat::IDENTITY,
                DQuat::from_rotation_y(0.8) * DQuat::from_rotation_x(0.3),
            ],
        )
        .unwrap()
        .with_angular_tangents(vec![
            (
                AngularTangent::Fixed(DVec3::new(0.1, 0.9, 0.0)),
                AngularTangent::Fixed(DVec3::new(0.1, 0.9, 0.0)),
            ),
            (
                AngularTangent::Fixed(DVec3::new(0.0, -0.2, 0.4)),
                AngularTangent::Fixed(DVec3::new(0.0, -0.2, 0.4)),
            ),
        ])
        .unwrap();
        let times: Vec<f64> = (0..=240).map(|i| i as f64 / 120.0).collect();
        let values: Vec<DQuat> = times.iter().map(|&t| span.evaluate(t)).collect();
        let (ch, r) = fit_rotations(&times, &values, 1e-5, RotationInterpolation::Spline).unwrap();
        for (t, q) in times.iter().zip(&values) {
            assert!(angle_between(ch.evaluate(*t), *q) <= 1e-5);
        }
        let velocities = RotationChannel::new(times.clone(), values.clone())
            .unwrap()
            .with_angular_tangents(vec![(AngularTangent::Smooth, AngularTangent::Smooth); times.len()])
            .unwrap();
        let own: Vec<DVec3> = times.iter().map(|&t| velocities.angular_velocity(t)).collect();
        let solved = solved_spline(&times, &values, 1e-5, &own).unwrap().expect("it holds");
        assert_eq!(r.keys, solved.1.keys);
        assert!(r.keys <= 6, "{} keys (16 with the samples' own velocities)", r.keys);
    }

    #[test]
    fn the_bound_holds_on_noisy_samples_at_every_tolerance() {
        let times: Vec<f64> = (0..300).map(|i| i as f64 / 60.0).collect();
        let noisy: Vec<DQuat> = times
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let jitter = ((i * 7919) % 97) as f64 * 1e-4;
                DQuat::from_euler(
                    glam::EulerRot::ZXY,
                    (2.0 * t).sin(),
                    0.3 * t + jitter,
                    (5.0 * t).cos() * 0.4,
                )
            })
            .collect();
        for how in [
            RotationInterpolation::Linear,
            RotationInterpolation::Spline,
            RotationInterpolation::CubicSpline,
        ] {
            let mut last = usize::MAX;
            for tol in [1e-6, 1e-4, 1e-3, 1e-2, 1e-1] {
                let (ch, r) = fit_rotations(&times, &noisy, tol, how).unwrap();
                for (t, q) in times.iter().zip(&noisy) {
                    assert!(angle_between(ch.evaluate(*t), *q) <= tol, "{how:?} {tol} at {t}");
                }
                assert!(
                    r.keys <= last.saturating_add(2),
                    "{how:?}: a looser tolerance keeps about as many keys or fewer"
                );
                last = r.keys;
            }
            assert!(last < 30, "{how:?}: {last} keys at 0.1 rad");
        }
    }
}
