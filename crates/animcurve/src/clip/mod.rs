//! Clips, poses and players.
//!
//! A [`Clip`] is an array of named channels (one per degree of freedom) and a time
//! range; evaluating it at a time fills a [`Pose`], one value per channel. A clip is
//! immutable once built and holds no per-instance state: a [`Player`] holds what
//! belongs to one instance (its time, speed, play mode and one [`Cursor`] per
//! channel), so many players share one clip, on any number of threads.
//!
//! ```
//! use std::sync::Arc;
//! use animcurve::{AnyChannel, Channel, Clip, Key, Player, PlayMode, Pose};
//! let mut clip = Clip::new((0.0, 2.0));
//! clip.push("root.ty", Channel::from_keys([Key::new(0.0, 0.0), Key::new(2.0, 1.0)]).unwrap()).unwrap();
//! clip.push("wave", animcurve::ExpressionChannel::parse("sin(pi * t)").unwrap()).unwrap();
//! let clip = Arc::new(clip);
//! let mut player = Player::new(clip.clone()).with_mode(PlayMode::Loop).with_speed(2.0);
//! player.advance(1.5);                 // 3 s of clip time, looped into [0, 2)
//! assert_eq!(player.clip_time(), 1.0);
//! let mut pose = Pose::for_clip(&clip);
//! player.evaluate(&mut pose);
//! assert_eq!(pose[0], 0.5);
//! ```
//!
//! # A channel is a general 1-D map
//! Nothing in a channel says its input is time. An engine's torque against rpm is a
//! keyframe channel with rpm as "time", `clamped` keys so the curve never invents a
//! peak between measurements, and `constant` ends so it holds outside the table:
//!
//! ```
//! use animcurve::{Channel, Key, TangentRule::Clamped};
//! let torque = Channel::from_keys([(1000.0, 150.0), (3000.0, 240.0), (4500.0, 260.0), (6500.0, 210.0)]
//!     .map(|(rpm, nm)| Key::new(rpm, nm).rules(Clamped, Clamped))).unwrap();
//! assert_eq!(torque.evaluate(4500.0), 260.0);
//! assert!(torque.evaluate(5000.0) <= 260.0);   // no overshoot past the measured peak
//! assert_eq!(torque.evaluate(8000.0), 210.0);  // held beyond the last measurement
//! ```

use std::collections::HashMap;
use std::ops::{Deref, DerefMut};

use glam::DQuat;

use crate::channel::Cursor;
use crate::extrapolation::Query;
use crate::rotation::RotationChannel;
use crate::vector::VectorChannel;

pub(crate) mod any;
mod events;
pub mod mixer;
mod player;

pub use any::{AnyChannel, NotKeyframe};
pub use events::{Event, Marker, TooManyEvents};
pub use player::{
    finite_speed, play_time, step_players, NonFiniteSpeed, PlayMode, Player, RootDelta, RootMotion, UnknownPlayMode,
};

/// One value per scalar channel of a clip, in the clip's channel order, and one unit
/// quaternion per rotation track, in track order.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Pose {
    /// The scalar channels' values.
    pub values: Vec<f64>,
    /// The rotation tracks' rotations.
    pub rotations: Vec<DQuat>,
}

impl Pose {
    /// A pose of `n` zeros (and no rotations).
    pub fn zeros(n: usize) -> Pose {
        Pose {
            values: vec![0.0; n],
            rotations: Vec::new(),
        }
    }

    /// A pose sized for `clip`: zeros, and identity rotations.
    pub fn for_clip(clip: &Clip) -> Pose {
        Pose {
            values: vec![0.0; clip.len()],
            rotations: vec![DQuat::IDENTITY; clip.rotation_count()],
        }
    }
}

impl Deref for Pose {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.values
    }
}

impl DerefMut for Pose {
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }
}

/// Why a clip refused a channel or a call.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ClipError {
    /// Two channels with one name.
    #[error("a channel named '{0}' is already in the clip")]
    DuplicateName(String),
    /// A pose or cursor array of the wrong length.
    #[error("{what} has {found} {} but the clip has {}", if *found == 1 { "entry" } else { "entries" }, crate::format::counted(*expected, "channel"))]
    WrongLength {
        /// "the pose" or "the cursors".
        what: &'static str,
        /// The clip's channel count.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A time range that is not two finite numbers in order.
    #[error("a clip range must be finite with start <= end, found [{0}, {1}]")]
    BadRange(String, String),
    /// A marker outside the clip's range (the message says where).
    #[error("{0}")]
    BadMarker(String),
}

/// An array of named channels and a time range (the range play modes loop over).
///
/// A clip holds two kinds of track side by side: *scalar channels* (one `f64` each, any
/// [`AnyChannel`] kind; a vector channel is pushed as its components) and *rotation
/// tracks* ([`RotationChannel`], one unit quaternion each). Both kinds share one time
/// mapping and one namespace; they are indexed separately so every scalar index (and
/// every number a scalar channel gives) is what it was before rotations existed.
///
/// Invariants: names are unique across both kinds; the range is finite with `start <= end`.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    names: Vec<String>,
    /// Each name's track, so pushing and finding one by name is O(1) at any size (a
    /// 20,000-joint BVH made pushing quadratic).
    index: HashMap<String, Track>,
    channels: Vec<AnyChannel>,
    rotation_names: Vec<String>,
    rotations: Vec<RotationChannel>,
    range: (f64, f64),
    /// Named times, in time order ([`Clip::add_marker`]).
    markers: Vec<Marker>,
}

/// Where a name points in a clip.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Track {
    /// Scalar channel `i`.
    Scalar(usize),
    /// Rotation track `i`.
    Rotation(usize),
}

/// The names a vector channel's components get in a clip: `name.x`, `name.y`, `name.z`,
/// `name.w` (the first `N`).
pub const VECTOR_SUFFIXES: [&str; 4] = ["x", "y", "z", "w"];

impl Clip {
    /// An empty clip with a play range. A bad range is replaced by `(0, 0)`; use
    /// [`Clip::with_range`] to have it refused instead.
    pub fn new(range: (f64, f64)) -> Clip {
        Clip::with_range(range).unwrap_or_else(|_| Clip::empty((0.0, 0.0)))
    }

    /// An empty clip, refusing a range that is not finite and ordered.
    pub fn with_range(range: (f64, f64)) -> Result<Clip, ClipError> {
        if !(range.0.is_finite() && range.1.is_finite() && range.0 <= range.1) {
            return Err(ClipError::BadRange(range.0.to_string(), range.1.to_string()));
        }
        Ok(Clip::empty(range))
    }

    fn empty(range: (f64, f64)) -> Clip {
        Clip {
            names: Vec::new(),
            index: HashMap::new(),
            channels: Vec::new(),
            rotation_names: Vec::new(),
            rotations: Vec::new(),
            range,
            markers: Vec::new(),
        }
    }

    /// Append a scalar channel; its index is the current length.
    pub fn push(&mut self, name: impl Into<String>, channel: impl Into<AnyChannel>) -> Result<usize, ClipError> {
        let name = name.into();
        if self.index.contains_key(&name) {
            return Err(ClipError::DuplicateName(name));
        }
        self.index.insert(name.clone(), Track::Scalar(self.names.len()));
        self.names.push(name);
        self.channels.push(channel.into());
        Ok(self.channels.len() - 1)
    }

    /// Append a rotation track; its index is the current number of rotation tracks.
    pub fn push_rotation(&mut self, name: impl Into<String>, track: RotationChannel) -> Result<usize, ClipError> {
        let name = name.into();
        if self.index.contains_key(&name) {
            return Err(ClipError::DuplicateName(name));
        }
        self.index.insert(name.clone(), Track::Rotation(self.rotations.len()));
        self.rotation_names.push(name);
        self.rotations.push(track);
        Ok(self.rotations.len() - 1)
    }

    /// Append a vector channel as its `N` components, scalar channels named
    /// `name.x`, `name.y`, ... ([`VECTOR_SUFFIXES`]), each with its own keys and rules
    /// (the vector contract is the components' contract). Returns the first index. Nothing
    /// is pushed when a component's name is taken.
    pub fn push_vector<const N: usize>(&mut self, name: &str, channel: VectorChannel<N>) -> Result<usize, ClipError> {
        let names: Vec<String> = VECTOR_SUFFIXES[..N].iter().map(|s| format!("{name}.{s}")).collect();
        if let Some(taken) = names.iter().find(|n| self.index.contains_key(*n)) {
            return Err(ClipError::DuplicateName(taken.clone()));
        }
        let first = self.channels.len();
        for (n, c) in names.into_iter().zip(channel.components().iter().cloned()) {
            self.push(n, c)?;
        }
        Ok(first)
    }

    /// The play range `(start, end)`.
    pub fn range(&self) -> (f64, f64) {
        self.range
    }

    /// The rate every channel is sampled at (per second), when every channel is samples
    /// (raw) at one period, as a BVH's frames are; else `None` (keys, or mixed rates).
    /// What a sampled output of the clip defaults to.
    pub fn sample_rate(&self) -> Option<f64> {
        let mut periods = self.channels.iter().map(|c| match c {
            AnyChannel::Raw(r) => Some(r.period()),
            _ => None,
        });
        let first = periods.next()??;
        (first > 0.0 && periods.all(|p| p == Some(first))).then(|| 1.0 / first)
    }

    /// Number of scalar channels (degrees of freedom; rotation tracks are counted by
    /// [`rotation_count`](Self::rotation_count)).
    pub fn len(&self) -> usize {
        self.channels.len()
    }

    /// True without channels or rotation tracks.
    pub fn is_empty(&self) -> bool {
        self.channels.is_empty() && self.rotations.is_empty()
    }

    /// Number of rotation tracks.
    pub fn rotation_count(&self) -> usize {
        self.rotations.len()
    }

    /// The rotation tracks, in order.
    pub fn rotations(&self) -> &[RotationChannel] {
        &self.rotations
    }

    /// The rotation tracks' names, in order.
    pub fn rotation_names(&self) -> &[String] {
        &self.rotation_names
    }

    /// Replace rotation track `i` (no-op past the end), keeping its name.
    pub fn replace_rotation(&mut self, i: usize, track: RotationChannel) {
        if let Some(r) = self.rotations.get_mut(i) {
            *r = track;
        }
    }

    /// The track a name points to, of either kind.
    pub fn track(&self, name: &str) -> Option<Track> {
        self.index.get(name).copied()
    }

    /// The channels, in order.
    pub fn channels(&self) -> &[AnyChannel] {
        &self.channels
    }

    /// The channel names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Channel `i`.
    pub fn channel(&self, i: usize) -> Option<&AnyChannel> {
        self.channels.get(i)
    }

    /// The index of the scalar channel named `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        match self.track(name)? {
            Track::Scalar(i) => Some(i),
            Track::Rotation(_) => None,
        }
    }

    /// [`index_of`](Self::index_of), refused in the front ends' words.
    pub fn scalar_named(&self, name: &str) -> Result<usize, crate::lookup::NoChannelNamed> {
        self.index_of(name)
            .ok_or_else(|| crate::lookup::NoChannelNamed(name.to_string()))
    }

    /// [`channel`](Self::channel), refused in the front ends' words.
    pub fn channel_at(&self, i: usize) -> Result<&AnyChannel, crate::lookup::IndexBeyond> {
        crate::lookup::IndexBeyond::at(&self.channels, i, "channel")
    }

    /// Mutable access to channel `i` (for editing keys).
    pub fn channel_mut(&mut self, i: usize) -> Option<&mut AnyChannel> {
        self.channels.get_mut(i)
    }

    /// Fill `pose` with every channel's value and every track's rotation at `t` (no
    /// cursors: for one-off queries).
    pub fn evaluate(&self, t: f64, pose: &mut Pose) {
        pose.values.resize(self.len(), 0.0);
        for (v, ch) in pose.values.iter_mut().zip(&self.channels) {
            *v = ch.evaluate(t);
        }
        self.evaluate_rotations(t, pose);
    }

    fn evaluate_rotations(&self, t: f64, pose: &mut Pose) {
        pose.rotations.resize(self.rotations.len(), DQuat::IDENTITY);
        for (q, track) in pose.rotations.iter_mut().zip(&self.rotations) {
            *q = track.evaluate(t);
        }
    }

    /// Fill `pose` using and updating one cursor per channel (sequential playback).
    pub fn evaluate_with(&self, t: f64, cursors: &mut [Cursor], pose: &mut Pose) -> Result<(), ClipError> {
        if cursors.len() != self.len() {
            return Err(ClipError::WrongLength {
                what: "the cursors",
                expected: self.len(),
                found: cursors.len(),
            });
        }
        pose.values.resize(self.len(), 0.0);
        for ((v, ch), cur) in pose.values.iter_mut().zip(&self.channels).zip(cursors.iter_mut()) {
            *v = ch.sample(t, Query::Value, cur);
        }
        self.evaluate_rotations(t, pose);
        Ok(())
    }
}
