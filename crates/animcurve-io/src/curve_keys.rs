//! Keys that a file's interpolation plays back as a curve animcurve plays: where to put
//! them, which interpolation holds the curve, and more keys where it does not yet. glTF's
//! samplers use all of it; `.usda` quaternion time samples use its slerp keys.
//!
//! A curve ([`Curve`]) gives N components at any time from either side and its slope.
//! The keys go at its breakpoints (every key and sample time of the channels behind it,
//! over every copy their extrapolation makes in the range) and at the range's ends:
//! - `STEP` when the curve holds still between breakpoints (jumps at keys are STEP's own).
//! - `LINEAR` when it moves on straight lines (slerp arcs, for rotations).
//! - `CUBICSPLINE` otherwise: each key's in-tangent the slope from the left, its
//!   out-tangent the slope from the right, so a cubic Hermite span of ours is written
//!   exactly; any other span (a rotation made of Euler angles, an expression) is checked
//!   at a quarter, half and three quarters of it and halved until the written curve is
//!   within the tolerance there.
//!
//! glTF has no jumps: a jump at a key becomes a ramp from the key's left value one
//! float32 time step before it (a player lands on either side of that step, never in it,
//! at any frame rate). Keys keep the curve's own times; a file writes each rounded to
//! float32 (nearest) with the curve's value and slopes at the breakpoint itself, so each
//! span of the file is the curve's span moved by less than half a float32 time step (a
//! corner of a sampled curve stays a corner; nothing is halved for the rounding). Two
//! breakpoints within one float32 step are one key.

use glam::DQuat;

use crate::FormatError;

/// How far a written scalar may lie from the curve, relative to `max(1, |value|)`: below
/// what float32 holds, so a written curve is the curve to the file's precision.
pub(crate) const SCALAR_TOLERANCE: f64 = 1e-7;
/// How far a written rotation may turn from the curve, in radians (float32 components
/// hold a rotation to about 1e-7).
pub(crate) const ROTATION_TOLERANCE: f64 = 1e-6;
/// The most keys one sampler may have (a curve that never settles would halve forever).
pub(crate) const KEY_LIMIT: usize = 1 << 22;

/// A glTF sampler's interpolation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Each key held until the next.
    Step,
    /// Straight lines (slerp for rotations).
    Linear,
    /// Hermite spans with per-key tangents.
    CubicSpline,
}

impl Interpolation {
    /// The word glTF uses.
    pub fn word(self) -> &'static str {
        match self {
            Interpolation::Step => "STEP",
            Interpolation::Linear => "LINEAR",
            Interpolation::CubicSpline => "CUBICSPLINE",
        }
    }
}

/// One key: time, value, in- and out-slope (per second).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Key<const N: usize> {
    pub t: f64,
    pub v: [f64; N],
    pub tin: [f64; N],
    pub tout: [f64; N],
}

/// The keys of one sampler.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Sampler<const N: usize> {
    pub interpolation: Interpolation,
    pub keys: Vec<Key<N>>,
}

/// A curve of N components to write.
pub(crate) trait Curve<const N: usize> {
    /// The value at `t`; `left`: the limit from below (the earlier side of a jump).
    fn value(&self, t: f64, left: bool) -> [f64; N];
    /// The slope at `t` from the side `left` says; `room` is how far the curve is one
    /// smooth piece on that side.
    fn slope(&self, t: f64, left: bool, room: f64) -> [f64; N];
    /// How far `b` is from `a`, in tolerances (at most 1 passes).
    fn error(&self, a: &[f64; N], b: &[f64; N]) -> f64;
    /// A key as it follows `previous` (rotations: in its hemisphere).
    fn follow(&self, _key: &mut Key<N>, _previous: &Key<N>) {}
    /// The straight mix of two values (rotations: slerp on the shorter arc).
    fn mix(&self, a: &[f64; N], b: &[f64; N], u: f64) -> [f64; N] {
        std::array::from_fn(|k| a[k] + (b[k] - a[k]) * u)
    }
    /// A mixed or Hermite value made a value of the curve (rotations: normalized).
    fn finish(&self, v: [f64; N]) -> [f64; N] {
        v
    }
}

/// A rotation to write as a curve: the rotation at any time from either side. Every such
/// source is a [`Curve`] of `[x, y, z, w]` with the rotation's own arithmetic: slopes by
/// one-sided three-point differences inside the smooth piece (the halving check catches
/// what they miss), keys in their predecessor's hemisphere, slerp, normalizing, and the
/// angle as the error.
pub(crate) trait RotationSource {
    /// The rotation at `t`; `left`: the limit from below.
    fn rotation(&self, t: f64, left: bool) -> DQuat;
}

impl<R: RotationSource + ?Sized> Curve<4> for R {
    fn value(&self, t: f64, left: bool) -> [f64; 4] {
        self.rotation(t, left).to_array()
    }

    fn slope(&self, t: f64, left: bool, room: f64) -> [f64; 4] {
        let h = (room / 4.0).min(1e-4);
        let dir = if left { -1.0 } else { 1.0 };
        let q0 = self.rotation(t, left);
        let aligned = |q: DQuat| if q.dot(q0) < 0.0 { -q } else { q };
        let q1 = aligned(self.rotation(t + dir * h, false));
        let q2 = aligned(self.rotation(t + dir * 2.0 * h, false));
        ((q1 * 4.0 - q0 * 3.0 - q2) * (dir / (2.0 * h))).to_array()
    }

    fn error(&self, a: &[f64; 4], b: &[f64; 4]) -> f64 {
        angle_between(a, b) / ROTATION_TOLERANCE
    }

    fn follow(&self, key: &mut Key<4>, previous: &Key<4>) {
        let dot: f64 = (0..4).map(|k| key.v[k] * previous.v[k]).sum();
        if dot < 0.0 {
            for x in key.v.iter_mut().chain(key.tin.iter_mut()).chain(key.tout.iter_mut()) {
                *x = -*x;
            }
        }
    }

    fn mix(&self, a: &[f64; 4], b: &[f64; 4], u: f64) -> [f64; 4] {
        DQuat::from_array(*a).slerp(DQuat::from_array(*b), u).to_array()
    }

    fn finish(&self, v: [f64; 4]) -> [f64; 4] {
        DQuat::from_array(v).normalize().to_array()
    }
}

/// The float32 time just before `t`.
fn f32_before(t: f64) -> f64 {
    (t as f32).next_down() as f64
}

/// `times` (sorted) with those that fall on one float32 time with an earlier one left out.
pub(crate) fn distinct_in_f32(times: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for t in times {
        if out.last().is_none_or(|&p| (t as f32) > (p as f32)) {
            out.push(t);
        }
    }
    out
}

/// The value a sampler's span gives at `u` in `[0, 1]` (`h`: the span's length).
pub(crate) fn interpolate<const N: usize, C: Curve<N> + ?Sized>(
    curve: &C,
    interpolation: Interpolation,
    a: &Key<N>,
    b: &Key<N>,
    u: f64,
) -> [f64; N] {
    let h = b.t - a.t;
    match interpolation {
        Interpolation::Step => a.v,
        Interpolation::Linear => curve.mix(&a.v, &b.v, u),
        Interpolation::CubicSpline => {
            let (u2, u3) = (u * u, u * u * u);
            let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
            let h10 = u3 - 2.0 * u2 + u;
            let h01 = -2.0 * u3 + 3.0 * u2;
            let h11 = u3 - u2;
            curve.finish(std::array::from_fn(|k| {
                h00 * a.v[k] + h10 * h * a.tout[k] + h01 * b.v[k] + h11 * h * b.tin[k]
            }))
        }
    }
}

/// The keys of `curve` at `times` (sorted, distinct in float32) with `interpolation`;
/// `refine`: halve spans until the written curve holds the curve (see the module notes).
/// `what` names the curve in errors.
pub(crate) fn sample<const N: usize, C: Curve<N> + ?Sized>(
    curve: &C,
    times: &[f64],
    interpolation: Interpolation,
    refine: bool,
    what: &str,
) -> Result<Sampler<N>, FormatError> {
    let cubic = interpolation == Interpolation::CubicSpline;
    let key_at = |t: f64, before: f64, after: f64| -> Key<N> {
        let v = curve.value(t, false);
        if !cubic {
            // Only CUBICSPLINE writes slopes.
            return Key {
                t,
                v,
                tin: [0.0; N],
                tout: [0.0; N],
            };
        }
        let tout = if after > 0.0 {
            Some(curve.slope(t, false, after))
        } else {
            None
        };
        let tin = if before > 0.0 {
            Some(curve.slope(t, true, before))
        } else {
            None
        };
        let (tin, tout) = match (tin, tout) {
            (Some(i), Some(o)) => (i, o),
            (Some(i), None) => (i, i),
            (None, Some(o)) => (o, o),
            (None, None) => ([0.0; N], [0.0; N]),
        };
        Key { t, v, tin, tout }
    };
    let mut keys: Vec<Key<N>> = Vec::with_capacity(times.len());
    for (i, &t) in times.iter().enumerate() {
        let before = if i > 0 { t - times[i - 1] } else { 0.0 };
        let after = times.get(i + 1).map_or(0.0, |&n| n - t);
        let mut key = key_at(t, before, after);
        if interpolation != Interpolation::Step && i > 0 {
            let left = curve.value(t, true);
            let ramp_start = f32_before(t);
            // The ramp starts one float32 step before the key's float32 time: before the
            // jump, after the previous key.
            if curve.error(&left, &key.v) > 1e-3 && (ramp_start as f32) > (times[i - 1] as f32) {
                let mut start = key_at(ramp_start, ramp_start - times[i - 1], 0.0);
                if let Some(previous) = keys.last() {
                    curve.follow(&mut start, previous);
                }
                curve.follow(&mut key, &start);
                let dt = t - ramp_start;
                let ramp: [f64; N] = std::array::from_fn(|k| (key.v[k] - start.v[k]) / dt);
                start.tout = ramp;
                key.tin = ramp;
                keys.push(start);
            }
        }
        keys.push(key);
    }
    let mut out: Vec<Key<N>> = Vec::with_capacity(keys.len());
    for next in keys {
        if out.is_empty() {
            out.push(next);
            continue;
        }
        let mut pending = vec![next];
        while let Some(mut b) = pending.pop() {
            let a = *out.last().expect("a first key");
            curve.follow(&mut b, &a);
            let mid = 0.5 * (a.t + b.t);
            let splittable = refine && (mid as f32) > (a.t as f32) && (mid as f32) < (b.t as f32);
            let holds = !splittable
                || [0.25, 0.5, 0.75].iter().all(|&u| {
                    let t = a.t + u * (b.t - a.t);
                    curve.error(&curve.value(t, false), &interpolate(curve, interpolation, &a, &b, u)) <= 1.0
                });
            if holds {
                out.push(b);
                if out.len() > KEY_LIMIT {
                    return Err(FormatError::Unsupported(format!(
                        "{what}: more than {KEY_LIMIT} keys would be needed to write it within the tolerance"
                    )));
                }
            } else {
                pending.push(b);
                pending.push(key_at(mid, mid - a.t, b.t - mid));
            }
        }
    }
    if let Some(k) = out
        .iter()
        .find(|k| !(k.v.iter().chain(&k.tin).chain(&k.tout).all(|x| x.is_finite())))
    {
        return Err(FormatError::Unsupported(format!(
            "{what}: not finite at t={} (glTF holds finite numbers only)",
            k.t
        )));
    }
    // One key is a held value: CUBICSPLINE asks for two keys, LINEAR holds one.
    let interpolation = if out.len() < 2 && interpolation == Interpolation::CubicSpline {
        Interpolation::Linear
    } else {
        interpolation
    };
    Ok(Sampler {
        interpolation,
        keys: out,
    })
}

/// The angle between two rotations given as `[x, y, z, w]` (either sign, any length: a
/// curve's components between keys are not unit): the core's
/// [`angle_between`](animcurve::rotation::angle_between), on arrays.
pub(crate) fn angle_between(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    animcurve::rotation::angle_between(DQuat::from_array(*a), DQuat::from_array(*b))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `sin` by components: no breakpoints of its own, so only halving holds it.
    struct Sine;

    impl Curve<1> for Sine {
        fn value(&self, t: f64, _left: bool) -> [f64; 1] {
            [t.sin()]
        }
        fn slope(&self, t: f64, _left: bool, _room: f64) -> [f64; 1] {
            [t.cos()]
        }
        fn error(&self, a: &[f64; 1], b: &[f64; 1]) -> f64 {
            (a[0] - b[0]).abs() / SCALAR_TOLERANCE
        }
    }

    #[test]
    fn halving_holds_a_curve_that_is_no_cubic() {
        let s = sample(&Sine, &[0.0, 3.0], Interpolation::CubicSpline, true, "sine").unwrap();
        assert!(s.keys.len() > 10, "{} keys", s.keys.len());
        for w in s.keys.windows(2) {
            for i in 1..10 {
                let u = i as f64 / 10.0;
                let t = w[0].t + u * (w[1].t - w[0].t);
                let got = interpolate(&Sine, Interpolation::CubicSpline, &w[0], &w[1], u)[0];
                // Checked at quarters, so between them within a few tolerances.
                assert!((got - t.sin()).abs() < 4.0 * SCALAR_TOLERANCE, "t={t}");
            }
        }
    }

    /// A jump from 0 to 1 at t = 1.
    struct Jump;

    impl Curve<1> for Jump {
        fn value(&self, t: f64, left: bool) -> [f64; 1] {
            [if t > 1.0 || (t == 1.0 && !left) { 1.0 } else { 0.0 }]
        }
        fn slope(&self, _t: f64, _left: bool, _room: f64) -> [f64; 1] {
            [0.0]
        }
        fn error(&self, a: &[f64; 1], b: &[f64; 1]) -> f64 {
            (a[0] - b[0]).abs() / SCALAR_TOLERANCE
        }
    }

    #[test]
    fn a_jump_is_a_ramp_one_float32_step_long() {
        let s = sample(&Jump, &[0.0, 1.0, 2.0], Interpolation::Linear, false, "jump").unwrap();
        let times: Vec<f32> = s.keys.iter().map(|k| k.t as f32).collect();
        assert_eq!(times, vec![0.0, 1.0f32.next_down(), 1.0, 2.0]);
        let values: Vec<f64> = s.keys.iter().map(|k| k.v[0]).collect();
        assert_eq!(values, vec![0.0, 0.0, 1.0, 1.0]);
        // STEP holds jumps itself.
        let s = sample(&Jump, &[0.0, 1.0, 2.0], Interpolation::Step, false, "jump").unwrap();
        assert_eq!(s.keys.len(), 3);
    }

    #[test]
    fn times_one_float32_apart_are_one_key() {
        let t = 1.0f64;
        let near = t + 1e-12;
        assert_eq!(distinct_in_f32([0.0, t, near, 2.0]), vec![0.0, t, 2.0]);
    }

    #[test]
    fn the_angle_between_ignores_the_sign() {
        let a = [0.0, 0.0, 0.0, 1.0];
        let half = std::f64::consts::FRAC_PI_4;
        let b = [0.0, 0.0, half.sin(), half.cos()];
        assert!((angle_between(&a, &b) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let minus_b = b.map(|x| -x);
        assert!((angle_between(&a, &minus_b) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let longer = b.map(|x| 3.0 * x);
        assert!((angle_between(&a, &longer) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
