//! One rig for every format: joints with parents, a rest offset, the channels that move
//! them (translations and rotations about an axis, each bound to a value of a pose by
//! index), rotation limits where the format has them, end points to draw to. The course's
//! `.skel` ([`Skeleton::rig`](crate::skeleton::Skeleton::rig)) and BVH (`animcurve_io::bvh::Bvh::rig`) both become one,
//! and one forward kinematics gives world matrices and joint positions for all of them.
//!
//! A joint's local transform is `T(offset + its translations) * R1 * R2 * ...` with its
//! rotations in the order it lists them (the course's `T * Rz * Ry * Rx`; BVH's listed order).
//!
//! **The same bits as before.** The course's code multiplied `T * Rz * Ry * Rx` left to right;
//! the BVH code multiplied the rotations first and then `T * (R1 R2 R3)`. In floating point
//! the two associations can differ in the sign of a zero, so a rig keeps the association of
//! the format it came from ([`Association`]), and every joint position is bit-identical to
//! what each format's own code gave.

use glam::{DAffine3, DQuat, DVec3};

use crate::rotation::Axis;

mod convert;

pub use convert::{
    is_rotation_vector_clip, is_rotation_vector_component, rotation_tracks_as_vectors, RigError,
    ROTATION_VECTOR_SUFFIXES,
};

/// Counts of channels and rotation tracks in words (`"3 channels and 1 rotation track"`),
/// as the messages comparing a clip's layout with a rig's give them.
pub fn channels_and_tracks(channels: usize, tracks: usize) -> String {
    use crate::format::counted;
    format!(
        "{} and {}",
        counted(channels, "channel"),
        counted(tracks, "rotation track")
    )
}

/// What a channel of a joint does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// Translate along the axis (added to the offset, or replacing it: [`PositionChannels`]).
    Translate(Axis),
    /// Rotate about the axis.
    Rotate(Axis),
    /// Rotate by a rotation track: the binding's index is into the pose's rotations.
    Orient,
    /// Scale along the axis (replacing the rest scale's component): local transforms are
    /// `T * R * S`.
    Scale(Axis),
    /// One component of the joint's rotation vector (axis times angle, in the rig's angle
    /// unit): a joint with the three turns by `exp(v)`, where its first one is bound.
    RotationVector(Axis),
}

/// One channel of a joint: what it does, and which value of a pose drives it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    /// Translation or rotation, and about which axis.
    pub motion: Motion,
    /// The index of its value in a pose: a scalar value, or for [`Motion::Orient`] a rotation.
    pub dof: usize,
}

/// How position channels place a joint that has an offset (BVH readers differ).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PositionChannels {
    /// The joint sits at OFFSET + the channels (Biovision, three.js; this project's default).
    #[default]
    AddToOffset,
    /// The joint sits at the channels, its OFFSET only its rest place (Blender's armatures).
    ReplaceOffset,
}

/// How a joint's local transform is multiplied out (see the module notes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Association {
    /// `((T * R1) * R2) * R3`: the course's skeleton.
    #[default]
    Chained,
    /// `T * ((R1 * R2) * R3)`: BVH.
    Grouped,
}

/// One joint of a rig.
#[derive(Clone, Debug, PartialEq)]
pub struct RigJoint {
    /// Its name (labels may repeat; joints are known by index).
    pub name: String,
    /// The parent's index (before this joint), `None` for a root.
    pub parent: Option<usize>,
    /// The rest position relative to the parent, in the parent's frame.
    pub offset: [f64; 3],
    /// Its channels, in the order they apply.
    pub channels: Vec<Binding>,
    /// `(min, max)` of the rotation about x, y and z, when the format limits them.
    pub limits: Option<[(f64, f64); 3]>,
    /// A point beyond the joint to draw a bone to (a BVH `End Site`), in its frame.
    pub end: Option<[f64; 3]>,
    /// The rotation when no channel rotates the joint (glTF's node rotation; identity for
    /// the course and BVH).
    pub rest_rotation: DQuat,
    /// The scale, per axis, when no channel scales it (glTF's; ones elsewhere).
    pub rest_scale: [f64; 3],
}

impl Default for RigJoint {
    fn default() -> RigJoint {
        RigJoint {
            name: String::new(),
            parent: None,
            offset: [0.0; 3],
            channels: Vec::new(),
            limits: None,
            end: None,
            rest_rotation: DQuat::IDENTITY,
            rest_scale: [1.0; 3],
        }
    }
}

/// Joints in order (parents first), and how their channel values read.
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    /// The joints.
    pub joints: Vec<RigJoint>,
    /// Rotation values in degrees (BVH) rather than radians (the course).
    pub degrees: bool,
    /// How position channels combine with the offset.
    pub positions: PositionChannels,
    /// How a local transform is multiplied out.
    pub association: Association,
}

fn rotation(axis: Axis, angle: f64) -> DAffine3 {
    match axis {
        Axis::X => DAffine3::from_rotation_x(angle),
        Axis::Y => DAffine3::from_rotation_y(angle),
        Axis::Z => DAffine3::from_rotation_z(angle),
    }
}

impl Rig {
    /// Scalar values a pose needs: one past the highest bound scalar index.
    ///
    /// (Rotation vectors are scalar values too: three per joint that has them.)
    pub fn dof_count(&self) -> usize {
        self.count_where(|m| m != Motion::Orient)
    }

    /// Why `clip` cannot drive this rig (too few channels or rotation tracks), if it
    /// cannot: the one wording every front end refuses with.
    pub fn clip_mismatch(&self, clip: &crate::clip::Clip) -> Option<String> {
        self.layout_mismatch(clip.len(), clip.rotation_count())
    }

    /// [`clip_mismatch`](Self::clip_mismatch) for a clip (or a pose in its layout) of
    /// `channels` channels and `tracks` rotation tracks.
    pub fn layout_mismatch(&self, channels: usize, tracks: usize) -> Option<String> {
        (channels < self.dof_count() || tracks < self.rotation_count()).then(|| {
            format!(
                "the rig takes {}; the clip has {}",
                channels_and_tracks(self.dof_count(), self.rotation_count()),
                channels_and_tracks(channels, tracks)
            )
        })
    }

    /// Rotations a pose needs: one past the highest bound rotation index.
    pub fn rotation_count(&self) -> usize {
        self.count_where(|m| m == Motion::Orient)
    }

    /// The angle (radians) a joint's Euler channel about `axis` turns by for pose value
    /// `v`: clamped to the joint's limits, in the rig's unit.
    pub(crate) fn euler_angle(&self, joint: &RigJoint, axis: Axis, v: f64) -> f64 {
        let v = match &joint.limits {
            Some(limits) => {
                let (lo, hi) = limits[axis as usize];
                v.clamp(lo, hi.max(lo))
            }
            None => v,
        };
        if self.degrees {
            v.to_radians()
        } else {
            v
        }
    }

    fn count_where(&self, wanted: impl Fn(Motion) -> bool) -> usize {
        self.joints
            .iter()
            .flat_map(|j| j.channels.iter().filter(|b| wanted(b.motion)).map(|b| b.dof + 1))
            .max()
            .unwrap_or(0)
    }

    /// World matrices of every joint for pose values `dofs` (a value past the end reads
    /// as 0; a rig with rotation tracks reads them as identity: use
    /// [`world_matrices_with`](Self::world_matrices_with)).
    pub fn world_matrices(&self, dofs: &[f64]) -> Vec<DAffine3> {
        self.world_matrices_with(dofs, &[])
    }

    /// World matrices for scalar values `dofs` and rotations `rotations` (a pose's two
    /// parts); a value or rotation past the end reads as 0 or identity.
    pub fn world_matrices_with(&self, dofs: &[f64], rotations: &[DQuat]) -> Vec<DAffine3> {
        let value = |d: usize| dofs.get(d).copied().unwrap_or(0.0);
        let mut world: Vec<DAffine3> = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            let translation = self.local_translation(j, dofs);
            // A rotation vector's three components make one turn, where the first is bound.
            let vector = self.rotation_vector(j, dofs);
            let first_vector = j
                .channels
                .iter()
                .position(|b| matches!(b.motion, Motion::RotationVector(_)));
            let turns = j.channels.iter().enumerate().filter_map(|(k, b)| match b.motion {
                Motion::Rotate(axis) => Some(rotation(axis, self.euler_angle(j, axis, value(b.dof)))),
                Motion::Orient => Some(DAffine3::from_quat(
                    rotations.get(b.dof).copied().unwrap_or(DQuat::IDENTITY),
                )),
                Motion::RotationVector(_) if Some(k) == first_vector => {
                    Some(DAffine3::from_quat(crate::rotation::exp_map(vector)))
                }
                Motion::RotationVector(_) | Motion::Translate(_) | Motion::Scale(_) => None,
            });
            let rotated = Self::is_rotated(j);
            // A rest rotation or scale multiplies only where a format has one (glTF), so the
            // course's and BVH's matrices keep their bits.
            let rest = (!rotated && j.rest_rotation != DQuat::IDENTITY).then(|| DAffine3::from_quat(j.rest_rotation));
            let turns = rest.into_iter().chain(turns);
            let mut local = match self.association {
                Association::Chained => turns.fold(DAffine3::from_translation(translation), |m, r| m * r),
                Association::Grouped => {
                    let mut r = DAffine3::IDENTITY;
                    for turn in turns {
                        r *= turn;
                    }
                    DAffine3::from_translation(translation) * r
                }
            };
            let scale = self.local_scale(j, dofs);
            if scale != DVec3::ONE {
                local *= DAffine3::from_scale(scale);
            }
            world.push(match j.parent {
                Some(p) => world[p] * local,
                None => local,
            });
        }
        world
    }

    /// A joint's translation in its parent's frame (glTF's node translation) for pose
    /// values `dofs`: its offset plus its translation channels, or (with
    /// [`PositionChannels::ReplaceOffset`]) the channels alone.
    pub fn local_translation(&self, joint: &RigJoint, dofs: &[f64]) -> DVec3 {
        let translates = joint.channels.iter().any(|b| matches!(b.motion, Motion::Translate(_)));
        let mut translation = match self.positions {
            PositionChannels::ReplaceOffset if translates => DVec3::ZERO,
            _ => DVec3::from_array(joint.offset),
        };
        for b in &joint.channels {
            if let Motion::Translate(axis) = b.motion {
                translation[axis as usize] += dofs.get(b.dof).copied().unwrap_or(0.0);
            }
        }
        translation
    }

    /// A joint's scale (glTF's node scale): the rest scale with its scale channels' values.
    pub fn local_scale(&self, joint: &RigJoint, dofs: &[f64]) -> DVec3 {
        let mut scale = DVec3::from_array(joint.rest_scale);
        for b in &joint.channels {
            if let Motion::Scale(axis) = b.motion {
                scale[axis as usize] = dofs.get(b.dof).copied().unwrap_or(0.0);
            }
        }
        scale
    }

    /// A joint's rotation vector (radians) from its rotation-vector channels' values.
    fn rotation_vector(&self, joint: &RigJoint, dofs: &[f64]) -> DVec3 {
        let mut vector = DVec3::ZERO;
        for b in &joint.channels {
            if let Motion::RotationVector(axis) = b.motion {
                let v = dofs.get(b.dof).copied().unwrap_or(0.0);
                vector[axis as usize] = if self.degrees { v.to_radians() } else { v };
            }
        }
        vector
    }

    /// True when channels turn the joint (else its rest rotation holds).
    pub fn is_rotated(joint: &RigJoint) -> bool {
        joint
            .channels
            .iter()
            .any(|b| matches!(b.motion, Motion::Rotate(_) | Motion::Orient | Motion::RotationVector(_)))
    }

    /// A joint's rotation (glTF's node rotation) for a pose's values and rotations: the
    /// product of its turns in the order it lists them (Euler channels with limits and
    /// unit applied, rotation tracks, its rotation vector), or its rest rotation when
    /// nothing turns it. The same rotation as the forward kinematics' matrices, as a
    /// quaternion.
    pub fn local_rotation(&self, joint: &RigJoint, dofs: &[f64], rotations: &[DQuat]) -> DQuat {
        if !Self::is_rotated(joint) {
            return joint.rest_rotation;
        }
        let value = |d: usize| dofs.get(d).copied().unwrap_or(0.0);
        let vector = self.rotation_vector(joint, dofs);
        let mut vector_applied = false;
        let mut q = DQuat::IDENTITY;
        for b in &joint.channels {
            match b.motion {
                Motion::Rotate(axis) => {
                    let angle = self.euler_angle(joint, axis, value(b.dof));
                    q *= match axis {
                        Axis::X => DQuat::from_rotation_x(angle),
                        Axis::Y => DQuat::from_rotation_y(angle),
                        Axis::Z => DQuat::from_rotation_z(angle),
                    };
                }
                Motion::Orient => q *= rotations.get(b.dof).copied().unwrap_or(DQuat::IDENTITY),
                Motion::RotationVector(_) if !vector_applied => {
                    vector_applied = true;
                    q *= crate::rotation::exp_map(vector);
                }
                Motion::RotationVector(_) | Motion::Translate(_) | Motion::Scale(_) => {}
            }
        }
        q
    }

    /// Each joint's world position for pose values `dofs`.
    pub fn joint_positions(&self, dofs: &[f64]) -> Vec<[f64; 3]> {
        self.joint_positions_with(dofs, &[])
    }

    /// Each joint's world position for scalar values and rotations.
    pub fn joint_positions_with(&self, dofs: &[f64], rotations: &[DQuat]) -> Vec<[f64; 3]> {
        self.world_matrices_with(dofs, rotations)
            .iter()
            .map(|m| m.translation.to_array())
            .collect()
    }

    /// What a stick figure draws: every joint's position, then every end point's, with each
    /// point's parent (`None` for a root; an end point's parent is its joint).
    pub fn stick_figure(&self, dofs: &[f64]) -> (Vec<[f64; 3]>, Vec<Option<usize>>) {
        self.stick_figure_with(dofs, &[])
    }

    /// [`stick_figure`](Self::stick_figure) for scalar values and rotations.
    pub fn stick_figure_with(&self, dofs: &[f64], rotations: &[DQuat]) -> (Vec<[f64; 3]>, Vec<Option<usize>>) {
        let world = self.world_matrices_with(dofs, rotations);
        let mut points: Vec<[f64; 3]> = world.iter().map(|m| m.translation.to_array()).collect();
        for (j, m) in self.joints.iter().zip(&world) {
            if let Some(e) = j.end {
                points.push(m.transform_point3(DVec3::from_array(e)).to_array());
            }
        }
        (points, self.stick_parents())
    }

    /// The parent of each point [`stick_figure`](Self::stick_figure) gives: the joints'
    /// parents, then each end point's joint.
    pub fn stick_parents(&self) -> Vec<Option<usize>> {
        let mut parents: Vec<Option<usize>> = self.joints.iter().map(|j| j.parent).collect();
        parents.extend(
            self.joints
                .iter()
                .enumerate()
                .filter(|(_, j)| j.end.is_some())
                .map(|(i, _)| Some(i)),
        );
        parents
    }
}
