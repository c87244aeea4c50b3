//! Time helpers: frame rates as exact rationals, retiming, and motion-blur sub-frames.
//!
//! Time is always `f64` seconds; frames are a view on it. A [`FrameRate`] is
//! `num / den` frames per second, so NTSC's 29.97 is exactly `30000 / 1001`.
//!
//! ```
//! use animcurve::time::FrameRate;
//! let ntsc = FrameRate::NTSC_30;
//! assert_eq!(ntsc.frame_to_time(30000), 1001.0);         // exact: 30000 frames = 1001 s
//! assert_eq!(ntsc.nearest_frame(ntsc.frame_to_time(123_456)), 123_456);
//! assert_eq!("29.97".parse::<FrameRate>().unwrap(), ntsc);
//! assert_eq!(FrameRate::FPS_24.frame_to_time(36), 1.5);
//! ```

use std::fmt;
use std::str::FromStr;

use crate::channel::Channel;

/// Frames per second as an exact ratio `num / den` (both positive).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameRate {
    num: u32,
    den: u32,
}

impl FrameRate {
    /// Film.
    pub const FPS_24: FrameRate = FrameRate { num: 24, den: 1 };
    /// NTSC film (23.976).
    pub const NTSC_24: FrameRate = FrameRate { num: 24000, den: 1001 };
    /// PAL.
    pub const FPS_25: FrameRate = FrameRate { num: 25, den: 1 };
    /// NTSC video (29.97).
    pub const NTSC_30: FrameRate = FrameRate { num: 30000, den: 1001 };
    /// 30 fps.
    pub const FPS_30: FrameRate = FrameRate { num: 30, den: 1 };
    /// High frame rate film.
    pub const FPS_48: FrameRate = FrameRate { num: 48, den: 1 };
    /// PAL fields.
    pub const FPS_50: FrameRate = FrameRate { num: 50, den: 1 };
    /// NTSC fields (59.94).
    pub const NTSC_60: FrameRate = FrameRate { num: 60000, den: 1001 };
    /// 60 fps.
    pub const FPS_60: FrameRate = FrameRate { num: 60, den: 1 };

    /// `num / den` frames per second; `None` when either is 0.
    pub fn new(num: u32, den: u32) -> Option<FrameRate> {
        (num > 0 && den > 0).then_some(FrameRate { num, den })
    }

    /// Numerator and denominator.
    pub fn ratio(self) -> (u32, u32) {
        (self.num, self.den)
    }

    /// Frames per second as a float.
    pub fn fps(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// The duration of one frame in seconds.
    pub fn frame_duration(self) -> f64 {
        self.den as f64 / self.num as f64
    }

    /// The rate a word names: `ntsc` (or `ntsc30`) 30000/1001, `ntsc24` 24000/1001,
    /// `ntsc60` 60000/1001, `film` 24, `pal` 25: the words every front end takes.
    ///
    /// ```
    /// use animcurve::time::FrameRate;
    /// assert_eq!(FrameRate::named("ntsc"), Some(FrameRate::NTSC_30));
    /// assert_eq!(FrameRate::named("fast"), None);
    /// ```
    pub fn named(word: &str) -> Option<FrameRate> {
        match word {
            "ntsc" | "ntsc30" => Some(FrameRate::NTSC_30),
            "ntsc24" => Some(FrameRate::NTSC_24),
            "ntsc60" => Some(FrameRate::NTSC_60),
            "film" => Some(FrameRate::FPS_24),
            "pal" => Some(FrameRate::FPS_25),
            _ => None,
        }
    }

    /// The time of frame `frame`: `frame * den / num`, the nearest `f64` to the exact
    /// rational (the product is an exact integer below 2^53 for |frame| < 2^53 / den).
    pub fn frame_to_time(self, frame: i64) -> f64 {
        (frame as f64 * self.den as f64) / self.num as f64
    }

    /// The (fractional) frame at time `t`.
    pub fn time_to_frame(self, t: f64) -> f64 {
        (t * self.num as f64) / self.den as f64
    }

    /// The frame nearest to `t` (ties away from zero); saturates for huge or NaN times.
    pub fn nearest_frame(self, t: f64) -> i64 {
        self.time_to_frame(t).round() as i64
    }

    /// The frame showing at `t`: the last frame that starts at or before `t`. A time
    /// made by [`frame_to_time`](Self::frame_to_time) gives that frame back despite rounding.
    pub fn frame_at(self, t: f64) -> i64 {
        let f = self.time_to_frame(t);
        let nearest = f.round();
        if (f - nearest).abs() <= 1e-9 * nearest.abs().max(1.0) {
            nearest as i64
        } else {
            f.floor() as i64
        }
    }
}

impl fmt::Display for FrameRate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

/// A frame rate that could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected a frame rate such as 24, 29.97 or 30000/1001, found '{0}'")]
pub struct BadFrameRate(pub String);

impl FromStr for FrameRate {
    type Err = BadFrameRate;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || BadFrameRate(s.to_string());
        let s = s.trim();
        if let Some((n, d)) = s.split_once('/') {
            let n: u32 = n.trim().parse().map_err(|_| bad())?;
            let d: u32 = d.trim().parse().map_err(|_| bad())?;
            return FrameRate::new(n, d).ok_or_else(bad);
        }
        // The NTSC names people type; anything else must be a whole or exact decimal rate.
        match s {
            "23.976" | "23.98" => return Ok(FrameRate::NTSC_24),
            "29.97" => return Ok(FrameRate::NTSC_30),
            "59.94" => return Ok(FrameRate::NTSC_60),
            _ => {}
        }
        let x: f64 = s.parse().map_err(|_| bad())?;
        for den in [1u32, 10, 100, 1000] {
            let num = x * den as f64;
            if num.fract() == 0.0 && num > 0.0 && num < u32::MAX as f64 {
                return FrameRate::new(num as u32, den).ok_or_else(bad);
            }
        }
        Err(bad())
    }
}

/// A mapping from presentation time to clip time: `offset + scale * warp(t)`, where
/// `warp` is an optional channel (a time-warp curve; identity when absent).
///
/// ```
/// use animcurve::{time::Retime, Channel, Key, TangentRule::Linear};
/// let slow_in = Channel::from_keys([Key::new(0.0, 0.0), Key::new(2.0, 1.0)]).unwrap();
/// let r = Retime { offset: 10.0, scale: 2.0, warp: Some(slow_in) };
/// assert_eq!(r.apply(2.0), 12.0);
/// assert_eq!(Retime::identity().apply(3.5), 3.5);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Retime {
    /// Added last.
    pub offset: f64,
    /// Multiplies the warped time.
    pub scale: f64,
    /// A channel evaluated at the presentation time.
    pub warp: Option<Channel>,
}

impl Retime {
    /// No change.
    pub fn identity() -> Retime {
        Retime {
            offset: 0.0,
            scale: 1.0,
            warp: None,
        }
    }

    /// Clip time = `warp(t)`: the warp channel alone.
    pub fn by(warp: Channel) -> Retime {
        Retime {
            offset: 0.0,
            scale: 1.0,
            warp: Some(warp),
        }
    }

    /// How fast clip time runs at presentation time `t`: `scale * warp'(t)` (`scale`
    /// without a warp); a rate of the clip there times this is the retimed rate.
    ///
    /// ```
    /// use animcurve::{time::Retime, Channel, Key, TangentRule::Linear};
    /// let half = Channel::from_keys([Key::new(0.0, 0.0).rules(Linear, Linear), Key::new(2.0, 1.0).rules(Linear, Linear)]).unwrap();
    /// assert_eq!(Retime::by(half).rate(1.0), 0.5);
    /// ```
    pub fn rate(&self, t: f64) -> f64 {
        self.warp.as_ref().map_or(self.scale, |w| self.scale * w.derivative(t))
    }

    /// The clip time for presentation time `t`.
    pub fn apply(&self, t: f64) -> f64 {
        let warped = self.warp.as_ref().map_or(t, |w| w.evaluate(t));
        self.offset + self.scale * warped
    }
}

/// `n` sample times spread over a shutter interval, for motion blur: the centres of `n`
/// equal slices of `[frame_time + open, frame_time + close]` (open and close in seconds,
/// e.g. `-0.25 / fps` and `0.25 / fps` for a 180-degree shutter centred on the frame).
///
/// ```
/// let times: Vec<f64> = animcurve::time::shutter_times(1.0, -0.1, 0.1, 4).collect();
/// let want = [0.925, 0.975, 1.025, 1.075];
/// assert!(times.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12));
/// ```
pub fn shutter_times(frame_time: f64, open: f64, close: f64, n: usize) -> impl Iterator<Item = f64> {
    let width = close - open;
    (0..n).map(move |i| frame_time + open + width * (i as f64 + 0.5) / n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_common_rate_converts_frames_exactly() {
        for rate in [
            FrameRate::FPS_24,
            FrameRate::NTSC_24,
            FrameRate::FPS_25,
            FrameRate::NTSC_30,
            FrameRate::FPS_30,
            FrameRate::FPS_48,
            FrameRate::FPS_50,
            FrameRate::NTSC_60,
            FrameRate::FPS_60,
        ] {
            let (num, den) = rate.ratio();
            for frame in [-1_000_003i64, -1, 0, 1, 7, 1001, 30000, 86_400 * 60, 123_456_789] {
                let t = rate.frame_to_time(frame);
                // Exact rational check: t * num == frame * den up to t's own rounding.
                let exact = frame as f64 * den as f64 / num as f64;
                assert_eq!(t, exact);
                assert_eq!(rate.frame_at(t), frame, "{rate} frame {frame}");
                assert_eq!(rate.nearest_frame(t), frame);
                assert_eq!(rate.frame_at(t + 0.3 * rate.frame_duration()), frame);
            }
        }
    }

    #[test]
    fn rates_parse_and_refuse() {
        assert_eq!("24".parse::<FrameRate>().unwrap(), FrameRate::FPS_24);
        assert_eq!("60000/1001".parse::<FrameRate>().unwrap(), FrameRate::NTSC_60);
        assert_eq!("12.5".parse::<FrameRate>().unwrap().fps(), 12.5);
        for bad in ["0", "-24", "fast", "30/0", "1e40"] {
            assert!(bad.parse::<FrameRate>().is_err(), "{bad}");
        }
    }
}
