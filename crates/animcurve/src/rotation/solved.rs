//! The second rotation fit of [`super::fit_rotations`], for the curves whose keys carry
//! velocities (`Spline`) or tangents (`CubicSpline`): keys chosen greedily, each span as
//! long as it can be, its two ends' velocities or tangents solved by least squares from the
//! samples in it, then checked through the channel's own evaluation at every one of them.
//! A key's in and out sides come from its two spans (so they may differ a little, as the
//! scalar fit's tangents do).
//!
//! Each span is linear in its two unknowns to first order, so the solve is a 2x2 system
//! shared by the components, followed by two Gauss-Newton corrections with the same
//! matrix from what the real span misses by:
//! - `Spline` (Kim-Kim-Shin), in rotation vectors about the span's start:
//!   `r(u) = b2 R + (b1 - b2) w1 + (b3 - b2) w3`, with `w1`, `w3` a third of the span times
//!   the out and in velocities and `R` the whole turn.
//! - `CubicSpline` (glTF's), in components: `p(u) = q0 + h01 (q1 - q0) + h10 M0 + h11 M1`
//!   before normalizing, with `M0`, `M1` the tangents times the span.

use glam::{DQuat, DVec3, DVec4};

use super::channel::{AngularTangent, RotationChannel, RotationError};
use super::fit::{worst_sample, RotationFitReport};

/// What one side of a key carries: a velocity (`Spline`) or a tangent (`CubicSpline`),
/// both as four numbers (a velocity's fourth is 0).
type Side = DVec4;

/// The samples and what a span of them is built from.
struct Samples<'a> {
    times: &'a [f64],
    values: &'a [DQuat],
    tolerance: f64,
    /// The samples' own velocities (`Spline`) or tangents (`CubicSpline`), for spans too
    /// short to solve.
    own: Vec<Side>,
    cubic: bool,
}

fn side_of(v: DVec3) -> Side {
    v.extend(0.0)
}

fn quat_of(v: DVec4) -> DQuat {
    DQuat::from_xyzw(v.x, v.y, v.z, v.w)
}

fn vec_of(q: DQuat) -> DVec4 {
    DVec4::new(q.x, q.y, q.z, q.w)
}

impl Samples<'_> {
    /// The channel through samples `keys` with sides `sides` (`(in, out)` per key).
    fn channel(&self, keys: &[usize], sides: &[(Side, Side)]) -> Result<RotationChannel, RotationError> {
        let ch = RotationChannel::new(
            keys.iter().map(|&i| self.times[i]).collect(),
            keys.iter().map(|&i| self.values[i]).collect(),
        )?;
        if self.cubic {
            ch.with_tangents(sides.iter().map(|&(i, o)| (quat_of(i), quat_of(o))).collect())
        } else {
            ch.with_angular_tangents(
                sides
                    .iter()
                    .map(|&(i, o)| (AngularTangent::Fixed(i.truncate()), AngularTangent::Fixed(o.truncate())))
                    .collect(),
            )
        }
    }

    /// The worst sample of `range` on `ch`: its angle and index.
    fn worst(&self, ch: &RotationChannel, range: std::ops::Range<usize>) -> (f64, usize) {
        worst_sample(ch, self.times, self.values, range)
    }

    /// Where sample `i` is in the span's model space: its rotation vector about the span's
    /// start (`Spline`), or its components (`CubicSpline`, the samples already one
    /// continuous path of quaternions).
    fn model_point(&self, a: usize, q: DQuat) -> DVec4 {
        if self.cubic {
            let q = if q.dot(self.values[a]) < 0.0 { -q } else { q };
            vec_of(q)
        } else {
            side_of(super::log_map(self.values[a].conjugate() * q))
        }
    }

    /// The span's basis at fraction `u`: the two unknowns' weights and the weight of the
    /// part the ends fix.
    fn basis(&self, u: f64) -> (f64, f64, f64) {
        if self.cubic {
            let (u2, u3) = (u * u, u * u * u);
            (u3 - 2.0 * u2 + u, u3 - u2, 3.0 * u2 - 2.0 * u3)
        } else {
            let (b1, b2, b3) = (1.0 - (1.0 - u).powi(3), u * u * (3.0 - 2.0 * u), u * u * u);
            (b1 - b2, b3 - b2, b2)
        }
    }

    /// The span `(a, b)` with solved sides (out of `a`, into `b`), if it holds every sample
    /// in it.
    fn fitted(&self, a: usize, b: usize) -> Result<Option<(Side, Side)>, RotationError> {
        let (t0, d) = (self.times[a], self.times[b] - self.times[a]);
        let us: Vec<f64> = (a + 1..b).map(|i| (self.times[i] - t0) / d).collect();
        let mut g = [0.0f64; 3];
        for &u in &us {
            let (f0, f1, _) = self.basis(u);
            g[0] += f0 * f0;
            g[1] += f0 * f1;
            g[2] += f1 * f1;
        }
        let det = g[0] * g[2] - g[1] * g[1];
        let holds = |sides: (Side, Side)| -> Result<Option<(Side, Side)>, RotationError> {
            let ch = self.channel(&[a, b], &[(sides.0, sides.0), (sides.1, sides.1)])?;
            Ok((self.worst(&ch, a + 1..b).0 <= self.tolerance).then_some(sides))
        };
        if us.len() < 2 || det.abs() <= 1e-12 * (g[0] * g[2]).max(1e-300) {
            return holds((self.own[a], self.own[b]));
        }
        // Least squares of `miss(i)` on the two unknowns' weights.
        let solve = |miss: &dyn Fn(usize) -> DVec4| {
            let (mut r0, mut r1) = (DVec4::ZERO, DVec4::ZERO);
            for (k, &u) in us.iter().enumerate() {
                let (f0, f1, _) = self.basis(u);
                let e = miss(a + 1 + k);
                r0 += f0 * e;
                r1 += f1 * e;
            }
            ((g[2] * r0 - g[1] * r1) / det, (g[0] * r1 - g[1] * r0) / det)
        };
        let (start, end) = (self.model_point(a, self.values[a]), self.model_point(a, self.values[b]));
        let fixed = |i: usize| {
            let (_, _, f) = self.basis((self.times[i] - t0) / d);
            if self.cubic {
                start + f * (end - start)
            } else {
                f * end
            }
        };
        // Unknowns to sides: a cubic's tangents are per second; a spline's velocities are
        // three times the unknowns per span.
        let scale = if self.cubic { 1.0 / d } else { 3.0 / d };
        let (mut w0, mut w1) = solve(&|i| self.model_point(a, self.values[i]) - fixed(i));
        for _ in 0..2 {
            let ch = self.channel(&[a, b], &[(w0 * scale, w0 * scale), (w1 * scale, w1 * scale)])?;
            let (d0, d1) =
                solve(&|i| self.model_point(a, self.values[i]) - self.model_point(a, ch.evaluate(self.times[i])));
            (w0, w1) = (w0 + d0, w1 + d1);
        }
        holds((w0 * scale, w1 * scale))
    }
}

/// The fit (see the module notes); `own` are the samples' own velocities, `cubic` picks
/// `CubicSpline` (tangents `q (0, w) / 2` of them) over `Spline`. `None` when the whole
/// channel, checked again at every sample, misses the tolerance anywhere.
pub(crate) fn fit(
    times: &[f64],
    values: &[DQuat],
    tolerance: f64,
    own: &[DVec3],
    cubic: bool,
) -> Result<Option<(RotationChannel, RotationFitReport)>, RotationError> {
    let n = values.len();
    let own = (0..n)
        .map(|i| {
            let w = own[i];
            if cubic {
                vec_of(values[i] * DQuat::from_xyzw(w.x, w.y, w.z, 0.0) * 0.5)
            } else {
                side_of(w)
            }
        })
        .collect();
    let s = Samples {
        times,
        values,
        tolerance,
        own,
        cubic,
    };
    let (mut keys, mut sides) = (vec![0usize], vec![(Side::ZERO, Side::ZERO)]);
    let mut a = 0;
    while a + 1 < n {
        // The farthest end that holds: doubling, then bisection between the last that held
        // and the first that did not. The next sample always holds (none between).
        let mut good = (a + 1, s.fitted(a, a + 1)?.unwrap_or((s.own[a], s.own[a + 1])));
        let mut bad = None;
        let mut step = 2;
        while a + step < n {
            match s.fitted(a, a + step)? {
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
            // Past the last doubling: the last sample itself.
            match s.fitted(a, n - 1)? {
                Some(v) => good = (n - 1, v),
                None => hi = n - 1,
            }
        }
        while hi - good.0 > 1 {
            let mid = (good.0 + hi) / 2;
            match s.fitted(a, mid)? {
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
    // The first key's in side: its out side (for extrapolation).
    sides[0].0 = sides[0].1;
    let ch = s.channel(&keys, &sides)?;
    let (max_error, at) = s.worst(&ch, 0..n);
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
