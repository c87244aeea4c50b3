//! A rotation channel: unit quaternion keys over time, played through the same time mapping
//! as every scalar channel ([`locate`]: copies, seams, direction, jumps, NaN and infinities).
//!
//! The time mapping is shared by handing [`locate`] *unit ends* (`P0 = 0`, `P1 = 1`): the
//! value offset it returns for a `cycle_offset` copy is then that copy's signed number `k`,
//! which the rotation applies as the range's net rotation `k` times. Only the value
//! arithmetic is the rotation's own.
//!
//! Between keys (`t_i <= t < t_i+1`, `u = (t - t_i) / (t_i+1 - t_i)`):
//! - `Step`: the key's rotation until the next key.
//! - `Linear`: slerp on the shorter arc, the hemisphere chosen per span (glTF's rule).
//! - `Nlerp`: the normalized straight mix on the shorter arc: cheaper, not at a constant
//!   rate. At `u` it has turned `2 atan2(u sin(th/2), 1 - u + u cos(th/2))` of the span's
//!   `th`, slerp `u th`: the largest gap is 0.00058 rad (0.033 degrees) for a 30 degree
//!   span, 0.0161 rad (0.92 degrees) for 90, 0.118 rad (6.8 degrees) for 170 (tested).
//! - `CubicSpline`: glTF's CUBICSPLINE: the components' cubic Hermite with the keys' in and
//!   out tangents (per second, so scaled by the span), then normalized.
//! - `Spline`: a C1 rotation spline for keys authored by rule: each side of a key has an
//!   angular velocity ([`AngularTangent`]: flat = 0, linear = the slerp span's, smooth =
//!   the time-weighted mean of the two spans', or fixed), and each span is the cumulative
//!   cubic Bezier of Kim, Kim and Shin (SIGGRAPH 1995): `q_i exp(b1 w1) exp(b2 w2)
//!   exp(b3 w3)` with `b1 = 1 - (1 - u)^3`, `b2 = 3u^2 - 2u^3`, `b3 = u^3`, `w1` and `w3` a
//!   third of the span times the out and in velocities, and `w2` what joins them to the
//!   next key. It passes through the keys with those velocities (local frame), so smooth
//!   and flat keys are C1; a span whose two sides are smooth in a two-key channel is slerp.
//!
//! Outside the keys: `constant` holds the end rotation; `linear` continues the end span's
//! angular velocity; `cycle`, `bounce` repeat; `cycle_offset` composes copy `k` with the
//! net rotation of the range, `(q1 q0^-1)^k`, applied in the world frame (the rotation
//! form of `P1 - P0`). Two keys at one time are a jump: the later one from that time on.
//!
//! Keys are normalized when the channel is built; a key of length zero or not finite is
//! refused. `q` and `-q` are one rotation (the spans pick their hemisphere).

use glam::{DQuat, DVec3};

use crate::extrapolation::{locate, Ends, Extrapolation, Located, Query};

/// How a rotation channel moves between two keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum RotationInterpolation {
    /// Hold each key until the next.
    Step,
    /// Slerp on the shorter arc.
    #[default]
    Linear,
    /// Normalized linear mix on the shorter arc.
    Nlerp,
    /// glTF CUBICSPLINE: Hermite of the components with per-key tangents, normalized.
    CubicSpline,
    /// The C1 spline of Kim, Kim and Shin with per-key angular velocities by rule.
    Spline,
}

impl RotationInterpolation {
    /// Every interpolation, in the order messages list them.
    pub const ALL: [RotationInterpolation; 5] = [
        RotationInterpolation::Step,
        RotationInterpolation::Linear,
        RotationInterpolation::Nlerp,
        RotationInterpolation::CubicSpline,
        RotationInterpolation::Spline,
    ];

    /// Its word in files and on the command line: `step`, `linear`, `nlerp`,
    /// `cubicspline`, `spline`.
    pub fn name(self) -> &'static str {
        match self {
            RotationInterpolation::Step => "step",
            RotationInterpolation::Linear => "linear",
            RotationInterpolation::Nlerp => "nlerp",
            RotationInterpolation::CubicSpline => "cubicspline",
            RotationInterpolation::Spline => "spline",
        }
    }

    /// The interpolation a word names.
    pub fn from_name(word: &str) -> Option<RotationInterpolation> {
        RotationInterpolation::ALL.into_iter().find(|i| i.name() == word)
    }
}

/// How one side of a key finds its angular velocity in a `Spline` channel (local frame,
/// rad/s), the rotation form of the scalar tangent rules.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum AngularTangent {
    /// No turning at the key.
    Flat,
    /// The slerp velocity of the span on this side.
    Linear,
    /// The time-weighted mean of the two spans' slerp velocities (one span at the ends).
    #[default]
    Smooth,
    /// This angular velocity.
    Fixed(DVec3),
}

/// Why a rotation channel was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RotationError {
    /// Times and rotations (or tangents) differ in number.
    #[error("{times} times but {values} {what}")]
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of the other.
        values: usize,
        /// What the other is.
        what: &'static str,
    },
    /// A time that is not finite, or that goes back.
    #[error("key {index}: time {time} must be finite and not before the key before it")]
    BadTime {
        /// Which key.
        index: usize,
        /// Its time.
        time: f64,
    },
    /// Three keys at one time.
    #[error("keys {index} to {}: three keys at t={time} (a jump has two)", index + 2)]
    ThreeKeysAtTime {
        /// The first of them.
        index: usize,
        /// The time.
        time: f64,
    },
    /// A key that is no rotation.
    #[error("key {index}: a rotation needs a quaternion of non-zero finite length, found length {length}")]
    NotARotation {
        /// Which key.
        index: usize,
        /// Its length.
        length: f64,
    },
    /// A tangent with a component that is not a finite number.
    #[error("key {index}: its {side} tangent must be finite, found {found}")]
    BadTangent {
        /// Which key.
        index: usize,
        /// `in` or `out`.
        side: &'static str,
        /// The tangent as given.
        found: String,
    },
}

/// Key `index`'s `side` tangent (`in` or `out`, its `components`, `shown` in an error),
/// refused unless finite: one NaN would make every sample of its spans NaN, and the
/// compiled form's error-bounded tabulation would refine those spans to its finest step.
pub(crate) fn check_tangent(
    index: usize,
    side: &'static str,
    components: &[f64],
    shown: impl FnOnce() -> String,
) -> Result<(), RotationError> {
    if components.iter().all(|c| c.is_finite()) {
        return Ok(());
    }
    Err(RotationError::BadTangent {
        index,
        side,
        found: shown(),
    })
}

/// Unit quaternion keys over time (see the module notes).
#[derive(Clone, Debug, PartialEq)]
pub struct RotationChannel {
    pub(super) times: Vec<f64>,
    pub(super) values: Vec<DQuat>,
    /// Per key, the in and out tangents (per second) of `CubicSpline`.
    tangents: Vec<(DQuat, DQuat)>,
    /// Per key, the in and out angular velocities (local, rad/s) of `Spline`.
    pub(super) velocities: Vec<(DVec3, DVec3)>,
    pub(super) interpolation: RotationInterpolation,
    before: Extrapolation,
    after: Extrapolation,
}

fn check_rotation(index: usize, q: DQuat) -> Result<DQuat, RotationError> {
    let length = q.length();
    if !(length.is_finite() && length > 0.0) {
        return Err(RotationError::NotARotation { index, length });
    }
    // A key that is unit to rounding stays as it is, so normalizing is idempotent (a
    // channel rebuilt from another's keys has the very same keys).
    if (length - 1.0).abs() <= 4.0 * f64::EPSILON {
        return Ok(q);
    }
    Ok(q / length)
}

/// The rotation vector of `q` (axis times angle, the angle in `[0, pi]`).
pub(super) fn rotation_vector(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-300 {
        return DVec3::ZERO;
    }
    v * (2.0 * libm::atan2(s, q.w) / s)
}

/// The rotation of rotation vector `r`.
pub(super) fn from_rotation_vector(r: DVec3) -> DQuat {
    let angle = r.length();
    if angle < 1e-300 {
        return DQuat::IDENTITY;
    }
    DQuat::from_axis_angle(r / angle, angle)
}

impl RotationChannel {
    /// A channel of rotations at `times` (in order; two at one time make a jump), each
    /// normalized; `Linear` in between, `constant` outside.
    pub fn new(times: Vec<f64>, values: Vec<DQuat>) -> Result<RotationChannel, RotationError> {
        RotationChannel::with_interpolation(times, values, RotationInterpolation::Linear)
    }

    /// A channel with the given interpolation (`CubicSpline` takes zero tangents; see
    /// [`with_tangents`](Self::with_tangents)).
    pub fn with_interpolation(
        times: Vec<f64>,
        values: Vec<DQuat>,
        interpolation: RotationInterpolation,
    ) -> Result<RotationChannel, RotationError> {
        if times.len() != values.len() {
            return Err(RotationError::LengthMismatch {
                times: times.len(),
                values: values.len(),
                what: "rotations",
            });
        }
        for (index, &time) in times.iter().enumerate() {
            if !time.is_finite() || (index > 0 && time < times[index - 1]) {
                return Err(RotationError::BadTime { index, time });
            }
            if index >= 2 && times[index - 2] == time {
                return Err(RotationError::ThreeKeysAtTime { index: index - 2, time });
            }
        }
        let values = values
            .into_iter()
            .enumerate()
            .map(|(i, q)| check_rotation(i, q))
            .collect::<Result<Vec<_>, _>>()?;
        let tangents = vec![
            (
                DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0),
                DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)
            );
            times.len()
        ];
        let velocities = vec![(DVec3::ZERO, DVec3::ZERO); times.len()];
        Ok(RotationChannel {
            times,
            values,
            tangents,
            velocities,
            interpolation,
            before: Extrapolation::Constant,
            after: Extrapolation::Constant,
        })
    }

    /// glTF CUBICSPLINE tangents, per key `(in, out)`, per second (not normalized: they
    /// are derivatives of the components).
    pub fn with_tangents(mut self, tangents: Vec<(DQuat, DQuat)>) -> Result<RotationChannel, RotationError> {
        if tangents.len() != self.times.len() {
            return Err(RotationError::LengthMismatch {
                times: self.times.len(),
                values: tangents.len(),
                what: "tangent pairs",
            });
        }
        for (index, &(inward, outward)) in tangents.iter().enumerate() {
            for (side, q) in [("in", inward), ("out", outward)] {
                check_tangent(index, side, &q.to_array(), || {
                    format!("x {} y {} z {} w {}", q.x, q.y, q.z, q.w)
                })?;
            }
        }
        self.tangents = tangents;
        self.interpolation = RotationInterpolation::CubicSpline;
        Ok(self)
    }

    /// The same channel with the given extrapolation modes.
    pub fn with_extrapolation(mut self, before: Extrapolation, after: Extrapolation) -> RotationChannel {
        self.before = before;
        self.after = after;
        self
    }

    /// The key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The first and last key times, or `None` without keys (as a scalar channel's).
    pub fn key_range(&self) -> Option<(f64, f64)> {
        Some((*self.times.first()?, *self.times.last()?))
    }

    /// The key rotations (normalized).
    pub fn values(&self) -> &[DQuat] {
        &self.values
    }

    /// Per key, the `(in, out)` component tangents (per second) a `CubicSpline` channel
    /// uses (zero for the other interpolations).
    pub fn tangents(&self) -> &[(DQuat, DQuat)] {
        &self.tangents
    }

    /// Per key, the `(in, out)` angular velocities (local frame, rad/s) a `Spline`
    /// channel passes through (zero for the other interpolations).
    pub fn velocities(&self) -> &[(DVec3, DVec3)] {
        &self.velocities
    }

    /// Number of keys.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// True without keys.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// How it moves between keys.
    pub fn interpolation(&self) -> RotationInterpolation {
        self.interpolation
    }

    /// `(before, after)`.
    pub fn extrapolation(&self) -> (Extrapolation, Extrapolation) {
        (self.before, self.after)
    }

    /// Times in `[a, b]` where the track may bend or jump, over every copy its
    /// extrapolation makes (as [`crate::AnyChannel::breakpoints`]); `None` past `limit`.
    pub fn breakpoints(&self, a: f64, b: f64, limit: usize) -> Option<Vec<f64>> {
        crate::clip::any::breakpoints_of(
            self.times.len(),
            |i| self.times[i],
            (self.before, self.after),
            a,
            b,
            limit,
        )
    }

    /// Unit ends: the time mapping's `cycle_offset` value offset is then the copy number.
    fn unit_ends(&self) -> Option<Ends> {
        let (&t0, &t1) = (self.times.first()?, self.times.last()?);
        Some(Ends::new(t0, t1, 0.0, 1.0, 0.0, 0.0))
    }

    /// The rotation at `t` (the later key of a jump).
    pub fn evaluate(&self, t: f64) -> DQuat {
        self.sample(t, Query::Value).0
    }

    /// The limit from the left at `t` (the earlier key of a jump).
    pub fn evaluate_left(&self, t: f64) -> DQuat {
        self.sample(t, Query::ValueLeft).0
    }

    /// The angular velocity at `t` in rad/s, in the rotating (local) frame: `q(t + h)` is
    /// about `q(t) * exp(h w)`. The world-frame velocity is `q(t) w q(t)^-1`.
    pub fn angular_velocity(&self, t: f64) -> DVec3 {
        self.sample(t, Query::Derivative).1
    }

    /// The rotation and the local angular velocity (rad/s) at `t`, from the side `query`
    /// names (`Value` and `Derivative` from the right, the `Left` ones from the left). The
    /// rotation is the contract's for a value query and the velocity for a derivative
    /// query; at the ends of the key range the other half of the pair can differ (the
    /// rotation at the last key, from the right, is the key; the velocity there is the
    /// extrapolation's), so ask each with its own query there.
    pub fn sample(&self, t: f64, query: Query) -> (DQuat, DVec3) {
        let nan = DQuat::from_xyzw(f64::NAN, f64::NAN, f64::NAN, f64::NAN);
        let ends = self.unit_ends();
        match locate(ends.as_ref(), self.before, self.after, t, query) {
            Located::Fixed(v) if v.is_nan() => (nan, DVec3::splat(f64::NAN)),
            Located::Fixed(_) => (DQuat::IDENTITY, DVec3::ZERO),
            Located::Line { end_time, .. } => {
                // Outside the range: before it or after it, held or (linear) turning on
                // at the end span's angular velocity.
                // The side `locate` chose: not the after side is the before side.
                let before = ends.is_some_and(|e| if query.from_below() { t <= e.t1 } else { t < e.t1 });
                // The end value is the key there (the later one of a jump, as for scalars);
                // the velocity is that of the span next to it.
                let (mode, value_side, velocity_side) = if before {
                    (self.before, Query::Value, Query::Derivative)
                } else {
                    (self.after, Query::Value, Query::DerivativeLeft)
                };
                let q = self.in_range(end_time, value_side).0;
                if mode == Extrapolation::Linear {
                    let w = self.in_range(end_time, velocity_side).1;
                    (q * from_rotation_vector(w * (t - end_time)), w)
                } else {
                    (q, DVec3::ZERO)
                }
            }
            Located::Range {
                local,
                query,
                offset,
                mirrored,
            } => {
                let (q, w) = self.in_range(local, query);
                let w = if mirrored { -w } else { w };
                if offset == 0.0 {
                    return (q, w);
                }
                (self.net_rotation_power(offset) * q, w)
            }
        }
    }

    /// `(q1 q0^-1)^k`: the range's net rotation, `k` times (any whole `k`).
    fn net_rotation_power(&self, k: f64) -> DQuat {
        let (Some(&first), Some(&last)) = (self.values.first(), self.values.last()) else {
            return DQuat::IDENTITY;
        };
        from_rotation_vector(rotation_vector(last * first.conjugate()) * k)
    }

    /// The span index for `local` in `[T0, T1]`: `i` with `t_i <= local < t_i+1` (from
    /// below: `t_i < local <= t_i+1`), or the last key.
    fn span(&self, local: f64, below: bool) -> usize {
        let n = self.times.len();
        let i = if below {
            self.times.partition_point(|&k| k < local)
        } else {
            self.times.partition_point(|&k| k <= local)
        };
        if below {
            i.clamp(1, n) - 1
        } else {
            i.max(1) - 1
        }
    }

    /// Value and local angular velocity inside the key range.
    fn in_range(&self, local: f64, query: Query) -> (DQuat, DVec3) {
        let n = self.times.len();
        let below = query.from_below();
        let i = self.span(local, below);
        if i + 1 >= n || self.times[i + 1] == self.times[i] {
            return (self.values[i.min(n - 1)], DVec3::ZERO);
        }
        let t0 = self.times[i];
        let d = self.times[i + 1] - t0;
        let u = (local - t0) / d;
        let q0 = self.values[i];
        // The shorter arc: the end key in the start key's hemisphere.
        let q1 = if q0.dot(self.values[i + 1]) < 0.0 {
            -self.values[i + 1]
        } else {
            self.values[i + 1]
        };
        match self.interpolation {
            RotationInterpolation::Step => (q0, DVec3::ZERO),
            RotationInterpolation::Linear => {
                let r = rotation_vector(q0.conjugate() * q1);
                (q0 * from_rotation_vector(r * u), r / d)
            }
            RotationInterpolation::Nlerp => {
                let p = q0 * (1.0 - u) + q1 * u;
                let dp = (q1 - q0) * (1.0 / d);
                unit_and_velocity(p, dp)
            }
            RotationInterpolation::Spline => {
                let (w1, w3) = (self.velocities[i].1, self.velocities[i + 1].0);
                super::spline::span(q0, q1, w1, w3, d, u)
            }
            RotationInterpolation::CubicSpline => {
                // glTF: the tangents are not flipped; the components are as stored.
                let (v0, v1) = (self.values[i], self.values[i + 1]);
                let (b0, a1) = (self.tangents[i].1, self.tangents[i + 1].0);
                let (u2, u3) = (u * u, u * u * u);
                let p = v0 * (2.0 * u3 - 3.0 * u2 + 1.0)
                    + b0 * ((u3 - 2.0 * u2 + u) * d)
                    + v1 * (-2.0 * u3 + 3.0 * u2)
                    + a1 * ((u3 - u2) * d);
                let dp = v0 * ((6.0 * u2 - 6.0 * u) / d)
                    + b0 * (3.0 * u2 - 4.0 * u + 1.0)
                    + v1 * ((-6.0 * u2 + 6.0 * u) / d)
                    + a1 * (3.0 * u2 - 2.0 * u);
                unit_and_velocity(p, dp)
            }
        }
    }
}

/// `p / |p|` and the local angular velocity `2 conj(q) dq/dt` of that unit quaternion.
fn unit_and_velocity(p: DQuat, dp: DQuat) -> (DQuat, DVec3) {
    let n = p.length();
    let q = p / n;
    // d(p / |p|) = (dp - q (q . dp)) / |p|
    let dq = (dp - q * q.dot(dp)) * (1.0 / n);
    let w = q.conjugate() * dq;
    (q, DVec3::new(2.0 * w.x, 2.0 * w.y, 2.0 * w.z))
}

#[cfg(test)]
mod tests;
