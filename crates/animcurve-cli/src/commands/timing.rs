//! Time control for `eval` and `bake`: frame ranges at exact rates (NTSC included),
//! retiming by a time-warp channel, and shutter sub-frames for motion blur.
//!
//! Rates are [`animcurve_io::rate::Rate`]s: a number as before, or an exact ratio (NTSC
//! included).

use std::path::{Path, PathBuf};

use animcurve::time::{shutter_times, Retime};
use animcurve::{AnyChannel, Channel};
use animcurve_io::rate::Rate;
use animcurve_io::table::Row;

use super::{load, message, Result};

/// The most rows one `eval` prints from `--frames` (times sub-frames).
const MOST_ROWS: i64 = 10_000_000;

/// The frames `A..B` (inclusive, whole numbers, `A <= B`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frames {
    first: i64,
    last: i64,
}

impl std::str::FromStr for Frames {
    type Err = String;
    fn from_str(text: &str) -> std::result::Result<Frames, String> {
        let bad =
            || format!("expected frames as FIRST..LAST, whole numbers with FIRST <= LAST (e.g. 0..48), found '{text}'");
        let (a, b) = text.trim().split_once("..").ok_or_else(bad)?;
        let (first, last): (i64, i64) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        );
        if first > last {
            return Err(bad());
        }
        Ok(Frames { first, last })
    }
}

/// The time flags `eval` takes besides `--times`.
#[derive(clap::Args, Debug, Default)]
pub struct TimeArgs {
    /// Evaluate frames FIRST..LAST (inclusive) at --fps, counted from the clip's start.
    #[arg(long, value_name = "FIRST..LAST", allow_hyphen_values = true)]
    frames: Option<Frames>,
    /// The frame rate for --frames and --shutter: a number (24, 29.97), a ratio
    /// (30000/1001) or ntsc, ntsc24, ntsc60, film, pal.
    #[arg(long, value_name = "RATE")]
    fps: Option<Rate>,
    /// Retime: evaluate each time t at WARP(t), WARP a channel of another file
    /// (FILE, its first channel, or FILE:CHANNEL by name or index); rows still print t
    /// and derivatives are multiplied by the warp's slope.
    #[arg(long, value_name = "WARP")]
    retime: Option<String>,
    /// Motion-blur samples: for each time, --subframes times spread over
    /// [t + OPEN, t + CLOSE], OPEN and CLOSE in frames of --fps (e.g. -0.25,0.25 for a
    /// 180-degree shutter centred on the frame); each sample is its own row.
    #[arg(long, value_name = "OPEN,CLOSE", allow_hyphen_values = true)]
    shutter: Option<String>,
    /// How many samples --shutter takes per time (default 4).
    #[arg(long, value_name = "N")]
    subframes: Option<usize>,
}

impl TimeArgs {
    /// The times `--frames` asks for (after the clip's start), if given.
    pub fn frame_times(&self, start: f64) -> Result<Option<Vec<f64>>> {
        let Some(frames) = self.frames else { return Ok(None) };
        let rate = self
            .fps
            .ok_or_else(|| message("--frames counts frames: give their rate with --fps (e.g. --fps 30000/1001)"))?;
        // (Saturating: the far ends of i64 must be refused, not overflow.)
        let count = frames.last.saturating_sub(frames.first).saturating_add(1);
        let per = self.subframes.unwrap_or(1).max(1) as i64;
        if count.saturating_mul(per) > MOST_ROWS {
            return Err(message(format!(
                "--frames {}..{} asks for {count} frames{}; at most {MOST_ROWS} rows are printed at once",
                frames.first,
                frames.last,
                if per > 1 {
                    format!(" of {per} sub-frames each")
                } else {
                    String::new()
                }
            )));
        }
        Ok(Some(
            (frames.first..=frames.last)
                .map(|f| rate.frame_time(start, f))
                .collect(),
        ))
    }

    /// The rows for `times`: each time, or its shutter samples, evaluated where the warp
    /// sends it.
    pub fn rows(&self, times: &[f64]) -> Result<Vec<Row>> {
        let samples = self.shutter_samples(times)?;
        let Some(spec) = &self.retime else {
            return Ok(Row::at_times(&samples));
        };
        let retime = Retime::by(warp_channel(spec)?);
        Ok(samples
            .iter()
            .map(|&t| Row {
                label: t,
                time: retime.apply(t),
                rate: retime.rate(t),
            })
            .collect())
    }

    fn shutter_samples(&self, times: &[f64]) -> Result<Vec<f64>> {
        let Some(spec) = &self.shutter else {
            if self.subframes.is_some() {
                return Err(message(
                    "--subframes spreads samples over a shutter: give it with --shutter OPEN,CLOSE",
                ));
            }
            return Ok(times.to_vec());
        };
        let rate = self
            .fps
            .ok_or_else(|| message("--shutter is in frames: give their rate with --fps"))?;
        let bad = || {
            message(format!(
                "--shutter: expected OPEN,CLOSE in frames with OPEN <= CLOSE (e.g. -0.25,0.25), found '{spec}'"
            ))
        };
        let (a, b) = spec.split_once(',').ok_or_else(bad)?;
        let (open, close): (f64, f64) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        );
        if !(open.is_finite() && close.is_finite() && open <= close) {
            return Err(bad());
        }
        let n = self.subframes.unwrap_or(4);
        if n == 0 || (times.len() as i64).saturating_mul(n as i64) > MOST_ROWS {
            return Err(message(format!(
                "--subframes {n}: expected 1 or more, with at most {MOST_ROWS} rows in all ({} times)",
                times.len()
            )));
        }
        let frame = 1.0 / rate.fps();
        Ok(times
            .iter()
            .flat_map(|&t| shutter_times(t, open * frame, close * frame, n))
            .collect())
    }
}

/// The warp channel `FILE` (its first channel) or `FILE:CHANNEL` names: a keyframe
/// channel, as [`Retime`] takes.
fn warp_channel(spec: &str) -> Result<Channel> {
    // A path may hold a colon (C:\...); a channel follows the last one when the part
    // before it is a file.
    let (path, channel) = match spec.rsplit_once(':') {
        Some((p, c)) if Path::new(p).is_file() => (PathBuf::from(p), Some(c)),
        _ => (PathBuf::from(spec), None),
    };
    let clip = load(&path)?;
    let index = match channel {
        None => 0,
        Some(c) => c
            .parse::<usize>()
            .ok()
            .or_else(|| clip.index_of(c))
            .ok_or_else(|| message(format!("--retime {spec}: {} has no channel '{c}'", path.display())))?,
    };
    match clip.channel(index) {
        Some(AnyChannel::Keyframe(c)) => Ok(c.clone()),
        Some(_) => Err(message(format!(
            "--retime {spec}: channel {index} of {} is not a keyframe channel (a warp is keys and tangents)",
            path.display()
        ))),
        None => Err(message(format!(
            "--retime {spec}: {} has no channel {index}",
            path.display()
        ))),
    }
}
