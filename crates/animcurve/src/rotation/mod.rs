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
mod spline;

pub use channel::{AngularTangent, RotationChannel, RotationError, RotationInterpolation};
pub use euler::{euler_to_quat, quat_to_euler, Axis, EulerOrder, Frame, UnknownOrder};
pub use filter::{euler_filter, euler_filter_in, nearest_equivalent, nearest_equivalent_in};
pub use fit::{angle_between, fit_rotations, RotationFitReport};
