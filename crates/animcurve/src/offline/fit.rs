//! Curve fitting: sampled data (motion capture, bakes) to keyframes under a tolerance.
//!
//! [`fit`] turns samples into a keyframe [`Channel`] whose value at every sample time is
//! within `tolerance` of the sample (maximum absolute error, in the channel's units),
//! with as few keys as the method finds:
//!
//! 1. **Jumps.** A step between two samples that stands far above its neighbours' steps
//!    (and above the tolerance) is a true discontinuity: it becomes a `step` key, not a
//!    cluster of keys. The data is split there into smooth segments.
//! 2. **Spans.** Each segment is covered by cubic Hermite spans, greedily: from the last
//!    key, the farthest end sample whose span fits within the tolerance (doubling, then
//!    bisection). The first span of a segment fits both ends (value and slope, four
//!    unknowns); later spans keep the previous key's value (the curve stays continuous)
//!    and fit their start slope, end value and end slope by least squares, so a key's
//!    incoming and outgoing tangents may differ slightly. A flat-enough segment is one key.
//! 3. **Guarantee.** The channel is evaluated at every sample through the real evaluator;
//!    wherever the error exceeds the tolerance a key is inserted at the worst sample,
//!    until every sample is within it (at worst every sample is a key).
//!
//! The output is deterministic. Keys carry `fixed` tangents (the fitted slopes).
//!
//! ```
//! use animcurve::fit::fit;
//! // A cubic needs exactly two keys.
//! let times: Vec<f64> = (0..100).map(|i| i as f64 / 30.0).collect();
//! let values: Vec<f64> = times.iter().map(|t| 0.5 * t * t * t - t + 2.0).collect();
//! let (channel, report) = fit(&times, &values, 1e-6).unwrap();
//! assert_eq!(channel.len(), 2);
//! assert!(report.max_error <= 1e-6);
//! ```

use crate::channel::Channel;
use crate::key::{Key, TangentRule};

/// What a fit achieved.
#[derive(Clone, Debug, PartialEq)]
pub struct FitReport {
    /// Samples in.
    pub samples: usize,
    /// Keys out.
    pub keys: usize,
    /// Discontinuities kept as step keys.
    pub jumps: usize,
    /// The largest absolute error over every sample.
    pub max_error: f64,
    /// The time of that sample.
    pub worst_time: f64,
    /// The tolerance asked for.
    pub tolerance: f64,
}

/// A clip's fit in sum: what `fit` prints and a batch report holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FitTotals {
    /// Samples in, over every channel.
    pub samples: usize,
    /// Keys out, over every channel.
    pub keys: usize,
    /// The most samples one channel had (the clip's frames).
    pub frames: usize,
    /// The channel whose error came nearest its tolerance (its index), if any.
    pub worst: Option<usize>,
}

impl FitReport {
    /// The totals of a clip's reports (one per channel, in channel order).
    ///
    /// ```
    /// use animcurve::fit::FitReport;
    /// let r = |samples, keys, max_error, tolerance| FitReport { samples, keys, jumps: 0, max_error, worst_time: 0.0, tolerance };
    /// let t = FitReport::totals(&[r(10, 2, 0.05, 0.1), r(8, 3, 0.009, 0.01)]);
    /// assert_eq!((t.samples, t.keys, t.frames, t.worst), (18, 5, 10, Some(1)));
    /// ```
    pub fn totals(reports: &[FitReport]) -> FitTotals {
        let ratio = |r: &FitReport| r.max_error / r.tolerance.max(1e-300);
        FitTotals {
            samples: reports.iter().map(|r| r.samples).sum(),
            keys: reports.iter().map(|r| r.keys).sum(),
            frames: reports.iter().map(|r| r.samples).max().unwrap_or(0),
            worst: (0..reports.len()).max_by(|&a, &b| ratio(&reports[a]).total_cmp(&ratio(&reports[b]))),
        }
    }

    /// Keys as a percentage of samples.
    pub fn key_percent(&self) -> f64 {
        if self.samples == 0 {
            0.0
        } else {
            100.0 * self.keys as f64 / self.samples as f64
        }
    }
}

/// Why a fit was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The tolerance is negative, NaN or infinite.
    #[error("the tolerance must be a finite number >= 0, found {0}")]
    BadTolerance(f64),
    /// Times and values differ in length.
    #[error("{times} times but {values} values")]
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of values.
        values: usize,
    },
    /// A time or value is not finite, or times do not increase.
    #[error("sample {index}: {what}")]
    BadSample {
        /// Which sample.
        index: usize,
        /// What is wrong.
        what: String,
    },
    /// Resampling the channel at the given period would take too many samples.
    #[error(transparent)]
    TooManySamples(#[from] crate::limits::TooManySamples),
}

/// Hermite basis at `u`: (h00, h10, h01, h11), the slope terms still to be scaled by D.
#[inline]
fn basis(u: f64) -> [f64; 4] {
    let (u2, u3) = (u * u, u * u * u);
    [
        2.0 * u3 - 3.0 * u2 + 1.0,
        u3 - 2.0 * u2 + u,
        -2.0 * u3 + 3.0 * u2,
        u3 - u2,
    ]
}

/// Solve a small dense system by Gaussian elimination with partial pivoting.
fn solve<const N: usize>(mut a: [[f64; N]; N], mut b: [f64; N]) -> Option<[f64; N]> {
    for col in 0..N {
        let pivot = (col..N).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = a[col];
        for row in col + 1..N {
            let f = a[row][col] / pivot_row[col];
            for (x, p) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; N];
    for row in (0..N).rev() {
        let s: f64 = (row + 1..N).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// A fitted span from sample `a` to sample `b`: end values and slopes.
#[derive(Clone, Copy, Debug)]
struct SpanFit {
    p0: f64,
    v0: f64,
    p1: f64,
    v1: f64,
}

struct Segment<'a> {
    t: &'a [f64],
    y: &'a [f64],
}

impl Segment<'_> {
    /// The slope of the data at sample `i`, from its neighbours (for fallbacks).
    fn data_slope(&self, i: usize, lo: usize, hi: usize) -> f64 {
        let (p, q) = (i.saturating_sub(1).max(lo), (i + 1).min(hi));
        if q > p {
            (self.y[q] - self.y[p]) / (self.t[q] - self.t[p])
        } else {
            0.0
        }
    }

    /// Least-squares span over samples `a..=b`; `start` fixes the start value when given
    /// (the previous key's), leaving the start slope, end value and end slope free.
    fn fit_span(&self, a: usize, b: usize, start: Option<f64>) -> SpanFit {
        let (t0, d) = (self.t[a], self.t[b] - self.t[a]);
        let fallback = |p0: f64| SpanFit {
            p0,
            v0: (self.y[b] - p0) / d,
            p1: self.y[b],
            v1: (self.y[b] - p0) / d,
        };
        match start {
            Some(p0) => {
                if b - a < 3 {
                    return fallback(p0);
                }
                let mut m = [[0.0; 3]; 3];
                let mut r = [0.0; 3];
                for i in a..=b {
                    let h = basis((self.t[i] - t0) / d);
                    let g = [h[1] * d, h[2], h[3] * d];
                    let target = self.y[i] - h[0] * p0;
                    for (j, gj) in g.iter().enumerate() {
                        for (k, gk) in g.iter().enumerate() {
                            m[j][k] += gj * gk;
                        }
                        r[j] += gj * target;
                    }
                }
                match solve(m, r) {
                    Some([v0, p1, v1]) => SpanFit { p0, v0, p1, v1 },
                    None => fallback(p0),
                }
            }
            None => {
                if b - a < 3 {
                    return fallback(self.y[a]);
                }
                let mut m = [[0.0; 4]; 4];
                let mut r = [0.0; 4];
                for i in a..=b {
                    let h = basis((self.t[i] - t0) / d);
                    let g = [h[0], h[1] * d, h[2], h[3] * d];
                    for (j, gj) in g.iter().enumerate() {
                        for (k, gk) in g.iter().enumerate() {
                            m[j][k] += gj * gk;
                        }
                        r[j] += gj * self.y[i];
                    }
                }
                match solve(m, r) {
                    Some([p0, v0, p1, v1]) => SpanFit { p0, v0, p1, v1 },
                    None => fallback(self.y[a]),
                }
            }
        }
    }

    /// The largest error of a span over samples `a..=b`.
    fn span_error(&self, a: usize, b: usize, s: &SpanFit) -> f64 {
        let (t0, d) = (self.t[a], self.t[b] - self.t[a]);
        (a..=b)
            .map(|i| {
                let h = basis((self.t[i] - t0) / d);
                (h[0] * s.p0 + h[1] * d * s.v0 + h[2] * s.p1 + h[3] * d * s.v1 - self.y[i]).abs()
            })
            .fold(0.0, f64::max)
    }

    /// Keys covering samples `lo..=hi` within `tol` (by the fitting model).
    fn keys(&self, lo: usize, hi: usize, tol: f64) -> Vec<Key> {
        let (min, max) = self.y[lo..=hi]
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        if max - min <= 2.0 * tol || lo == hi {
            let mid = 0.5 * (min + max);
            return vec![Key::fixed(self.t[lo], mid, 0.0, 0.0)];
        }
        let mut keys: Vec<Key> = Vec::new();
        let mut a = lo;
        let mut start: Option<f64> = None;
        while a < hi {
            let fits = |b: usize| {
                let s = self.fit_span(a, b, start);
                (self.span_error(a, b, &s) <= tol).then_some(s)
            };
            // One sample ahead always fits (the straight line to it), so this always
            // advances. Then the smallest span that determines its unknowns (four samples
            // for a free start, four for a fixed one: three unknowns), doubling, bisection.
            let mut good = a + 1;
            let mut good_fit = self.fit_span(a, a + 1, start);
            if a + 3 <= hi {
                if let Some(s) = fits(a + 3) {
                    good = a + 3;
                    good_fit = s;
                }
            }
            let mut step = 1;
            let mut bad = None;
            while good < hi {
                let probe = (good + step).min(hi);
                match fits(probe) {
                    Some(s) => {
                        good = probe;
                        good_fit = s;
                        step *= 2;
                    }
                    None => {
                        bad = Some(probe);
                        break;
                    }
                }
            }
            if let Some(mut bad) = bad {
                while bad - good > 1 {
                    let mid = good + (bad - good) / 2;
                    match fits(mid) {
                        Some(s) => {
                            good = mid;
                            good_fit = s;
                        }
                        None => bad = mid,
                    }
                }
            }
            match keys.last_mut() {
                // The start key's outgoing slope is this span's; its incoming one the last span's.
                Some(last) => last.tangent_out = good_fit.v0,
                None => keys.push(Key::fixed(self.t[a], good_fit.p0, good_fit.v0, good_fit.v0)),
            }
            keys.push(Key::fixed(self.t[good], good_fit.p1, good_fit.v1, good_fit.v1));
            start = Some(good_fit.p1);
            a = good;
        }
        keys
    }
}

/// Indices `i` where the data jumps between samples `i` and `i + 1`.
fn find_jumps(y: &[f64], tol: f64) -> Vec<usize> {
    let d: Vec<f64> = y.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    (0..d.len())
        .filter(|&i| {
            let neighbours = [i.checked_sub(1).map(|j| d[j]), d.get(i + 1).copied()];
            let around = neighbours.iter().flatten().fold(0.0f64, |m, &x| m.max(x));
            let has_neighbour = neighbours.iter().any(Option::is_some);
            d[i] > 4.0 * tol && has_neighbour && d[i] > 8.0 * around
        })
        .collect()
}

/// Fit samples `(times[i], values[i])` (times increasing) with a maximum error of `tolerance`.
pub fn fit(times: &[f64], values: &[f64], tolerance: f64) -> Result<(Channel, FitReport), FitError> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(FitError::BadTolerance(tolerance));
    }
    if times.len() != values.len() {
        return Err(FitError::LengthMismatch {
            times: times.len(),
            values: values.len(),
        });
    }
    for (i, (&t, &v)) in times.iter().zip(values).enumerate() {
        if !t.is_finite() || !v.is_finite() {
            return Err(FitError::BadSample {
                index: i,
                what: format!("time {t} and value {v} must be finite"),
            });
        }
        if i > 0 && t <= times[i - 1] {
            return Err(FitError::BadSample {
                index: i,
                what: format!("time {t} does not come after {}", times[i - 1]),
            });
        }
    }
    let n = times.len();
    if n == 0 {
        return Ok((
            Channel::new(),
            FitReport {
                samples: 0,
                keys: 0,
                jumps: 0,
                max_error: 0.0,
                worst_time: 0.0,
                tolerance,
            },
        ));
    }
    let seg = Segment { t: times, y: values };
    // A hair inside the tolerance, so the verification below rarely has anything to mend.
    let inner = tolerance * (1.0 - 1e-9);
    let jumps = find_jumps(values, tolerance);
    let mut keys: Vec<Key> = Vec::new();
    let mut lo = 0;
    for &j in jumps.iter().chain([&(n - 1)]) {
        let mut part = seg.keys(lo, j, inner);
        if j + 1 < n {
            // The segment's last key (at its end, or its only key for a flat segment)
            // holds until the next segment starts: a jump.
            if let Some(last) = part.last_mut() {
                last.rule_out = TangentRule::Step;
                last.tangent_out = 0.0;
            }
        }
        keys.extend(part);
        lo = j + 1;
    }
    let mut channel = Channel::from_keys(keys).map_err(|e| FitError::BadSample {
        index: 0,
        what: e.to_string(),
    })?;
    // The guarantee: mend until every sample is within the tolerance.
    loop {
        let (worst, err) = (0..n)
            .map(|i| (i, (channel.evaluate(times[i]) - values[i]).abs()))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        if err <= tolerance {
            let report = FitReport {
                samples: n,
                keys: channel.len(),
                jumps: jumps.len(),
                max_error: err,
                worst_time: times[worst],
                tolerance,
            };
            return Ok((channel, report));
        }
        let slope = seg.data_slope(worst, 0, n - 1);
        let key = Key::fixed(times[worst], values[worst], slope, slope);
        match channel.keys().iter().position(|k| k.time == times[worst]) {
            Some(i) => {
                let _ = channel.set_value(i, values[worst]);
            }
            None => {
                let _ = channel.insert_key(key);
            }
        }
    }
}

/// The tolerance for a channel by its name: channels whose name ends in `rotation` (BVH's
/// `Xrotation`, ...) take `rotation` (`tolerance` when not given), a rotation vector's
/// components (`joint.rotvec.x`, [`crate::rig::ROTATION_VECTOR_SUFFIXES`]) that angle over
/// sqrt(3), so the rotation they make is within it, every other channel `tolerance`.
/// Every front end (CLI, Python) picks tolerances through this, so they agree.
///
/// ```
/// let pick = animcurve::fit::tolerance_by_name(0.5, Some(0.03));
/// assert_eq!((pick("Hips.Zrotation"), pick("Hips.Xposition")), (0.03, 0.5));
/// assert!((pick("Hips.rotvec.y") - 0.03 / 3f64.sqrt()).abs() < 1e-18);
/// ```
pub fn tolerance_by_name(tolerance: f64, rotation: Option<f64>) -> impl Fn(&str) -> f64 + Sync + Copy {
    let rotation = rotation.unwrap_or(tolerance);
    move |name: &str| {
        if name.ends_with("rotation") {
            rotation
        } else if crate::rig::is_rotation_vector_component(name) {
            rotation / 3f64.sqrt()
        } else {
            tolerance
        }
    }
}

/// An accuracy argument that cannot work, named as the library calls it (`tolerance`,
/// `rotation_tolerance`, `rate`); each front end spells the name its own way (`--rate`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BadArgument {
    /// The argument's name.
    pub name: &'static str,
    /// What it must be.
    pub expected: &'static str,
    /// What it was.
    pub found: f64,
}

impl BadArgument {
    /// The message after the argument's name: `expected ..., found ...`.
    pub fn message(&self) -> String {
        format!("expected {}, found {}", self.expected, crate::format_f64(self.found))
    }
}

/// Check the arguments that fitting and compressing a clip share: tolerances finite and
/// `>= 0`, a sample rate (per second) finite and `> 0` whose period `1 / rate` is finite.
pub fn check_accuracy(tolerance: f64, rotation_tolerance: Option<f64>, rate: f64) -> Result<(), BadArgument> {
    for (name, v) in [
        ("tolerance", Some(tolerance)),
        ("rotation_tolerance", rotation_tolerance),
    ] {
        if let Some(found) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(BadArgument {
                name,
                expected: "a finite tolerance >= 0",
                found,
            });
        }
    }
    check_rate(rate)
}

/// Check a sample rate in frames per second (fitting, compressing, baking).
pub fn check_rate(rate: f64) -> Result<(), BadArgument> {
    if !(rate.is_finite() && rate > 0.0 && (1.0 / rate).is_finite()) {
        return Err(BadArgument {
            name: "rate",
            expected: "frames per second, a finite number > 0",
            found: rate,
        });
    }
    Ok(())
}

/// Fit channel `index` of `clip` under `tolerance`: a raw or compressed channel from its
/// samples, any other kind sampled every `period` seconds over its key range (or the
/// clip's range).
pub fn fit_channel(
    clip: &crate::Clip,
    index: usize,
    tolerance: f64,
    period: f64,
) -> Result<(Channel, FitReport), FitError> {
    let (times, values): (Vec<f64>, Vec<f64>) = match &clip.channels()[index] {
        crate::AnyChannel::Raw(r) => (0..r.len()).map(|k| (r.sample_time(k), r.values()[k])).unzip(),
        crate::AnyChannel::Compressed(c) => {
            let (start, step) = c.timing();
            (0..c.len())
                .map(|k| (start + k as f64 * step, c.sample_value(k)))
                .unzip()
        }
        other => {
            let (a, b) = other.key_range().unwrap_or(clip.range());
            let count = crate::limits::samples_over(b - a, period)?;
            (0..count)
                .map(|k| a + k as f64 * period)
                .map(|t| (t, other.evaluate(t)))
                .unzip()
        }
    };
    fit(&times, &values, tolerance)
}

/// Fit every channel of a clip in parallel: raw channels from their samples, other kinds
/// sampled every `period` seconds over their key range (or the clip's range).
/// `tolerance_for(name)` gives each channel's tolerance. Returns the fitted clip (same
/// names, order and range; constant extrapolation) and one report per channel.
pub fn fit_clip(
    clip: &crate::Clip,
    tolerance_for: impl Fn(&str) -> f64 + Sync,
    period: f64,
    progress: impl Fn(usize) + Sync,
) -> Result<(crate::Clip, Vec<FitReport>), super::ChannelFailure<FitError>> {
    use rayon::prelude::*;
    let results: Vec<Result<(Channel, FitReport), super::ChannelFailure<FitError>>> = clip
        .names()
        .par_iter()
        .enumerate()
        .map(|(i, name)| {
            let out =
                fit_channel(clip, i, tolerance_for(name), period).map_err(|e| super::ChannelFailure::new(name, e));
            progress(i);
            out
        })
        .collect();
    let mut fitted = crate::Clip::new(clip.range());
    let mut reports = Vec::with_capacity(results.len());
    for (name, r) in clip.names().iter().zip(results) {
        let (ch, report) = r?;
        // Names come from a clip, so they are unique.
        let _ = fitted.push(name.clone(), ch);
        reports.push(report);
    }
    // Rotation tracks are fitted by their own measure (fit_rotation_tracks); kept here.
    for (name, track) in clip.rotation_names().iter().zip(clip.rotations()) {
        let _ = fitted.push_rotation(name.clone(), track.clone());
    }
    fitted.keep_markers_of(clip);
    Ok((fitted, reports))
}

/// Fit every rotation track of `clip` in parallel to its own keys (the samples) with
/// [`crate::rotation::fit_rotations`]: every key within `tolerance` radians of the fitted
/// track, guaranteed. Returns the clip with each track replaced by its fit (scalar
/// channels as they were) and one report per track.
pub fn fit_rotation_tracks(
    clip: &crate::Clip,
    tolerance: f64,
    how: crate::rotation::RotationInterpolation,
    progress: impl Fn(usize) + Sync,
) -> Result<(crate::Clip, Vec<crate::rotation::RotationFitReport>), super::ChannelFailure<crate::rotation::RotationError>>
{
    use rayon::prelude::*;
    let fits: Vec<_> = clip
        .rotations()
        .par_iter()
        .enumerate()
        .map(|(i, track)| {
            let out = crate::rotation::fit_rotations(track.times(), track.values(), tolerance, how)
                .map_err(|e| super::ChannelFailure::new(&clip.rotation_names()[i], e));
            progress(i);
            out
        })
        .collect();
    let mut fitted = clip.clone();
    let mut reports = Vec::with_capacity(fits.len());
    for (i, fit) in fits.into_iter().enumerate() {
        let (track, report) = fit?;
        let (before, after) = clip.rotations()[i].extrapolation();
        fitted.replace_rotation(i, track.with_extrapolation(before, after));
        reports.push(report);
    }
    Ok((fitted, reports))
}
