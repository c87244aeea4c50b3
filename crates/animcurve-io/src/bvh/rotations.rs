//! A BVH's joint rotations as rotation channels and back, and the Euler filter over them.
//!
//! A joint with three rotation channels turns by them in the order the file lists them,
//! each about the joint's moving axes: `Zrotation Xrotation Yrotation` is intrinsic `ZXY`
//! (`Rz * Rx * Ry`), the convention of Biovision's format and of Blender's and three.js's
//! importers. Its rotation track has one key per frame, slerped between frames.

use animcurve::rotation::{self, Axis, EulerOrder, RotationChannel};

use super::{Bvh, BvhChannel};
use crate::FormatError;

/// One joint's rotation over the frames.
#[derive(Clone, Debug, PartialEq)]
pub struct RotationTrack {
    /// The joint's index.
    pub joint: usize,
    /// `joint.rotation`.
    pub name: String,
    /// The order its channels list (intrinsic).
    pub order: EulerOrder,
    /// One key per frame.
    pub channel: RotationChannel,
}

impl Bvh {
    /// For each joint with three rotation channels about three different axes: its index,
    /// its intrinsic order and the data columns of its angles in the listed order.
    fn rotation_columns(&self) -> Vec<(usize, EulerOrder, [usize; 3])> {
        let mut out = Vec::new();
        let mut first = 0;
        for (j, joint) in self.joints.iter().enumerate() {
            let rot: Vec<usize> = (0..joint.channels.len())
                .filter(|&c| joint.channels[c].is_rotation())
                .collect();
            if rot.len() == 3 {
                let axis = |c: usize| match joint.channels[c] {
                    BvhChannel::Xrotation => Axis::X,
                    BvhChannel::Yrotation => Axis::Y,
                    _ => Axis::Z,
                };
                let axes = [axis(rot[0]), axis(rot[1]), axis(rot[2])];
                // Three rotation channels of one joint about three different axes: a real
                // order. A file that repeats an axis keeps its Euler channels as they are.
                if axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2] {
                    out.push((
                        j,
                        EulerOrder::intrinsic(axes),
                        [first + rot[0], first + rot[1], first + rot[2]],
                    ));
                }
            }
            first += joint.channels.len();
        }
        out
    }

    /// Run the Euler filter ([`animcurve::rotation::euler_filter`]) over every joint that
    /// has three rotation channels: each frame's triple becomes the equivalent one nearest
    /// the frame before (no 360-degree wraps, no 180-degree flips). Every frame keeps its
    /// rotation, so joint positions do not change. Returns how many values changed.
    pub fn euler_filter(&mut self) -> usize {
        let n = self.channel_count();
        let frames = self.frames();
        let mut changed = 0;
        for (_, _, cols) in self.rotation_columns() {
            let col = |f: usize, k: usize| f * n + cols[k];
            let mut triples: Vec<[f64; 3]> = (0..frames).map(|f| [0, 1, 2].map(|k| self.data[col(f, k)])).collect();
            // In degrees, as the file has them: whole turns and flips stay exact.
            rotation::euler_filter_in(&mut triples, 180.0);
            for (f, t) in triples.iter().enumerate() {
                for (k, &v) in t.iter().enumerate() {
                    if v != self.data[col(f, k)] {
                        self.data[col(f, k)] = v;
                        changed += 1;
                    }
                }
            }
        }
        changed
    }

    /// Every joint's rotation as a track: a key per frame (the listed angles as one
    /// rotation), slerped between frames.
    pub fn rotation_tracks(&self) -> Result<Vec<RotationTrack>, FormatError> {
        let n = self.channel_count();
        let times: Vec<f64> = (0..self.frames()).map(|f| f as f64 * self.frame_time).collect();
        self.rotation_columns()
            .into_iter()
            .map(|(joint, order, cols)| {
                let values = (0..self.frames())
                    .map(|f| rotation::euler_to_quat(cols.map(|c| self.data[f * n + c].to_radians()), order))
                    .collect();
                let channel = RotationChannel::new(times.clone(), values)
                    .map_err(|e| FormatError::Unsupported(format!("joint {}: {e}", self.joints[joint].name)))?;
                Ok(RotationTrack {
                    joint,
                    name: format!("{}.rotation", self.joints[joint].name),
                    order,
                    channel,
                })
            })
            .collect()
    }

    /// This file with each track's joint rotations written back as its Euler channels at
    /// the frame times (in the joint's listed order, degrees), Euler-filtered along the
    /// frames. Joints without a track keep their angles.
    pub fn with_rotation_tracks(&self, tracks: &[RotationTrack]) -> Bvh {
        let mut out = self.clone();
        let n = self.channel_count();
        let columns = self.rotation_columns();
        for track in tracks {
            let Some(&(_, order, cols)) = columns.iter().find(|(j, ..)| *j == track.joint) else {
                continue;
            };
            let mut triples: Vec<[f64; 3]> = (0..self.frames())
                .map(|f| {
                    let e = rotation::quat_to_euler(track.channel.evaluate(f as f64 * self.frame_time), order);
                    e.map(f64::to_degrees)
                })
                .collect();
            rotation::euler_filter_in(&mut triples, 180.0);
            for (f, t) in triples.iter().enumerate() {
                for k in 0..3 {
                    out.data[f * n + cols[k]] = t[k];
                }
            }
        }
        out
    }
}
