//! Turning a clip that drives a rig by Euler channels into the other forms of the same
//! motion: one rotation track per joint, or one rotation vector per joint (three scalar
//! channels the compressors take as they are), each beside the rig that plays it.

use glam::{DQuat, DVec3};

use super::{Binding, Motion, Rig};
use crate::rotation::Axis;

/// The names a joint's rotation-vector channels get: `joint.rotvec.x`, `.y`, `.z`.
pub const ROTATION_VECTOR_SUFFIXES: [&str; 3] = ["rotvec.x", "rotvec.y", "rotvec.z"];

/// Whether `name` is a rotation vector's component: `joint.` and one of
/// [`ROTATION_VECTOR_SUFFIXES`].
pub fn is_rotation_vector_component(name: &str) -> bool {
    ROTATION_VECTOR_SUFFIXES
        .iter()
        .any(|suffix| name.strip_suffix(suffix).is_some_and(|joint| joint.ends_with('.')))
}

/// Whether a clip's channels drive joints by rotation vectors (some are named by
/// [`ROTATION_VECTOR_SUFFIXES`]): then [`Rig::with_rotation_vectors`] plays it.
pub fn is_rotation_vector_clip(clip: &crate::clip::Clip) -> bool {
    clip.names().iter().any(|n| is_rotation_vector_component(n))
}

/// Why a clip could not be turned into rotation tracks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RigError {
    /// The clip drives fewer values than the rig binds.
    #[error("the rig binds {needed} channel values but the clip has {found}")]
    TooFewChannels {
        /// The rig's [`Rig::dof_count`].
        needed: usize,
        /// The clip's channel count.
        found: usize,
    },
    /// The clip (or the rig) already has rotation tracks.
    #[error("the {0} already has rotation tracks")]
    AlreadyTracks(&'static str),
    /// A track could not be built (times out of order, a rotation not finite).
    #[error("joint {joint}: {error}")]
    Track {
        /// The joint's name.
        joint: String,
        /// What the track refused.
        error: crate::rotation::RotationError,
    },
    /// Two tracks would have one name.
    #[error("{0}")]
    Clip(#[from] crate::clip::ClipError),
    /// A rotation-vector channel could not be built (a period that is not positive).
    #[error("joint {joint}: {error}")]
    Vector {
        /// The joint's name.
        joint: String,
        /// What the raw channel refused.
        error: String,
    },
}

impl Rig {
    /// The same rig driven by rotation tracks: each joint's Euler rotation channels become
    /// one [`Motion::Orient`] binding (numbered joint by joint, in joint order) and its
    /// translations are renumbered in order. This is the layout of a clip whose joint
    /// rotations were converted to rotation tracks ([`Rig::rotation_clip`]):
    /// scalar channels for the translations, one track per rotating joint.
    pub fn with_rotation_tracks(&self) -> Rig {
        let (mut scalars, mut rotations) = (0, 0);
        let mut rig = self.clone();
        for j in &mut rig.joints {
            let mut channels = Vec::new();
            for b in &j.channels {
                match b.motion {
                    Motion::Translate(_) | Motion::Scale(_) => {
                        channels.push(Binding {
                            motion: b.motion,
                            dof: scalars,
                        });
                        scalars += 1;
                    }
                    Motion::Rotate(_) | Motion::Orient | Motion::RotationVector(_)
                        if !channels.iter().any(|c: &Binding| c.motion == Motion::Orient) =>
                    {
                        channels.push(Binding {
                            motion: Motion::Orient,
                            dof: rotations,
                        });
                        rotations += 1;
                    }
                    Motion::Rotate(_) | Motion::Orient | Motion::RotationVector(_) => {}
                }
            }
            // Limits are on Euler angles, which a rotation track has none of.
            j.limits = None;
            j.channels = channels;
        }
        rig
    }

    /// The rig as `clip` drives it: by rotation tracks when it has them, by rotation
    /// vectors when its channels are named so ([`is_rotation_vector_clip`]), else as it is.
    pub fn for_clip(&self, clip: &crate::clip::Clip) -> Rig {
        if clip.rotation_count() > 0 {
            self.with_rotation_tracks()
        } else if is_rotation_vector_clip(clip) {
            self.with_rotation_vectors()
        } else {
            self.clone()
        }
    }

    /// The same rig driven by rotation vectors: each joint with exactly three rotation
    /// channels about three axes takes its three values as the components `x y z` of one
    /// rotation vector instead (same channel indices, so a clip keeps its layout); other
    /// joints keep their channels.
    pub fn with_rotation_vectors(&self) -> Rig {
        let mut rig = self.clone();
        for j in &mut rig.joints {
            let rotations: Vec<usize> = (0..j.channels.len())
                .filter(|&k| matches!(j.channels[k].motion, Motion::Rotate(_)))
                .collect();
            if rotations.len() != 3 {
                continue;
            }
            for (axis, &k) in [Axis::X, Axis::Y, Axis::Z].iter().zip(&rotations) {
                j.channels[k].motion = Motion::RotationVector(*axis);
            }
            j.limits = None;
        }
        rig
    }

    /// `clip` (driving this rig by Euler channels) with every rotating joint's angles
    /// turned into one rotation track named `joint.rotation`, keyed at `times` (slerp
    /// between), beside the rig that plays it ([`with_rotation_tracks`](Self::with_rotation_tracks)).
    /// Translation channels are kept as they are, in the rig's order; the clip's range
    /// is kept. Keying at the clip's own sample times (a BVH's frames) loses nothing there.
    pub fn rotation_clip(&self, clip: &crate::clip::Clip, times: &[f64]) -> Result<(Rig, crate::clip::Clip), RigError> {
        use crate::clip::Clip;
        if clip.rotation_count() > 0 {
            return Err(RigError::AlreadyTracks("clip"));
        }
        if self.rotation_count() > 0 {
            return Err(RigError::AlreadyTracks("rig"));
        }
        if clip.len() < self.dof_count() {
            return Err(RigError::TooFewChannels {
                needed: self.dof_count(),
                found: clip.len(),
            });
        }
        let mut out = Clip::with_range(clip.range())?;
        for j in &self.joints {
            for b in &j.channels {
                if let Motion::Translate(_) | Motion::Scale(_) = b.motion {
                    out.push(clip.names()[b.dof].clone(), clip.channels()[b.dof].clone())?;
                }
            }
        }
        let mut pose = crate::clip::Pose::for_clip(clip);
        let mut rotations: Vec<Vec<DQuat>> = vec![Vec::with_capacity(times.len()); self.joints.len()];
        for &t in times {
            clip.evaluate(t, &mut pose);
            for (j, joint) in self.joints.iter().enumerate() {
                if joint.channels.iter().any(|b| matches!(b.motion, Motion::Rotate(_))) {
                    rotations[j].push(self.local_rotation(joint, &pose.values, &[]));
                }
            }
        }
        for (joint, values) in self.joints.iter().zip(rotations) {
            if !joint.channels.iter().any(|b| matches!(b.motion, Motion::Rotate(_))) {
                continue;
            }
            let track =
                crate::rotation::RotationChannel::new(times.to_vec(), values).map_err(|error| RigError::Track {
                    joint: joint.name.clone(),
                    error,
                })?;
            out.push_rotation(format!("{}.rotation", joint.name), track)?;
        }
        out.keep_markers_of(clip);
        Ok((self.with_rotation_tracks(), out))
    }

    /// `clip` (driving this rig by Euler channels, sampled every `period` seconds from
    /// `start`, `frames` of them) with each joint of three rotation channels driven by its
    /// rotation vector instead: three raw channels `joint.rotvec.x/y/z` in the rig's angle
    /// unit, at the same indices, continuous through half turns ([`crate::rotation::log_map_near`]),
    /// linear between frames; beside [`with_rotation_vectors`](Self::with_rotation_vectors).
    /// Every other channel is kept as it is. At the frames every joint has the rotation the
    /// Euler angles give; a component error `d` moves the rotation by at most `|d|`.
    pub fn rotation_vector_clip(
        &self,
        clip: &crate::clip::Clip,
        start: f64,
        period: f64,
        frames: usize,
    ) -> Result<(Rig, crate::clip::Clip), RigError> {
        use crate::clip::{AnyChannel, Clip, Pose};
        use crate::raw::{Interpolation, RawChannel};
        if clip.rotation_count() > 0 {
            return Err(RigError::AlreadyTracks("clip"));
        }
        if clip.len() < self.dof_count() {
            return Err(RigError::TooFewChannels {
                needed: self.dof_count(),
                found: clip.len(),
            });
        }
        let target = self.with_rotation_vectors();
        let mut channels: Vec<(String, AnyChannel)> = clip
            .names()
            .iter()
            .cloned()
            .zip(clip.channels().iter().cloned())
            .collect();
        let mut pose = Pose::for_clip(clip);
        let converted: Vec<(usize, Vec<usize>)> = self
            .joints
            .iter()
            .zip(&target.joints)
            .enumerate()
            .filter_map(|(j, (from, to))| {
                let dofs: Vec<usize> = to
                    .channels
                    .iter()
                    .filter(|b| matches!(b.motion, Motion::RotationVector(_)))
                    .map(|b| b.dof)
                    .collect();
                (dofs.len() == 3 && from.channels.len() == to.channels.len()).then_some((j, dofs))
            })
            .collect();
        let mut vectors: Vec<Vec<[f64; 3]>> = vec![Vec::with_capacity(frames); converted.len()];
        let mut previous = vec![DVec3::ZERO; converted.len()];
        for f in 0..frames {
            clip.evaluate(start + f as f64 * period, &mut pose);
            for (c, (j, _)) in converted.iter().enumerate() {
                let v = crate::rotation::log_map_near(
                    self.local_rotation(&self.joints[*j], &pose.values, &[]),
                    previous[c],
                );
                previous[c] = v;
                let unit = |x: f64| if self.degrees { x.to_degrees() } else { x };
                vectors[c].push([unit(v.x), unit(v.y), unit(v.z)]);
            }
        }
        for ((j, dofs), values) in converted.iter().zip(vectors) {
            for (k, &dof) in dofs.iter().enumerate() {
                let name = format!("{}.{}", self.joints[*j].name, ROTATION_VECTOR_SUFFIXES[k]);
                let samples = values.iter().map(|v| v[k]).collect();
                let raw = RawChannel::with_period(start, period, samples, Interpolation::Linear).map_err(|e| {
                    RigError::Vector {
                        joint: self.joints[*j].name.clone(),
                        error: e.to_string(),
                    }
                })?;
                channels[dof] = (name, AnyChannel::Raw(raw));
            }
        }
        let mut out = Clip::with_range(clip.range())?;
        for (name, ch) in channels {
            out.push(name, ch)?;
        }
        out.keep_markers_of(clip);
        Ok((target, out))
    }
}

/// `clip` with each rotation track (a glTF's `node.rotation`) turned into its rotation
/// vector: three raw channels `node.rotvec.x/y/z` (radians), sampled over the track's key
/// range from its first key to its last, at least once every `period` seconds (the
/// period shortened to divide the range), continuous through half turns
/// ([`crate::rotation::log_map_near`]), linear between samples, with the track's
/// extrapolation. They follow the clip's scalar channels, which are kept as they are, as
/// are its range and markers. What the compressors take, for a rig that binds channels
/// by name (a glTF's: `node.rotvec.x` turns `node`); at every sample the rotation is the
/// track's, and a component error `d` moves it by at most `|d|`.
///
/// A track whose extrapolation turns on past its keys (linear, cycle with offset) is
/// refused: a rotation vector's offset is not a rotation's.
pub fn rotation_tracks_as_vectors(clip: &crate::clip::Clip, period: f64) -> Result<crate::clip::Clip, RigError> {
    use crate::clip::Clip;
    use crate::raw::{Interpolation, RawChannel};
    use crate::Extrapolation;
    let mut out = Clip::with_range(clip.range())?;
    for (name, channel) in clip.names().iter().zip(clip.channels()) {
        out.push(name.clone(), channel.clone())?;
    }
    for (name, track) in clip.rotation_names().iter().zip(clip.rotations()) {
        let joint = name.strip_suffix(".rotation").unwrap_or(name);
        let refuse = |error: String| RigError::Vector {
            joint: joint.to_string(),
            error,
        };
        if !(period > 0.0 && period.is_finite()) {
            return Err(refuse(format!(
                "a sample period is a positive number of seconds, not {}",
                crate::format_f64(period)
            )));
        }
        let (before, after) = track.extrapolation();
        for (side, mode) in [("before", before), ("after", after)] {
            if matches!(mode, Extrapolation::Linear | Extrapolation::CycleOffset) {
                return Err(refuse(format!(
                    "its {side} extrapolation '{}' turns on past the keys, which a rotation vector cannot carry (constant, cycle or bounce can)",
                    mode.name()
                )));
            }
        }
        let Some((first, last)) = track.key_range() else {
            return Err(refuse("the rotation track has no keys".to_string()));
        };
        // The period shortened to divide the key range, so the last key is a sample too
        // (a cycle then repeats the track's period, a hold holds its last rotation).
        let length = last - first;
        // (A ratio a hair past a whole number, as a range ending on an f32 time gives,
        // is that number: the period stays the one asked for, to within the rounding.)
        let ratio = length / period;
        let whole = ratio.round();
        let steps = if (ratio - whole).abs() <= 1e-6 * whole {
            whole
        } else {
            ratio.ceil()
        }
        .max(1.0);
        let period = if length > 0.0 { length / steps } else { period };
        let count = crate::limits::samples_over(length, period).map_err(|e| refuse(e.to_string()))?;
        let at = |k: usize| {
            if k + 1 == count && length > 0.0 {
                last
            } else {
                first + k as f64 * period
            }
        };
        let mut previous = DVec3::ZERO;
        let vectors: Vec<DVec3> = (0..count)
            .map(|k| {
                previous = crate::rotation::log_map_near(track.evaluate(at(k)), previous);
                previous
            })
            .collect();
        for (axis, suffix) in ROTATION_VECTOR_SUFFIXES.iter().enumerate() {
            let samples = vectors.iter().map(|v| v[axis]).collect();
            let raw = RawChannel::with_period(first, period, samples, Interpolation::Linear)
                .map_err(|e| refuse(e.to_string()))?
                .with_extrapolation(before, after);
            out.push(format!("{joint}.{suffix}"), raw)?;
        }
    }
    out.keep_markers_of(clip);
    Ok(out)
}
