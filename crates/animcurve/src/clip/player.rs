//! Players: one instance's position, speed and play mode over a shared clip.

use std::sync::Arc;

use super::{Clip, Event, Pose, TooManyEvents};
use crate::channel::Cursor;
use crate::extrapolation::exact_div_rem;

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

/// The error for a word that names no play mode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected a play mode (once, loop, pingpong), found '{0}'")]
pub struct UnknownPlayMode(pub String);

/// A player's speed that is not a finite number (NaN or infinite).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("expected a finite number, found {0}")]
pub struct NonFiniteSpeed(pub f64);

/// `speed`, if a player may take it: a finite number (the front ends' check; the core's
/// [`Player::with_speed`] takes any).
pub fn finite_speed(speed: f64) -> Result<f64, NonFiniteSpeed> {
    if speed.is_finite() {
        Ok(speed)
    } else {
        Err(NonFiniteSpeed(speed))
    }
}

impl std::str::FromStr for PlayMode {
    type Err = UnknownPlayMode;
    /// `once`, `loop`, `pingpong` (or `ping-pong`).
    fn from_str(word: &str) -> Result<Self, Self::Err> {
        match word {
            "once" => Ok(PlayMode::Once),
            "loop" => Ok(PlayMode::Loop),
            "pingpong" | "ping-pong" => Ok(PlayMode::PingPong),
            other => Err(UnknownPlayMode(other.to_string())),
        }
    }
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

/// How many whole loops of a `length`-long range lie between the range start and a
/// position `x` past it (negative before it), as [`play_time`]'s `Loop` counts them:
/// `play_time` is `start + x - loops * length`.
fn loops_before(x: f64, length: f64) -> f64 {
    let (q, r) = exact_div_rem(x.abs(), length);
    if x >= 0.0 {
        q
    } else if r == 0.0 {
        -q
    } else {
        -(q + 1.0)
    }
}

/// Which scalar channels carry a character's root motion: up to three translation
/// components and a heading (a yaw angle channel, in its own units).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RootMotion {
    /// The channels of the root's x, y and z translation (any may be absent).
    pub translation: [Option<usize>; 3],
    /// The channel of the root's heading.
    pub heading: Option<usize>,
}

/// How far the root moved over a step, in the clip's space (not turned into the
/// character's frame: apply the heading as the engine does).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RootDelta {
    /// Change of each translation channel (0 for an absent one).
    pub translation: [f64; 3],
    /// Change of the heading channel (0 when absent).
    pub heading: f64,
}

impl Player {
    /// Move forward by `dt` like [`advance`](Self::advance), reporting every marker the
    /// step crosses (see [`Clip::crossed_markers`]: in order, each once, across loop wraps,
    /// ping-pong turns and backwards play) to `each`. A step that would cross more than
    /// `limit` markers is refused and the player does not move.
    pub fn advance_with_events(&mut self, dt: f64, limit: u64, each: impl FnMut(Event)) -> Result<u64, TooManyEvents> {
        let to = self.position + dt * self.speed;
        let n = self.clip.crossed_markers(self.mode, self.position, to, limit, each)?;
        self.position = to;
        Ok(n)
    }

    /// The root's motion between positions `from` and `to` under this player's mode: each
    /// channel's change, a `Loop` adding the range's net change (end minus start value)
    /// once per wrap crossed, so a walk cycle keeps walking (with `cycle_offset`
    /// extrapolation, whose copies climb by that much too, the accumulation matches the
    /// channel's own). `PingPong` walks back on its backward legs; `Once` holds at the ends.
    pub fn root_delta(&self, root: &RootMotion, from: f64, to: f64) -> RootDelta {
        let clip = &self.clip;
        let (start, end) = clip.range();
        let length = end - start;
        let value = |c: Option<usize>, p: f64| -> f64 {
            let Some(ch) = c.and_then(|c| clip.channel(c)) else {
                return 0.0;
            };
            let here = ch.evaluate(play_time(self.mode, (start, end), p));
            if self.mode == PlayMode::Loop && length > 0.0 && p.is_finite() {
                let loops = loops_before(p - start, length);
                if loops != 0.0 {
                    return here + loops * (ch.evaluate(end) - ch.evaluate(start));
                }
            }
            here
        };
        let delta = |c: Option<usize>| {
            if c.is_some() {
                value(c, to) - value(c, from)
            } else {
                0.0
            }
        };
        RootDelta {
            translation: root.translation.map(delta),
            heading: delta(root.heading),
        }
    }

    /// Move forward by `dt` and return how far the root moved ([`root_delta`](Self::root_delta)).
    pub fn advance_with_root(&mut self, dt: f64, root: &RootMotion) -> RootDelta {
        let from = self.position;
        self.advance(dt);
        self.root_delta(root, from, self.position)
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
