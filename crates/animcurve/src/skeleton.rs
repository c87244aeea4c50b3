//! A rig that a pose drives: the course's ball-joint skeleton and forward kinematics.
//!
//! Joints are kept in file order (depth first, a parent before its children). The
//! course's channel mapping: channels 0-2 translate the root (added to its offset),
//! then each joint in file order takes three channels, its x, y and z rotation in
//! radians. A joint's local matrix is `T(offset) * Rz * Ry * Rx`, each rotation
//! clamped to the joint's limits; its world matrix is its parent's times its local.
//!
//! ```
//! use animcurve::skeleton::{Joint, Skeleton};
//! let arm = Skeleton::new(vec![
//!     Joint::new("shoulder", None),
//!     Joint { offset: [1.0, 0.0, 0.0], ..Joint::new("elbow", Some(0)) },
//! ]).unwrap();
//! // Root at (0, 0, 0); the shoulder turns a quarter turn about z.
//! let dofs = [0.0, 0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0];
//! let p = arm.joint_positions(&dofs).unwrap();
//! assert!((p[1][0]).abs() < 1e-15 && (p[1][1] - 1.0).abs() < 1e-15);
//! ```

use glam::DAffine3;

use crate::rig::{Association, PositionChannels, Rig, RigJoint};

/// One ball joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint's name (a label: the course's files repeat some; joints are known by index).
    pub name: String,
    /// The parent's index, `None` for the root.
    pub parent: Option<usize>,
    /// Position relative to the parent, in the parent's frame.
    pub offset: [f64; 3],
    /// The bone box's minimum corner (for drawing).
    pub boxmin: [f64; 3],
    /// The bone box's maximum corner.
    pub boxmax: [f64; 3],
    /// `(min, max)` for the x, y and z rotation, radians.
    pub limits: [(f64, f64); 3],
    /// The rest rotation (x, y, z), used when no channels drive the joint.
    pub pose: [f64; 3],
}

impl Joint {
    /// A joint with the course's defaults: zero offset and pose, a 0.2 box, no limits.
    pub fn new(name: &str, parent: Option<usize>) -> Joint {
        Joint {
            name: name.to_string(),
            parent,
            offset: [0.0; 3],
            boxmin: [-0.1; 3],
            boxmax: [0.1; 3],
            limits: [(-100000.0, 100000.0); 3],
            pose: [0.0; 3],
        }
    }
}

/// Why a skeleton or a pose was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SkeletonError {
    /// A parent index that does not come before its child.
    #[error("joint {index} ('{name}') names parent {parent}, which does not come before it")]
    BadParent {
        /// The joint.
        index: usize,
        /// Its name.
        name: String,
        /// The parent it named.
        parent: usize,
    },
    /// More than one joint without a parent.
    #[error("joint {index} ('{name}') is a second root; a skeleton has one")]
    SecondRoot {
        /// The joint.
        index: usize,
        /// Its name.
        name: String,
    },
    /// No joints at all.
    #[error("a skeleton needs at least one joint")]
    Empty,
    /// Too few channel values for the skeleton.
    #[error("the skeleton has {joints} joints, so a pose needs 3 + 3 x {joints} = {needed} channels; found {found}")]
    TooFewDofs {
        /// Joint count.
        joints: usize,
        /// Channels needed.
        needed: usize,
        /// Channels given.
        found: usize,
    },
}

/// Joints in file order, the root first.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    joints: Vec<Joint>,
}

impl Skeleton {
    /// A skeleton; parents must precede children, and there is one root.
    pub fn new(joints: Vec<Joint>) -> Result<Skeleton, SkeletonError> {
        if joints.is_empty() {
            return Err(SkeletonError::Empty);
        }
        for (i, j) in joints.iter().enumerate() {
            match j.parent {
                Some(p) if p >= i => {
                    return Err(SkeletonError::BadParent {
                        index: i,
                        name: j.name.clone(),
                        parent: p,
                    })
                }
                None if i > 0 => {
                    return Err(SkeletonError::SecondRoot {
                        index: i,
                        name: j.name.clone(),
                    })
                }
                _ => {}
            }
        }
        Ok(Skeleton { joints })
    }

    /// The joints in file order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Number of channels a pose of this skeleton takes: `3 + 3 x joints`.
    pub fn dof_count(&self) -> usize {
        3 + 3 * self.joints.len()
    }

    /// The rest pose as channel values (zero root translation, each joint's `pose`).
    pub fn rest_dofs(&self) -> Vec<f64> {
        let mut d = vec![0.0; 3];
        for j in &self.joints {
            d.extend(j.pose);
        }
        d
    }

    /// World matrices for channel values `dofs` (at least [`dof_count`](Self::dof_count)).
    pub fn world_matrices(&self, dofs: &[f64]) -> Result<Vec<DAffine3>, SkeletonError> {
        if dofs.len() < self.dof_count() {
            return Err(SkeletonError::TooFewDofs {
                joints: self.joints.len(),
                needed: self.dof_count(),
                found: dofs.len(),
            });
        }
        Ok(self.rig().world_matrices(dofs))
    }

    /// This skeleton as a [`Rig`]: channels 0-2 translate the root, then each joint in
    /// file order turns by `Rz * Ry * Rx` of its three channels (x, y, z), clamped to its
    /// limits, in radians, multiplied as the course's code did ([`Association::Chained`]).
    pub fn rig(&self) -> Rig {
        use crate::rig::{Binding, Motion};
        use crate::rotation::Axis;
        let joints = self
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let mut channels = Vec::with_capacity(6);
                if j.parent.is_none() {
                    for (dof, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
                        channels.push(Binding {
                            motion: Motion::Translate(axis),
                            dof,
                        });
                    }
                }
                for (axis, k) in [(Axis::Z, 2), (Axis::Y, 1), (Axis::X, 0)] {
                    channels.push(Binding {
                        motion: Motion::Rotate(axis),
                        dof: 3 + 3 * i + k,
                    });
                }
                RigJoint {
                    name: j.name.clone(),
                    parent: j.parent,
                    offset: j.offset,
                    channels,
                    limits: Some(j.limits),
                    end: None,
                    ..RigJoint::default()
                }
            })
            .collect();
        Rig {
            joints,
            degrees: false,
            positions: PositionChannels::AddToOffset,
            association: Association::Chained,
        }
    }

    /// Each joint's world position for channel values `dofs`.
    pub fn joint_positions(&self, dofs: &[f64]) -> Result<Vec<[f64; 3]>, SkeletonError> {
        Ok(self
            .world_matrices(dofs)?
            .iter()
            .map(|m| m.translation.to_array())
            .collect())
    }
}
