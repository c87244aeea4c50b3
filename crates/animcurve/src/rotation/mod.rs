//! Rotations: unit quaternions and Euler angles, both ways, for all six axis orders
//! (intrinsic and extrinsic), and the Euler filter that removes wraps and flips from a
//! sequence of triples.
//!
//! Quaternions are [`glam::DQuat`] (`x, y, z, w`; the project prints them `w x y z`).
//! A rotation written `ZXY` (intrinsic, upper case) turns about Z, then about the new X,
//! then about the newest Y: the matrix `Rz * Rx * Ry`, which is how BVH composes its listed
//! channels (`Zrotation Xrotation Yrotation`). The same rotation written extrinsic (lower
//! case, about the fixed axes) is `yxz`. The course's `T * Rz * Ry * Rx` is intrinsic `ZYX`.
//!
//! ```
//! use animcurve::rotation::{euler_to_quat, quat_to_euler, EulerOrder};
//! let order: EulerOrder = "ZXY".parse().unwrap();
//! let q = euler_to_quat([0.3, -0.2, 1.1], order);
//! let back = quat_to_euler(q, order);
//! for (a, b) in back.iter().zip([0.3, -0.2, 1.1]) {
//!     assert!((a - b).abs() < 1e-12);
//! }
//! ```

mod channel;
mod euler;
mod filter;
mod fit;
mod solved;
mod spline;

pub use channel::{AngularTangent, RotationChannel, RotationError, RotationInterpolation};
pub use euler::{euler_to_quat, quat_to_euler, Axis, EulerOrder, Frame, UnknownOrder};
pub use filter::{euler_filter, euler_filter_in, nearest_equivalent, nearest_equivalent_in};
pub use fit::{angle_between, fit_rotations, RotationFitReport};

/// `q`'s components in the order every front end gives a rotation: `w x y z`.
pub fn wxyz(q: glam::DQuat) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}

/// The rotation of rotation vector `v` (axis times angle, radians): `exp(v)`. Any `v` is a
/// rotation (lengths past pi turn the long way round), and the map is 1-Lipschitz in the
/// rotation angle: `angle_between(exp_map(v), exp_map(v + d)) <= |d|`.
pub fn exp_map(v: glam::DVec3) -> glam::DQuat {
    channel::from_rotation_vector(v)
}

/// The rotation vector of `q` with angle in `[0, pi]` (`q` and `-q` give the same).
pub fn log_map(q: glam::DQuat) -> glam::DVec3 {
    channel::rotation_vector(q)
}

/// The rotation vector of `q` nearest `previous` among its equivalents `v + 2 pi k v/|v|`
/// (the same rotation): rotation vectors of a motion that turns through 180 degrees from
/// the identity stay continuous.
pub fn log_map_near(q: glam::DQuat, previous: glam::DVec3) -> glam::DVec3 {
    let v = log_map(q);
    let angle = v.length();
    let axis = if angle > 1e-12 {
        v / angle
    } else if previous.length() > 1e-12 {
        previous.normalize()
    } else {
        return v;
    };
    // Along the axis, candidates are angle + 2 pi k and -(angle + 2 pi k) (the axis flipped).
    let along = previous.dot(axis);
    let tau = std::f64::consts::TAU;
    let k = ((along - angle) / tau).round();
    let a = angle + tau * k;
    let flipped = -(-angle + tau * ((along + angle) / tau).round());
    let best = if (a - along).abs() <= (flipped - along).abs() {
        a
    } else {
        flipped
    };
    axis * best
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DQuat, DVec3};

    #[test]
    fn rotation_vectors_stay_continuous_through_a_half_turn() {
        // A turn about z from 0 to 400 degrees in 10-degree steps: the plain log wraps at
        // 180, the near one goes on (190 degrees is 190 about +z, not 170 about -z).
        let mut previous = DVec3::ZERO;
        for step in 0..=40 {
            let angle = (step as f64 * 10.0).to_radians();
            let q = DQuat::from_rotation_z(angle);
            let v = log_map_near(q, previous);
            assert!((v - DVec3::Z * angle).length() < 1e-9, "{step}: {v}");
            assert!(angle_between(exp_map(v), q) < 1e-12);
            previous = v;
        }
        assert!((log_map(DQuat::from_rotation_z(3.5)) - DVec3::Z * (3.5 - std::f64::consts::TAU)).length() < 1e-12);
    }

    #[test]
    fn the_exp_map_moves_a_rotation_by_at_most_the_change_of_its_vector() {
        let mut units = crate::test_units::units(1);
        let mut unit = || units() * 2.0 - 1.0;
        for _ in 0..2000 {
            let v = DVec3::new(unit(), unit(), unit()) * 6.0;
            let d = DVec3::new(unit(), unit(), unit()) * 0.01;
            assert!(angle_between(exp_map(v), exp_map(v + d)) <= d.length() * (1.0 + 1e-9));
        }
    }
}
