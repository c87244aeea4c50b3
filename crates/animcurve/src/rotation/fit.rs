//! Fitting a rotation track: few keys (a subset of the samples) such that the rotation
//! angle between the fitted curve and every sample is at most the tolerance,
//! guaranteed: the bound is checked on the channel as built, through its own evaluation,
//! against the samples as the channel stores them (normalized).
//!
//! Three curves: `Linear` (slerp between kept samples), `Spline` (the Kim-Kim-Shin spline,
//! each kept key with the angular velocity the samples have there: the time-weighted mean
//! of the slerp velocities of its two sample spans, as `AngularTangent::Fixed`) and
//! `CubicSpline`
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
    2.0 * libm::atan2(DVec3::new(r.x, r.y, r.z).length(), r.w.abs())
}

/// The worst of samples `range` on `ch`: its angle to the sample and its index (the
/// range's start when every angle is 0).
pub(super) fn worst_sample(
    ch: &RotationChannel,
    times: &[f64],
    values: &[DQuat],
    range: std::ops::Range<usize>,
) -> (f64, usize) {
    let first = range.start;
    range
        .map(|i| (angle_between(ch.evaluate(times[i]), values[i]), i))
        .fold((0.0, first), |w, e| if e.0 > w.0 { e } else { w })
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
        let worst = worst_sample(&span, times, &values, a + 1..b);
        if worst.0 > tolerance {
            let m = worst.1;
            keep[m] = true;
            stack.push((a, m));
            stack.push((m, b));
        }
    }
    // For the curves with velocities, spans grown greedily with them solved too (usually
    // far fewer keys); kept when it holds and keeps fewer.
    let solved = if spline {
        super::solved::fit(times, &values, tolerance, &velocities, cubic)?
    } else {
        None
    };
    loop {
        let idx: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
        if let Some((ch, report)) = solved.as_ref().filter(|(ch, _)| ch.len() < idx.len()) {
            return Ok((ch.clone(), report.clone()));
        }
        let ch = build(&idx)?;
        let (max_error, at) = worst_sample(&ch, times, &values, 0..n);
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
        let solved = super::super::solved::fit(&times, &values, 1e-5, &own, false)
            .unwrap()
            .expect("it holds");
        assert_eq!(r.keys, solved.1.keys);
        assert!(r.keys <= 6, "{} keys (16 with the samples' own velocities)", r.keys);
        // glTF's cubic through the same samples: its tangents solved as well.
        let (ch, r) = fit_rotations(&times, &values, 1e-5, RotationInterpolation::CubicSpline).unwrap();
        for (t, q) in times.iter().zip(&values) {
            assert!(angle_between(ch.evaluate(*t), *q) <= 1e-5);
        }
        let sampled_tangents = super::super::solved::fit(&times, &values, 1e-5, &own, true).unwrap();
        assert_eq!(Some(r.keys), sampled_tangents.map(|s| s.1.keys));
        assert!(r.keys <= 6, "{} cubic keys", r.keys);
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
