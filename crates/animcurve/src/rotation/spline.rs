//! The C1 rotation spline for keys authored by rule: per-key angular velocities from
//! [`AngularTangent`] rules, and the span curve, the cumulative cubic Bezier of Kim, Kim and
//! Shin (SIGGRAPH 1995): `q_i exp(b1 w1) exp(b2 w2) exp(b3 w3)`.

use glam::{DQuat, DVec3};

use super::channel::{
    check_tangent, from_rotation_vector, rotation_vector, AngularTangent, RotationChannel, RotationError,
    RotationInterpolation,
};

impl RotationChannel {
    /// The C1 spline with each key's `(in, out)` angular tangent rule.
    pub fn with_angular_tangents(
        mut self,
        rules: Vec<(AngularTangent, AngularTangent)>,
    ) -> Result<RotationChannel, RotationError> {
        let n = self.times.len();
        if rules.len() != n {
            return Err(RotationError::LengthMismatch {
                times: n,
                values: rules.len(),
                what: "tangent rule pairs",
            });
        }
        for (index, pair) in rules.iter().enumerate() {
            for (side, rule) in [("in", pair.0), ("out", pair.1)] {
                if let AngularTangent::Fixed(v) = rule {
                    check_tangent(index, side, &v.to_array(), || format!("angular velocity {v}"))?;
                }
            }
        }
        // The slerp velocity of span i (local, constant along it), 0 for a jump.
        let span = |i: usize| {
            let d = self.times[i + 1] - self.times[i];
            if d > 0.0 {
                rotation_vector(self.values[i].conjugate() * self.values[i + 1]) / d
            } else {
                DVec3::ZERO
            }
        };
        let spans: Vec<DVec3> = (0..n.saturating_sub(1)).map(span).collect();
        let duration = |i: usize| self.times[i + 1] - self.times[i];
        self.velocities = (0..n)
            .map(|i| {
                let before = i.checked_sub(1).map(|p| spans[p]);
                let after = spans.get(i).copied();
                let smooth = match (before, after) {
                    (Some(b), Some(a)) => {
                        let (db, da) = (duration(i - 1), duration(i));
                        if db + da > 0.0 {
                            (b * db + a * da) / (db + da)
                        } else {
                            DVec3::ZERO
                        }
                    }
                    (Some(v), None) | (None, Some(v)) => v,
                    (None, None) => DVec3::ZERO,
                };
                let side = |rule: AngularTangent, own: Option<DVec3>| match rule {
                    AngularTangent::Flat => DVec3::ZERO,
                    AngularTangent::Linear => own.or(before).or(after).unwrap_or(DVec3::ZERO),
                    AngularTangent::Smooth => smooth,
                    AngularTangent::Fixed(w) => w,
                };
                (side(rules[i].0, before), side(rules[i].1, after))
            })
            .collect();
        self.interpolation = RotationInterpolation::Spline;
        Ok(self)
    }
}

/// The rotation and local angular velocity at `u` of the span from `q0` to `q1` (the same
/// hemisphere) of length `d`, leaving `q0` at angular velocity `out` and reaching `q1` at `into`.
pub(super) fn span(q0: DQuat, q1: DQuat, out: DVec3, into: DVec3, d: f64, u: f64) -> (DQuat, DVec3) {
    let w1 = out * (d / 3.0);
    let w3 = into * (d / 3.0);
    let w2 = rotation_vector(from_rotation_vector(-w1) * q0.conjugate() * q1 * from_rotation_vector(-w3));
    let v = 1.0 - u;
    let (b1, b2, b3) = (1.0 - v * v * v, 3.0 * u * u - 2.0 * u * u * u, u * u * u);
    let (db1, db2, db3) = (3.0 * v * v / d, (6.0 * u - 6.0 * u * u) / d, 3.0 * u * u / d);
    let (a, b, c) = (
        from_rotation_vector(w1 * b1),
        from_rotation_vector(w2 * b2),
        from_rotation_vector(w3 * b3),
    );
    // Local velocity of a product of turns about fixed axes: each factor's rate seen
    // through the factors after it.
    let w = (b * c).conjugate() * (w1 * db1) + c.conjugate() * (w2 * db2) + w3 * db3;
    (q0 * a * b * c, w)
}
