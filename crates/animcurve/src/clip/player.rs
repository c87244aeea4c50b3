//! Players: one instance's position, speed and play mode over a shared clip.

use std::sync::Arc;

use super::{Clip, Pose};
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
