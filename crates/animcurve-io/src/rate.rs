//! Frame rates as the front ends take them (the CLI's `--fps` / `--rate`, Python's
//! `fps=`): a number of frames per second (`24`, `12.5`, `29.97`: frame `f` at
//! `f / rate`), or an exact ratio (`30000/1001`, or a word [`FrameRate::named`] knows:
//! `ntsc`, `ntsc24`, `ntsc60`, `film`, `pal`): frame `f` at `f * den / num`, the nearest
//! double to the exact rational.
//!
//! ```
//! use animcurve_io::rate::Rate;
//! let ntsc: Rate = "ntsc".parse().unwrap();
//! assert_eq!(ntsc.frame_time(0.0, 30), 1.001);
//! assert_eq!("24".parse::<Rate>().unwrap().frame_time(1.0, 12), 1.5);
//! assert!("fast".parse::<Rate>().is_err());
//! ```

use animcurve::time::FrameRate;

/// A frame rate as a front end takes it (see the module notes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rate {
    fps: f64,
    exact: Option<FrameRate>,
}

impl Rate {
    /// A plain rate of `fps` frames per second (frame `f` at `f / fps`), refused unless
    /// it is a finite number above 0.
    pub fn from_fps(fps: f64) -> std::result::Result<Rate, animcurve::fit::BadArgument> {
        animcurve::fit::check_rate(fps)?;
        Ok(Rate { fps, exact: None })
    }

    /// Frames per second.
    pub fn fps(self) -> f64 {
        self.fps
    }

    /// The time of frame `f` after `start`.
    pub fn frame_time(self, start: f64, f: i64) -> f64 {
        match self.exact {
            Some(r) => start + r.frame_to_time(f),
            None => start + f as f64 / self.fps,
        }
    }

    /// How the rate is written back (the ratio for exact rates).
    pub fn label(self) -> String {
        match self.exact {
            Some(r) => r.to_string(),
            None => animcurve::format_f64(self.fps),
        }
    }
}

impl std::str::FromStr for Rate {
    type Err = String;
    fn from_str(text: &str) -> std::result::Result<Rate, String> {
        let word = text.trim();
        let named = match FrameRate::named(word) {
            Some(r) => Some(r),
            None if word.contains('/') => Some(word.parse::<FrameRate>().map_err(|e| e.to_string())?),
            None => None,
        };
        if let Some(r) = named {
            return Ok(Rate {
                fps: r.fps(),
                exact: Some(r),
            });
        }
        let fps: f64 = word.parse().map_err(|_| {
            format!("expected a frame rate (a number such as 24 or 29.97, a ratio such as 30000/1001, or ntsc, ntsc24, ntsc60, film, pal), found '{word}'")
        })?;
        Rate::from_fps(fps).map_err(|e| e.message())
    }
}
