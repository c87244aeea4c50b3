//! Euler angles to quaternions and back.
//!
//! The way back follows Bernardes and Viollet, "Quaternion to Euler angles conversion: A
//! direct, general and computationally efficient method" (PLOS ONE 17(11), 2022), the method
//! SciPy's `Rotation.as_euler` uses: the middle angle from the quaternion's components
//! directly (no matrix), the outer two from two `atan2`s of their half sum and difference.
//!
//! **Gimbal lock.** When the middle angle is within 1e-7 rad of its limit (`+-pi/2` for
//! these orders), only the sum or the difference of the outer angles is determined. Then
//! the *last* angle applied is set to 0 (the third of an intrinsic order, which is the first
//! of the same rotation read extrinsically) and the first carries the whole turn: SciPy's
//! choice, so both give the same triples.

use std::fmt;
use std::str::FromStr;

use glam::DQuat;

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    fn index(self) -> usize {
        self as usize
    }

    fn letter(self) -> char {
        ['X', 'Y', 'Z'][self.index()]
    }
}

/// Whether each turn is about the axes as already turned (intrinsic, moving frame) or about
/// the fixed axes (extrinsic).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Frame {
    /// About the moving axes: `XYZ` is `Rx * Ry * Rz`.
    Intrinsic,
    /// About the fixed axes: `xyz` is `Rz * Ry * Rx`.
    Extrinsic,
}

/// An Euler angle order: three different axes in the order the angles are given, and the
/// frame they turn in. Written as the axes in upper case (intrinsic, `ZXY`) or lower case
/// (extrinsic, `zxy`), as SciPy writes them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EulerOrder {
    /// The axes, in the order of the angles.
    pub axes: [Axis; 3],
    /// The frame.
    pub frame: Frame,
}

/// Text that names no Euler order.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected an Euler order: three different axes, upper case for intrinsic (XYZ, XZY, YXZ, YZX, ZXY, ZYX) or lower case for extrinsic (xyz, ...), found '{0}'")]
pub struct UnknownOrder(pub String);

impl EulerOrder {
    /// The six orders of three different axes, intrinsic.
    pub const INTRINSIC: [EulerOrder; 6] = [
        EulerOrder::intrinsic([Axis::X, Axis::Y, Axis::Z]),
        EulerOrder::intrinsic([Axis::X, Axis::Z, Axis::Y]),
        EulerOrder::intrinsic([Axis::Y, Axis::X, Axis::Z]),
        EulerOrder::intrinsic([Axis::Y, Axis::Z, Axis::X]),
        EulerOrder::intrinsic([Axis::Z, Axis::X, Axis::Y]),
        EulerOrder::intrinsic([Axis::Z, Axis::Y, Axis::X]),
    ];

    /// An intrinsic order.
    pub const fn intrinsic(axes: [Axis; 3]) -> EulerOrder {
        EulerOrder {
            axes,
            frame: Frame::Intrinsic,
        }
    }

    /// The same axes about the fixed frame.
    pub const fn extrinsic(axes: [Axis; 3]) -> EulerOrder {
        EulerOrder {
            axes,
            frame: Frame::Extrinsic,
        }
    }

    /// The same rotation in the other frame: intrinsic `ZXY` is extrinsic `yxz` (the
    /// angles reversed too).
    pub fn flipped(self) -> EulerOrder {
        let [a, b, c] = self.axes;
        EulerOrder {
            axes: [c, b, a],
            frame: match self.frame {
                Frame::Intrinsic => Frame::Extrinsic,
                Frame::Extrinsic => Frame::Intrinsic,
            },
        }
    }
}

impl fmt::Display for EulerOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for a in self.axes {
            let c = a.letter();
            write!(
                f,
                "{}",
                if self.frame == Frame::Intrinsic {
                    c
                } else {
                    c.to_ascii_lowercase()
                }
            )?;
        }
        Ok(())
    }
}

impl FromStr for EulerOrder {
    type Err = UnknownOrder;
    fn from_str(text: &str) -> Result<EulerOrder, UnknownOrder> {
        let bad = || UnknownOrder(text.to_string());
        let chars: Vec<char> = text.chars().collect();
        if chars.len() != 3 {
            return Err(bad());
        }
        let frame = if chars.iter().all(|c| c.is_ascii_uppercase()) {
            Frame::Intrinsic
        } else if chars.iter().all(|c| c.is_ascii_lowercase()) {
            Frame::Extrinsic
        } else {
            return Err(bad());
        };
        let mut axes = [Axis::X; 3];
        for (slot, c) in axes.iter_mut().zip(&chars) {
            *slot = match c.to_ascii_uppercase() {
                'X' => Axis::X,
                'Y' => Axis::Y,
                'Z' => Axis::Z,
                _ => return Err(bad()),
            };
        }
        if axes[0] == axes[1] || axes[1] == axes[2] || axes[0] == axes[2] {
            return Err(bad());
        }
        Ok(EulerOrder { axes, frame })
    }
}

/// The rotation of `angle` radians about `axis`.
fn about(axis: Axis, angle: f64) -> DQuat {
    match axis {
        Axis::X => DQuat::from_rotation_x(angle),
        Axis::Y => DQuat::from_rotation_y(angle),
        Axis::Z => DQuat::from_rotation_z(angle),
    }
}

/// The rotation of Euler `angles` (radians, in the order's order).
pub fn euler_to_quat(angles: [f64; 3], order: EulerOrder) -> DQuat {
    let [a, b, c] = order.axes;
    let (qa, qb, qc) = (about(a, angles[0]), about(b, angles[1]), about(c, angles[2]));
    match order.frame {
        Frame::Intrinsic => qa * qb * qc,
        Frame::Extrinsic => qc * qb * qa,
    }
}

/// Euler angles (radians, each in `[-pi, pi]`, the middle one in `[-pi/2, pi/2]`) of the
/// rotation `q` (any length but zero; `q` and `-q` give the same angles). Gimbal lock is
/// resolved as the module notes say.
pub fn quat_to_euler(q: DQuat, order: EulerOrder) -> [f64; 3] {
    // The method is written for extrinsic orders: an intrinsic order is the extrinsic
    // order of its axes reversed, with the angles reversed.
    let extrinsic = order.frame == Frame::Extrinsic;
    let axes = if extrinsic {
        order.axes
    } else {
        let [a, b, c] = order.axes;
        [c, b, a]
    };
    let (i, j, k) = (axes[0].index(), axes[1].index(), axes[2].index());
    // +1 for an even permutation of (x, y, z), -1 for an odd one.
    let sign = if (i + 1) % 3 == j { 1.0 } else { -1.0 };
    let v = [q.x, q.y, q.z];
    // The rotation as one about axes i, j and i again (a proper Euler sequence), whose
    // angles come straight from these four numbers.
    let a = q.w - v[j];
    let b = v[i] + v[k] * sign;
    let c = v[j] + q.w;
    let d = v[k] * sign - v[i];
    let n2 = a * a + b * b + c * c + d * d;
    let mut middle = libm::acos((2.0 * (a * a + b * b) / n2 - 1.0).clamp(-1.0, 1.0));
    const EPS: f64 = 1e-7;
    let at_zero = middle.abs() < EPS;
    let at_pi = (middle - std::f64::consts::PI).abs() < EPS;
    let half_sum = libm::atan2(b, a);
    let half_diff = libm::atan2(-d, c);
    let (mut first, mut last) = if !(at_zero || at_pi) {
        (half_sum + half_diff, half_sum - half_diff)
    } else if extrinsic {
        // The last angle applied is the third: it is set to 0.
        (if at_zero { 2.0 * half_sum } else { 2.0 * half_diff }, 0.0)
    } else {
        // Read back to front below, so the first here is the intrinsic order's third.
        (0.0, if at_zero { 2.0 * half_sum } else { -2.0 * half_diff })
    };
    let wrap = |x: f64| {
        if x < -std::f64::consts::PI {
            x + std::f64::consts::TAU
        } else if x > std::f64::consts::PI {
            x - std::f64::consts::TAU
        } else {
            x
        }
    };
    first = wrap(first);
    last = wrap(last) * sign;
    middle -= std::f64::consts::FRAC_PI_2;
    if extrinsic {
        [first, middle, last]
    } else {
        [last, middle, first]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_read_and_print_as_scipy_writes_them() {
        for text in ["XYZ", "zxy", "YZX", "xzy"] {
            assert_eq!(text.parse::<EulerOrder>().unwrap().to_string(), text);
        }
        for bad in ["XYX", "Xyz", "XY", "XYZW", "abc", ""] {
            assert!(bad.parse::<EulerOrder>().is_err(), "{bad}");
        }
        let o: EulerOrder = "ZXY".parse().unwrap();
        assert_eq!(o.flipped().to_string(), "yxz");
    }

    #[test]
    fn a_quarter_turn_about_one_axis_reads_back_in_every_order() {
        // Worked by hand: 90 degrees about z is (w, z) = (cos 45, sin 45); in any order the
        // z angle is pi/2 and the others 0. Where z is the middle axis that is gimbal lock,
        // and the outer angles, which then only have a sum, are 0 and 0.
        let q = DQuat::from_xyzw(
            0.0,
            0.0,
            std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        );
        for order in EulerOrder::INTRINSIC {
            for order in [order, order.flipped()] {
                let e = quat_to_euler(q, order);
                let z = order.axes.iter().position(|&a| a == Axis::Z).unwrap();
                for (n, angle) in e.iter().enumerate() {
                    let want = if n == z { std::f64::consts::FRAC_PI_2 } else { 0.0 };
                    assert!((angle - want).abs() < 1e-12, "{order}: {e:?}");
                }
            }
        }
    }
}
