//! Raw sampled channels: values at a fixed rate from a start time.
//!
//! A [`RawChannel`] is what motion capture and baking produce. Between samples it
//! interpolates by [`Interpolation`]; outside its samples it extrapolates through the
//! same time mapping as keyframe channels.
//!
//! ```
//! use animcurve::{Extrapolation, Interpolation, RawChannel};
//! let raw = RawChannel::new(1.0, 10.0, vec![0.0, 1.0, 4.0], Interpolation::Linear).unwrap()
//!     .with_extrapolation(Extrapolation::Constant, Extrapolation::Cycle);
//! assert_eq!(raw.end_time(), 1.2);
//! assert_eq!(raw.evaluate(1.1), 1.0);        // a sample, exactly
//! assert!((raw.evaluate(1.15) - 2.5).abs() < 1e-12);
//! assert_eq!(raw.evaluate(0.0), 0.0);        // constant before
//! ```

use crate::extrapolation::{evaluate_extrapolated, Ends, Extrapolation, KeyRange, Query};
use std::fmt;

/// How a raw channel reads between two samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Interpolation {
    /// Hold the earlier sample.
    Step,
    /// Straight line between the two samples.
    #[default]
    Linear,
    /// A cubic through the neighbouring samples (Catmull-Rom on the uniform grid).
    Smooth,
}

impl Interpolation {
    /// The word used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Step => "step",
            Interpolation::Linear => "linear",
            Interpolation::Smooth => "smooth",
        }
    }
}

impl fmt::Display for Interpolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a raw channel could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RawError {
    /// The rate is not a positive finite number.
    #[error("the sample rate must be a positive finite number of samples per second, found {0}")]
    BadRate(f64),
    /// The start time is not finite.
    #[error("the start time must be finite, found {0}")]
    BadStart(f64),
    /// A sample is NaN or infinite.
    #[error("sample {index} must be a finite number, found {found}")]
    BadSample {
        /// Which sample.
        index: usize,
        /// Its value.
        found: f64,
    },
}

/// Values at a fixed rate, sample `i` at `start + i * period`.
///
/// The period (seconds per sample) is what is stored, so sample times are exactly what a
/// file says (a BVH frame `f` at `f x Frame Time`); `rate()` is its reciprocal.
/// Invariants: `start` and `period` finite, `period > 0`, every value finite.
#[derive(Clone, Debug, PartialEq)]
pub struct RawChannel {
    start: f64,
    period: f64,
    rate: f64,
    values: Vec<f64>,
    interpolation: Interpolation,
    before: Extrapolation,
    after: Extrapolation,
    ends: Option<Ends>,
}

impl RawChannel {
    /// A raw channel at `rate` samples per second; refuses a bad rate, start or sample.
    pub fn new(start: f64, rate: f64, values: Vec<f64>, interpolation: Interpolation) -> Result<RawChannel, RawError> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(RawError::BadRate(rate));
        }
        RawChannel::with_period(start, 1.0 / rate, values, interpolation)
    }

    /// A raw channel with one sample every `period` seconds (a BVH's Frame Time).
    pub fn with_period(
        start: f64,
        period: f64,
        values: Vec<f64>,
        interpolation: Interpolation,
    ) -> Result<RawChannel, RawError> {
        let rate = 1.0 / period;
        if !(period.is_finite() && period > 0.0 && rate.is_finite()) {
            return Err(RawError::BadRate(rate));
        }
        if !start.is_finite() {
            return Err(RawError::BadStart(start));
        }
        if let Some((index, &found)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(RawError::BadSample { index, found });
        }
        let mut raw = RawChannel {
            start,
            period,
            rate,
            values,
            interpolation,
            before: Extrapolation::Constant,
            after: Extrapolation::Constant,
            ends: None,
        };
        raw.ends = raw.compute_ends();
        Ok(raw)
    }

    /// The same channel with the given extrapolation modes.
    pub fn with_extrapolation(mut self, before: Extrapolation, after: Extrapolation) -> RawChannel {
        self.before = before;
        self.after = after;
        self
    }

    /// Extrapolation before the first sample and after the last.
    pub fn extrapolation(&self) -> (Extrapolation, Extrapolation) {
        (self.before, self.after)
    }

    /// Time of sample 0.
    pub fn start(&self) -> f64 {
        self.start
    }

    /// Samples per second.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// Seconds per sample.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The samples.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// How it reads between samples.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Time of sample `i`.
    pub fn sample_time(&self, i: usize) -> f64 {
        self.start + i as f64 * self.period
    }

    /// Time of the last sample (the start when there are none).
    pub fn end_time(&self) -> f64 {
        self.sample_time(self.values.len().saturating_sub(1))
    }

    fn compute_ends(&self) -> Option<Ends> {
        let v = &self.values;
        let n = v.len();
        if n == 0 {
            return None;
        }
        let (slope_before, slope_after) = match (self.interpolation, n) {
            (Interpolation::Step, _) | (_, 1) => (0.0, 0.0),
            _ => ((v[1] - v[0]) * self.rate, (v[n - 1] - v[n - 2]) * self.rate),
        };
        Some(Ends::new(
            self.start,
            self.end_time(),
            v[0],
            v[n - 1],
            slope_before,
            slope_after,
        ))
    }

    /// The value at `t`: a sample's value at its time, interpolated between, extrapolated outside.
    pub fn evaluate(&self, t: f64) -> f64 {
        self.sample(t, Query::Value)
    }

    /// Any [`Query`] at `t`.
    pub fn sample(&self, t: f64, query: Query) -> f64 {
        evaluate_extrapolated(self, self.before, self.after, t, query, &mut ())
    }

    /// Where `local` falls: sample index `i` and fraction `u` in `[0, 1)`, snapped onto a
    /// sample when within 1e-9 of it (sample times are rounded; the snap keeps them exact).
    fn place(&self, local: f64) -> (usize, f64) {
        snap_to_sample(((local - self.start) * self.rate).max(0.0), self.values.len())
    }

    /// Catmull-Rom slope at sample `i`, in value per sample (what `smooth` interpolation uses).
    pub(crate) fn sample_slope(&self, i: usize) -> f64 {
        let v = &self.values;
        let n = v.len();
        match (i.checked_sub(1), (i + 1 < n).then_some(i + 1)) {
            (Some(p), Some(q)) => 0.5 * (v[q] - v[p]),
            (None, Some(q)) => v[q] - v[i],
            (Some(p), None) => v[i] - v[p],
            (None, None) => 0.0,
        }
    }

    /// Value (or slope per second) on the span from sample `i` to `i + 1` at fraction `u`.
    fn on_span(&self, i: usize, u: f64, derivative: bool) -> f64 {
        let v = &self.values;
        if i + 1 >= v.len() {
            return if derivative { 0.0 } else { v[i] };
        }
        let (p0, p1) = (v[i], v[i + 1]);
        match (self.interpolation, derivative) {
            (Interpolation::Step, false) => p0,
            (Interpolation::Step, true) => 0.0,
            (Interpolation::Linear, false) => p0 + u * (p1 - p0),
            (Interpolation::Linear, true) => (p1 - p0) * self.rate,
            (Interpolation::Smooth, d) => {
                let (m0, m1) = (self.sample_slope(i), self.sample_slope(i + 1));
                let (u2, u3) = (u * u, u * u * u);
                if d {
                    let s = (6.0 * u2 - 6.0 * u) * p0
                        + (3.0 * u2 - 4.0 * u + 1.0) * m0
                        + (-6.0 * u2 + 6.0 * u) * p1
                        + (3.0 * u2 - 2.0 * u) * m1;
                    s * self.rate
                } else {
                    (2.0 * u3 - 3.0 * u2 + 1.0) * p0
                        + (u3 - 2.0 * u2 + u) * m0
                        + (-2.0 * u3 + 3.0 * u2) * p1
                        + (u3 - u2) * m1
                }
            }
        }
    }
}

impl KeyRange for RawChannel {
    type Cursor = ();

    fn ends(&self) -> Option<Ends> {
        self.ends
    }

    fn in_range(&self, local: f64, query: Query, _: &mut ()) -> f64 {
        let (i, u) = self.place(local);
        let on_sample = u == 0.0;
        match query {
            Query::Value if on_sample => self.values[i],
            Query::ValueLeft if on_sample => match i.checked_sub(1) {
                Some(p) if self.interpolation == Interpolation::Step => self.values[p],
                _ => self.values[i],
            },
            Query::DerivativeLeft if on_sample && i > 0 => self.on_span(i - 1, 1.0, true),
            Query::Value | Query::ValueLeft => self.on_span(i, u, false),
            Query::Derivative | Query::DerivativeLeft => self.on_span(i, u, true),
        }
    }
}

/// A position `f >= 0` counted in samples, among `count >= 1` of them: the sample at or before
/// it and the fraction of the way to the next, snapped onto a sample within 1e-9 of it (sample
/// times are rounded; the snap keeps them exact). Shared by every sampled channel kind.
#[inline]
pub(crate) fn snap_to_sample(f: f64, count: usize) -> (usize, f64) {
    // Truncation rather than floor()/round(), which are library calls on baseline x86-64.
    let below = (f as usize).min(count - 1);
    let frac = f - below as f64;
    let snap = 1e-9 * (below as f64).max(1.0);
    if frac <= snap {
        (below, 0.0)
    } else if frac >= 1.0 - snap && below + 1 < count {
        (below + 1, 0.0)
    } else {
        (below, frac.min(1.0))
    }
}
