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

use std::ops::{Deref, DerefMut};
use std::sync::Arc;

use crate::channel::{Channel, Cursor};
use crate::expression::ExpressionChannel;
use crate::extrapolation::{exact_div_rem, Extrapolation, Query};
use crate::raw::RawChannel;

/// Any kind of channel a clip can hold. All kinds share the extrapolation mapping.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyChannel {
    /// Keys with tangents and cubic spans.
    Keyframe(Channel),
    /// Samples at a fixed rate.
    Raw(RawChannel),
    /// A formula of time.
    Expression(ExpressionChannel),
    /// Samples stored compressed under a tolerance.
    Compressed(crate::compress::CompressedChannel),
}

impl AnyChannel {
    /// Any [`Query`] at `t`; `cursor` speeds up keyframe channels and is ignored by the others.
    #[inline]
    pub fn sample(&self, t: f64, query: Query, cursor: &mut Cursor) -> f64 {
        match self {
            AnyChannel::Keyframe(c) if query == Query::Value => c.evaluate_with(t, cursor),
            AnyChannel::Keyframe(c) => c.sample(t, query, cursor),
            AnyChannel::Raw(r) => r.sample(t, query),
            AnyChannel::Expression(e) => e.sample(t, query),
            AnyChannel::Compressed(c) => c.sample(t, query),
        }
    }

    /// The value at `t`.
    pub fn evaluate(&self, t: f64) -> f64 {
        self.sample(t, Query::Value, &mut Cursor::default())
    }

    /// The first and last key (or sample, or domain end) time, if any.
    pub fn key_range(&self) -> Option<(f64, f64)> {
        match self {
            AnyChannel::Keyframe(c) => c.key_range(),
            AnyChannel::Raw(r) => (!r.is_empty()).then(|| (r.start(), r.end_time())),
            AnyChannel::Expression(e) => e.domain(),
            AnyChannel::Compressed(c) => {
                (!c.is_empty()).then(|| (c.timing().0, c.timing().0 + (c.len() - 1) as f64 * c.timing().1))
            }
        }
    }

    /// Extrapolation before and after.
    pub fn extrapolation(&self) -> (Extrapolation, Extrapolation) {
        match self {
            AnyChannel::Keyframe(c) => (c.before(), c.after()),
            AnyChannel::Raw(r) => r.extrapolation(),
            AnyChannel::Expression(e) => e.extrapolation(),
            AnyChannel::Compressed(c) => c.extrapolation(),
        }
    }

    /// "keyframe", "raw" or "expression".
    pub fn kind(&self) -> &'static str {
        match self {
            AnyChannel::Keyframe(_) => "keyframe",
            AnyChannel::Raw(_) => "raw",
            AnyChannel::Expression(_) => "expression",
            AnyChannel::Compressed(_) => "compressed",
        }
    }

    /// Times in `[a, b]` where the curve may bend or jump: its key or sample times, repeated
    /// over every cycled, offset or mirrored copy that reaches into `[a, b]`, sorted. Between
    /// two consecutive breakpoints the channel is one smooth piece (for a keyframe channel,
    /// one cubic; an expression has none listed). `None` when there would be more than
    /// `limit`.
    ///
    /// ```
    /// use animcurve::{AnyChannel, Channel, Key, Extrapolation::Cycle};
    /// let ch: AnyChannel = Channel::from_keys([Key::new(0.0, 0.0), Key::new(0.5, 1.0), Key::new(1.0, 0.0)])
    ///     .unwrap().with_extrapolation(Cycle, Cycle).into();
    /// assert_eq!(ch.breakpoints(0.25, 2.0, 100), Some(vec![0.5, 1.0, 1.5, 2.0]));
    /// assert_eq!(ch.breakpoints(0.0, 1e9, 100), None);
    /// ```
    pub fn breakpoints(&self, a: f64, b: f64, limit: usize) -> Option<Vec<f64>> {
        let count = match self {
            AnyChannel::Keyframe(c) => c.len(),
            AnyChannel::Raw(r) => r.len(),
            AnyChannel::Compressed(c) => c.len(),
            AnyChannel::Expression(_) => 0,
        };
        let at = |i: usize| -> f64 {
            match self {
                AnyChannel::Keyframe(c) => c.keys()[i].time,
                AnyChannel::Raw(r) => r.sample_time(i),
                AnyChannel::Compressed(c) => c.timing().0 + i as f64 * c.timing().1,
                AnyChannel::Expression(_) => f64::NAN,
            }
        };
        if count == 0 || a.is_nan() || b.is_nan() || a > b {
            return Some(Vec::new());
        }
        let (first, last) = (at(0), at(count - 1));
        let period = last - first;
        let inside = |t: f64| t >= a && t <= b;
        let mut out: Vec<f64> = Vec::new();
        // The key range itself: only the part inside [a, b] (key times are sorted).
        let (mut lo, mut hi) = (0, count);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if at(mid) < a {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        for i in lo..count {
            let t = at(i);
            if t > b {
                break;
            }
            out.push(t);
            if out.len() > limit {
                return None;
            }
        }
        let (before, after) = self.extrapolation();
        let repeats = |e: Extrapolation| !matches!(e, Extrapolation::Constant | Extrapolation::Linear);
        if period > 0.0 {
            for (mode, dir) in [(before, -1.0), (after, 1.0)] {
                let copies = if dir < 0.0 {
                    (first - a) / period
                } else {
                    (b - last) / period
                };
                if !repeats(mode) || copies.is_nan() || copies <= 0.0 {
                    continue;
                }
                if copies * count as f64 + out.len() as f64 > limit as f64 {
                    return None;
                }
                for n in 1..=(copies.ceil() as i64) {
                    let shift = dir * n as f64 * period;
                    let mirrored = mode == Extrapolation::Bounce && n % 2 == 1;
                    for i in 0..count {
                        let local = if mirrored { first + last - at(i) } else { at(i) };
                        let x = local + shift;
                        if inside(x) {
                            out.push(x);
                        }
                    }
                }
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        Some(out)
    }

    /// The keyframe channel, if this is one.
    pub fn as_keyframe(&self) -> Option<&Channel> {
        match self {
            AnyChannel::Keyframe(c) => Some(c),
            _ => None,
        }
    }
}

impl From<Channel> for AnyChannel {
    fn from(c: Channel) -> Self {
        AnyChannel::Keyframe(c)
    }
}
impl From<RawChannel> for AnyChannel {
    fn from(c: RawChannel) -> Self {
        AnyChannel::Raw(c)
    }
}
impl From<crate::compress::CompressedChannel> for AnyChannel {
    fn from(c: crate::compress::CompressedChannel) -> Self {
        AnyChannel::Compressed(c)
    }
}
impl From<ExpressionChannel> for AnyChannel {
    fn from(c: ExpressionChannel) -> Self {
        AnyChannel::Expression(c)
    }
}

/// One value per channel of a clip, in the clip's channel order.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Pose {
    /// The values.
    pub values: Vec<f64>,
}

impl Pose {
    /// A pose of `n` zeros.
    pub fn zeros(n: usize) -> Pose {
        Pose { values: vec![0.0; n] }
    }

    /// A pose sized for `clip`.
    pub fn for_clip(clip: &Clip) -> Pose {
        Pose::zeros(clip.len())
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
    #[error("{what} has {found} entries but the clip has {expected} channels")]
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
}

/// An array of named channels and a time range (the range play modes loop over).
///
/// Invariants: names are unique; the range is finite with `start <= end`.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    names: Vec<String>,
    /// Each name's index, so pushing and finding a channel by name is O(1) at any size
    /// (a 20,000-joint BVH made pushing quadratic).
    index: std::collections::HashMap<String, usize>,
    channels: Vec<AnyChannel>,
    range: (f64, f64),
}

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
            index: std::collections::HashMap::new(),
            channels: Vec::new(),
            range,
        }
    }

    /// Append a channel; its index is the current length.
    pub fn push(&mut self, name: impl Into<String>, channel: impl Into<AnyChannel>) -> Result<usize, ClipError> {
        let name = name.into();
        if self.index.contains_key(&name) {
            return Err(ClipError::DuplicateName(name));
        }
        self.index.insert(name.clone(), self.names.len());
        self.names.push(name);
        self.channels.push(channel.into());
        Ok(self.channels.len() - 1)
    }

    /// The play range `(start, end)`.
    pub fn range(&self) -> (f64, f64) {
        self.range
    }

    /// Number of channels (degrees of freedom).
    pub fn len(&self) -> usize {
        self.channels.len()
    }

    /// True without channels.
    pub fn is_empty(&self) -> bool {
        self.channels.is_empty()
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

    /// The index of the channel named `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.index.get(name).copied()
    }

    /// Mutable access to channel `i` (for editing keys).
    pub fn channel_mut(&mut self, i: usize) -> Option<&mut AnyChannel> {
        self.channels.get_mut(i)
    }

    /// Fill `pose` with every channel's value at `t` (no cursors: for one-off queries).
    pub fn evaluate(&self, t: f64, pose: &mut Pose) {
        pose.values.resize(self.len(), 0.0);
        for (v, ch) in pose.values.iter_mut().zip(&self.channels) {
            *v = ch.evaluate(t);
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
        Ok(())
    }
}

/// How a player maps its position onto the clip's range (distinct from each channel's
/// own extrapolation, which still applies to times the clip range does not cover).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlayMode {
    /// Play the range once and hold its ends.
    #[default]
    Once,
    /// Repeat the range: positions wrap into `[start, end)`.
    Loop,
    /// Forward, then backward, then forward again.
    PingPong,
}

/// Map a position onto `[start, end]` by play mode, exactly (no accumulated periods).
pub fn play_time(mode: PlayMode, range: (f64, f64), position: f64) -> f64 {
    let (start, end) = range;
    let length = end - start;
    if position.is_nan() || length <= 0.0 {
        return if position.is_nan() { position } else { start };
    }
    match mode {
        PlayMode::Once => position.clamp(start, end),
        _ if position.is_infinite() => f64::NAN,
        PlayMode::Loop => {
            let x = position - start;
            let r = exact_div_rem(x.abs(), length).1;
            if x >= 0.0 || r == 0.0 {
                start + r
            } else {
                start + (length - r)
            }
        }
        PlayMode::PingPong => {
            let x = (position - start).abs(); // symmetric about the start
            let (q, r) = exact_div_rem(x, length);
            if (q as u64) & 1 == 0 {
                start + r
            } else {
                end - r
            }
        }
    }
}

/// One instance playing a shared clip: its position, speed, mode and cursors.
///
/// `advance(dt)` moves the position by `dt * speed` (negative speeds play backwards);
/// the clip time is the position mapped by the play mode.
#[derive(Clone, Debug)]
pub struct Player {
    clip: Arc<Clip>,
    position: f64,
    speed: f64,
    mode: PlayMode,
    cursors: Vec<Cursor>,
}

impl Player {
    /// A player at the clip's start, speed 1, playing once.
    pub fn new(clip: Arc<Clip>) -> Player {
        let n = clip.len();
        let position = clip.range().0;
        Player {
            clip,
            position,
            speed: 1.0,
            mode: PlayMode::Once,
            cursors: vec![Cursor::default(); n],
        }
    }

    /// The same player with a speed (a time stretch; negative plays backwards).
    pub fn with_speed(mut self, speed: f64) -> Player {
        self.speed = speed;
        self
    }

    /// The same player with a play mode.
    pub fn with_mode(mut self, mode: PlayMode) -> Player {
        self.mode = mode;
        self
    }

    /// Jump to a position (in clip seconds, before the play mode maps it).
    pub fn seek(&mut self, position: f64) {
        self.position = position;
    }

    /// Change the speed from now on.
    pub fn set_speed(&mut self, speed: f64) {
        self.speed = speed;
    }

    /// The shared clip.
    pub fn clip(&self) -> &Arc<Clip> {
        &self.clip
    }

    /// The unmapped position.
    pub fn position(&self) -> f64 {
        self.position
    }

    /// The speed.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The play mode.
    pub fn mode(&self) -> PlayMode {
        self.mode
    }

    /// Move forward by `dt` seconds of wall time.
    pub fn advance(&mut self, dt: f64) {
        self.position += dt * self.speed;
    }

    /// The clip time this player shows now.
    pub fn clip_time(&self) -> f64 {
        play_time(self.mode, self.clip.range(), self.position)
    }

    /// Fill `pose` for the current clip time, with this player's cursors.
    pub fn evaluate(&mut self, pose: &mut Pose) {
        let t = self.clip_time();
        // Cursor count always matches: the player made them from its own clip.
        let _ = self.clip.evaluate_with(t, &mut self.cursors, pose);
    }
}

/// Advance every player by `dt` and fill its pose, in parallel on rayon's pool.
pub fn step_players(players: &mut [Player], poses: &mut [Pose], dt: f64) {
    use rayon::prelude::*;
    players.par_iter_mut().zip(poses.par_iter_mut()).for_each(|(p, pose)| {
        p.advance(dt);
        p.evaluate(pose);
    });
}
