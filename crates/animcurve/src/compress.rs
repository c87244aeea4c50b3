//! Compression of raw sampled channels under a user tolerance.
//!
//! Every method is real and the per-channel choice is automatic: [`compress`] encodes a
//! channel with each method that can meet `tolerance` (maximum absolute error over every
//! sample, in the channel's units), decodes each result, and keeps the smallest that
//! verifiably meets it:
//!
//! | method | stores | error |
//! |---|---|---|
//! | `constant` | one value | half the range |
//! | `quantize16` | 16 bits a sample over the channel's min..max | half a step |
//! | `fixed` | the fewest bits a sample for min..max that meet the tolerance | half a step |
//! | `delta` | the first value, then quantized differences (error fed back, no drift) | half a step |
//! | `resampled` | every k-th sample (a lower frame rate) in fixed point, cubic in between | verified |
//! | `resampled delta` | the same kept samples as quantized differences (error fed back) | verified |
//! | `raw32` / `raw64` | the samples as `f32` / `f64` (when nothing smaller meets it) | f32 rounding / 0 |
//!
//! Decoding is exact to the stated bound: the chooser measured it on every sample.
//!
//! ```
//! use animcurve::compress::compress;
//! let values: Vec<f64> = (0..240).map(|i| (i as f64 * 0.05).sin() * 90.0).collect();
//! let c = compress(0.0, 1.0 / 120.0, &values, 0.01).unwrap();
//! assert!(c.report().max_error <= 0.01);
//! assert!(c.report().ratio() > 2.5, "{} bytes for {} f32 bytes", c.bytes(), 4 * values.len());
//! for (i, v) in values.iter().enumerate() {
//!     assert!((c.sample_value(i) - v).abs() <= 0.01);
//! }
//! ```

use crate::extrapolation::{evaluate_extrapolated, Ends, Extrapolation, KeyRange, Query};
use std::fmt;

/// How a compressed channel stores its samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// One value for every sample.
    Constant,
    /// 16-bit fixed point over min..max.
    Quantize16,
    /// Fixed point with `bits` a sample over min..max.
    Fixed {
        /// Bits a sample (1 to 32).
        bits: u8,
    },
    /// Quantized differences, `bits` each (signed), step `2 x tolerance`.
    Delta {
        /// Bits a difference.
        bits: u8,
    },
    /// Every `stride`-th sample (and the last) in fixed point; cubic in between.
    Resampled {
        /// Keep one sample in `stride`.
        stride: u16,
        /// Bits a kept sample.
        bits: u8,
    },
    /// Every `stride`-th sample (and the last), delta-coded with the error fed back; cubic in between.
    ResampledDelta {
        /// Keep one sample in `stride`.
        stride: u16,
        /// Bits a difference (signed).
        bits: u8,
    },
    /// The samples as `f32`.
    Raw32,
    /// The samples as `f64`.
    Raw64,
}

impl Method {
    /// A stable code for the file format (docs/compressed-format.md).
    pub fn code(self) -> u8 {
        match self {
            Method::Constant => 0,
            Method::Quantize16 => 1,
            Method::Fixed { .. } => 2,
            Method::Delta { .. } => 3,
            Method::Resampled { .. } => 4,
            Method::Raw32 => 5,
            Method::Raw64 => 6,
            Method::ResampledDelta { .. } => 7,
        }
    }

    /// The method from its code and parameters (`None` for an unknown code, or for
    /// parameters the method does not use set to anything but what `params` writes, so a
    /// file reads and writes back byte for byte).
    pub fn from_code(code: u8, stride: u16, bits: u8) -> Option<Method> {
        let bits_ok = (1..=32).contains(&bits);
        let method = match code {
            0 => Method::Constant,
            1 => Method::Quantize16,
            2 if bits_ok => Method::Fixed { bits },
            3 if bits_ok => Method::Delta { bits },
            4 if bits_ok && stride >= 2 => Method::Resampled { stride, bits },
            5 => Method::Raw32,
            6 => Method::Raw64,
            7 if bits_ok && stride >= 2 => Method::ResampledDelta { stride, bits },
            _ => return None,
        };
        (method.params() == (stride, bits)).then_some(method)
    }

    /// `(stride, bits)` as stored in the file (0 where unused).
    pub fn params(self) -> (u16, u8) {
        match self {
            Method::Fixed { bits } | Method::Delta { bits } => (0, bits),
            Method::Resampled { stride, bits } | Method::ResampledDelta { stride, bits } => (stride, bits),
            Method::Quantize16 => (0, 16),
            _ => (0, 0),
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::Constant => write!(f, "constant"),
            Method::Quantize16 => write!(f, "quantize16"),
            Method::Fixed { bits } => write!(f, "fixed {bits}-bit"),
            Method::Delta { bits } => write!(f, "delta {bits}-bit"),
            Method::Resampled { stride, bits } => write!(f, "resampled 1/{stride} {bits}-bit"),
            Method::ResampledDelta { stride, bits } => write!(f, "resampled 1/{stride} delta {bits}-bit"),
            Method::Raw32 => write!(f, "raw32"),
            Method::Raw64 => write!(f, "raw64"),
        }
    }
}

/// What compression achieved on one channel.
#[derive(Clone, Debug, PartialEq)]
pub struct CompressionReport {
    /// The method chosen.
    pub method: Method,
    /// Bytes stored (header and data).
    pub bytes: usize,
    /// Bytes of the same samples as `f32`.
    pub raw_f32_bytes: usize,
    /// The largest error over every sample.
    pub max_error: f64,
    /// The sample index of that error.
    pub worst_sample: usize,
}

impl CompressionReport {
    /// `raw_f32_bytes / bytes`.
    pub fn ratio(&self) -> f64 {
        self.raw_f32_bytes as f64 / self.bytes.max(1) as f64
    }
}

/// Why compression was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompressError {
    /// Tolerance not a finite number >= 0.
    #[error("the tolerance must be a finite number >= 0, found {0}")]
    BadTolerance(f64),
    /// Start or period not finite, or period not positive.
    #[error("the start must be finite and the period positive, found start {start}, period {period}")]
    BadTiming {
        /// Start time.
        start: f64,
        /// Seconds per sample.
        period: f64,
    },
    /// A sample is not finite.
    #[error("sample {0} is not a finite number")]
    BadSample(usize),
    /// Stored data that does not describe a channel (when reading a file).
    #[error("{0}")]
    Corrupt(String),
}

/// Bytes a channel's header takes in the file format besides its name (see docs).
pub const HEADER_BYTES: usize = 8 + 8 + 4 + 1 + 1 + 1 + 2 + 1 + 8 + 8 + 4;

/// Fixed-width little-endian bit packing.
fn pack(values: impl Iterator<Item = u64>, bits: u8, count: usize) -> Vec<u8> {
    let mut out = vec![0u8; (count * bits as usize).div_ceil(8)];
    let mut pos = 0usize;
    for v in values {
        for b in 0..bits as usize {
            if (v >> b) & 1 == 1 {
                out[(pos + b) / 8] |= 1 << ((pos + b) % 8);
            }
        }
        pos += bits as usize;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_count_matches_the_kept_indices() {
        for count in 0..60 {
            for stride in 1..9 {
                assert_eq!(
                    kept_count(count, stride),
                    kept_indices(count, stride).len(),
                    "{count} / {stride}"
                );
            }
        }
    }

    #[test]
    fn a_corrupt_sample_count_is_refused_without_allocating() {
        // Found by fuzzing acz_read: 4e9 samples claimed, 8 bytes of data.
        let e = CompressedChannel::from_parts(
            0.0,
            0.1,
            4_000_000_000,
            Method::Resampled { stride: 3, bits: 8 },
            0.0,
            1.0,
            vec![0; 8],
            (Extrapolation::Constant, Extrapolation::Constant),
        );
        assert!(matches!(e, Err(CompressError::Corrupt(_))));
    }
}

#[inline]
fn unpack(data: &[u8], bits: u8, index: usize) -> u64 {
    // One unaligned 8-byte read covers any number of up to 32 bits at any bit offset.
    let start = index * bits as usize;
    let byte = start / 8;
    let mut word = [0u8; 8];
    let available = data.len().saturating_sub(byte).min(8);
    word[..available].copy_from_slice(&data[byte..byte + available]);
    (u64::from_le_bytes(word) >> (start % 8)) & ((1u64 << bits) - 1)
}

/// A raw channel stored compressed; evaluates like a raw channel (linear between
/// samples) through the shared extrapolation mapping.
#[derive(Clone, Debug, PartialEq)]
pub struct CompressedChannel {
    start: f64,
    period: f64,
    count: usize,
    method: Method,
    min: f64,
    step: f64,
    data: Vec<u8>,
    before: Extrapolation,
    after: Extrapolation,
    /// Delta coding has no random access: its samples are decoded once when built.
    decoded: Vec<f64>,
    ends: Option<Ends>,
    report: CompressionReport,
}

impl CompressedChannel {
    /// Rebuild a channel from stored parts (what the file reader does); checks sizes.
    #[allow(clippy::too_many_arguments)]
    pub fn from_parts(
        start: f64,
        period: f64,
        count: usize,
        method: Method,
        min: f64,
        step: f64,
        data: Vec<u8>,
        extrapolation: (Extrapolation, Extrapolation),
    ) -> Result<CompressedChannel, CompressError> {
        if !(start.is_finite() && period.is_finite() && period > 0.0) {
            return Err(CompressError::BadTiming { start, period });
        }
        if !(min.is_finite() && step.is_finite()) {
            return Err(CompressError::Corrupt(format!(
                "min {min} and step {step} must be finite"
            )));
        }
        let needed = match method {
            Method::Constant => 0,
            Method::Quantize16 => (count * 16).div_ceil(8),
            Method::Fixed { bits } | Method::Delta { bits } => (count * bits as usize).div_ceil(8),
            Method::Resampled { stride, bits } | Method::ResampledDelta { stride, bits } => {
                (kept_count(count, stride as usize) * bits as usize).div_ceil(8)
            }
            Method::Raw32 => 4 * count,
            Method::Raw64 => 8 * count,
        };
        if data.len() != needed {
            return Err(CompressError::Corrupt(format!(
                "{method} with {count} samples needs {needed} data bytes, found {}",
                data.len()
            )));
        }
        let mut c = CompressedChannel {
            start,
            period,
            count,
            method,
            min,
            step,
            data,
            before: extrapolation.0,
            after: extrapolation.1,
            decoded: Vec::new(),
            ends: None,
            report: CompressionReport {
                method,
                bytes: 0,
                raw_f32_bytes: 4 * count,
                max_error: 0.0,
                worst_sample: 0,
            },
        };
        // Differences have no random access: decode their running sums once.
        match method {
            Method::Delta { bits } => c.decoded = running_sums(&c.data, bits, count, min, step),
            Method::ResampledDelta { stride, bits } => {
                c.decoded = running_sums(&c.data, bits, kept_count(count, stride as usize), min, step)
            }
            _ => {}
        }
        c.report.bytes = c.bytes();
        if count > 0 {
            let (p0, p1) = (c.sample_value(0), c.sample_value(count - 1));
            let slope = |a: usize, b: usize| (c.sample_value(b) - c.sample_value(a)) / period;
            let (s0, s1) = if count > 1 {
                (slope(0, 1), slope(count - 2, count - 1))
            } else {
                (0.0, 0.0)
            };
            c.ends = Some(Ends::new(start, start + (count - 1) as f64 * period, p0, p1, s0, s1));
        }
        Ok(c)
    }

    /// The method chosen.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Bytes stored: the header of the file format and the packed data.
    pub fn bytes(&self) -> usize {
        HEADER_BYTES
            + if self.method == Method::Constant {
                0
            } else {
                self.data.len()
            }
    }

    /// The report made when compressing (max error measured then).
    pub fn report(&self) -> &CompressionReport {
        &self.report
    }

    /// Stored parts, for writing: `(start, period, count, method, min, step, data)`.
    pub fn parts(&self) -> (f64, f64, usize, Method, f64, f64, &[u8]) {
        (
            self.start,
            self.period,
            self.count,
            self.method,
            self.min,
            self.step,
            &self.data,
        )
    }

    /// Extrapolation before and after.
    pub fn extrapolation(&self) -> (Extrapolation, Extrapolation) {
        (self.before, self.after)
    }

    /// The same channel with other extrapolation modes.
    pub fn with_extrapolation(mut self, before: Extrapolation, after: Extrapolation) -> Self {
        self.before = before;
        self.after = after;
        self
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.count
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Time of sample 0 and seconds per sample.
    pub fn timing(&self) -> (f64, f64) {
        (self.start, self.period)
    }

    /// The decoded value of sample `i` (clamped to the last sample).
    pub fn sample_value(&self, i: usize) -> f64 {
        let i = i.min(self.count.saturating_sub(1));
        match self.method {
            Method::Constant => self.min,
            Method::Quantize16 => self.min + self.step * unpack(&self.data, 16, i) as f64,
            Method::Fixed { bits } => self.min + self.step * unpack(&self.data, bits, i) as f64,
            Method::Delta { .. } => self.decoded.get(i).copied().unwrap_or(self.min),
            Method::Raw32 => f32::from_le_bytes(self.data[4 * i..4 * i + 4].try_into().unwrap_or([0; 4])) as f64,
            Method::Raw64 => f64::from_le_bytes(self.data[8 * i..8 * i + 8].try_into().unwrap_or([0; 8])),
            Method::Resampled { stride, bits } => {
                let k = stride as usize;
                let kept = |m: usize| self.min + self.step * unpack(&self.data, bits, m) as f64;
                resampled_value(i, k, self.count, &kept)
            }
            Method::ResampledDelta { stride, .. } => {
                let kept = |m: usize| self.decoded.get(m).copied().unwrap_or(self.min);
                resampled_value(i, stride as usize, self.count, &kept)
            }
        }
    }

    /// The value at `t` (linear between samples, extrapolated outside).
    pub fn evaluate(&self, t: f64) -> f64 {
        self.sample(t, Query::Value)
    }

    /// Any [`Query`] at `t`.
    pub fn sample(&self, t: f64, query: Query) -> f64 {
        evaluate_extrapolated(self, self.before, self.after, t, query, &mut ())
    }
}

impl KeyRange for CompressedChannel {
    type Cursor = ();

    fn ends(&self) -> Option<Ends> {
        self.ends
    }

    fn in_range(&self, local: f64, query: Query, _: &mut ()) -> f64 {
        // Truncation rather than floor()/round(), which are library calls on baseline x86-64.
        let f = ((local - self.start) / self.period).max(0.0);
        let below = (f as usize).min(self.count - 1);
        let frac = f - below as f64;
        let snap = 1e-9 * (below as f64).max(1.0); // sample times are rounded: snap onto them
        let (i, u) = if frac <= snap {
            (below, 0.0)
        } else if frac >= 1.0 - snap && below + 1 < self.count {
            (below + 1, 0.0)
        } else {
            (below, frac.min(1.0))
        };
        let on_sample = u == 0.0;
        let a = self.sample_value(i);
        // On a sample (decoding whole frames) the next sample is not needed.
        if u == 0.0 && matches!(query, Query::Value | Query::ValueLeft) {
            return a;
        }
        let b = self.sample_value(i + 1);
        match query {
            Query::Value | Query::ValueLeft => a + u * (b - a),
            Query::Derivative => (b - a) / self.period,
            Query::DerivativeLeft if on_sample && i > 0 => (a - self.sample_value(i - 1)) / self.period,
            Query::DerivativeLeft => (b - a) / self.period,
        }
    }
}

/// `start, start + step d[1], start + step (d[1] + d[2]), ...` for `count` packed signed differences.
fn running_sums(data: &[u8], bits: u8, count: usize, start: f64, step: f64) -> Vec<f64> {
    let mut v = start;
    (0..count)
        .map(|i| {
            if i > 0 {
                v += step * signed(unpack(data, bits, i), bits) as f64;
            }
            v
        })
        .collect()
}

fn signed(v: u64, bits: u8) -> i64 {
    let shift = 64 - bits as u32;
    ((v << shift) as i64) >> shift
}

/// How many samples a stride keeps, without listing them (a corrupt file may claim
/// billions of samples; nothing is allocated until the data proves them).
fn kept_count(count: usize, stride: usize) -> usize {
    match count {
        0 => 0,
        n => {
            let stride = stride.max(1);
            let last = n - 1;
            last / stride + 1 + usize::from(last % stride != 0)
        }
    }
}

/// Indices kept by a stride: 0, k, 2k, ... and the last sample.
fn kept_indices(count: usize, stride: usize) -> Vec<usize> {
    if count == 0 {
        return Vec::new();
    }
    let mut kept: Vec<usize> = (0..count).step_by(stride.max(1)).collect();
    if kept.last() != Some(&(count - 1)) {
        kept.push(count - 1);
    }
    kept
}

/// Sample `i` reconstructed from kept samples by a Catmull-Rom cubic on their positions.
fn resampled_value(i: usize, k: usize, count: usize, kept: &dyn Fn(usize) -> f64) -> f64 {
    let last = count - 1;
    let m = i / k; // kept sample at or before i
    let pos = |m: usize| (m * k).min(last);
    let n_kept = last.div_ceil(k) + 1;
    if pos(m) == i {
        return kept(m);
    }
    let (p0, p1) = (pos(m), pos(m + 1));
    let (v0, v1) = (kept(m), kept(m + 1));
    // Slopes per sample from the neighbouring kept samples (one-sided at the ends).
    let slope = |j: usize| -> f64 {
        let (a, b) = (j.saturating_sub(1), (j + 1).min(n_kept - 1));
        if b > a {
            (kept(b) - kept(a)) / (pos(b) - pos(a)) as f64
        } else {
            0.0
        }
    };
    let d = (p1 - p0) as f64;
    let u = (i - p0) as f64 / d;
    let (u2, u3) = (u * u, u * u * u);
    (2.0 * u3 - 3.0 * u2 + 1.0) * v0
        + (u3 - 2.0 * u2 + u) * d * slope(m)
        + (-2.0 * u3 + 3.0 * u2) * v1
        + (u3 - u2) * d * slope(m + 1)
}

fn max_error(values: &[f64], decoded: impl Fn(usize) -> f64) -> (f64, usize) {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| ((decoded(i) - v).abs(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
}

/// Bits for quantizing `range` with half-steps within `tol`, and the step.
fn fixed_bits(range: f64, tol: f64) -> Option<(u8, f64)> {
    if tol <= 0.0 {
        return None;
    }
    let levels = (range / (2.0 * tol)).ceil() + 1.0;
    let bits = levels.log2().ceil().max(1.0);
    if bits > 32.0 {
        return None;
    }
    let bits = bits as u8;
    let step = if bits >= 64 {
        0.0
    } else {
        range / (((1u64 << bits) - 1) as f64)
    };
    Some((bits, step))
}

/// Compress samples taken every `period` seconds from `start`, meeting `tolerance`.
pub fn compress(start: f64, period: f64, values: &[f64], tolerance: f64) -> Result<CompressedChannel, CompressError> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(CompressError::BadTolerance(tolerance));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(CompressError::BadSample(i));
    }
    let n = values.len();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let extrap = (Extrapolation::Constant, Extrapolation::Constant);
    let build = |method: Method, min: f64, step: f64, data: Vec<u8>| {
        CompressedChannel::from_parts(start, period, n, method, min, step, data, extrap)
    };
    let mut candidates: Vec<CompressedChannel> = Vec::new();
    // raw64 always meets any tolerance; raw32 when f32 rounding is small enough.
    candidates.push(build(
        Method::Raw64,
        0.0,
        0.0,
        values.iter().flat_map(|v| v.to_le_bytes()).collect(),
    )?);
    candidates.push(build(
        Method::Raw32,
        0.0,
        0.0,
        values.iter().flat_map(|v| (*v as f32).to_le_bytes()).collect(),
    )?);
    if n > 0 && hi - lo <= 2.0 * tolerance {
        candidates.push(build(Method::Constant, 0.5 * (lo + hi), 0.0, Vec::new())?);
    }
    let range = hi - lo;
    if n > 0 && range > 0.0 {
        let quantized = |bits: u8, step: f64| pack(values.iter().map(|v| ((v - lo) / step).round() as u64), bits, n);
        let step16 = range / 65535.0;
        candidates.push(build(Method::Quantize16, lo, step16, quantized(16, step16))?);
        if let Some((bits, step)) = fixed_bits(range, tolerance) {
            candidates.push(build(Method::Fixed { bits }, lo, step, quantized(bits, step))?);
        }
        // Delta with the error fed back: each difference is taken from the decoded previous value.
        if tolerance > 0.0 {
            let step = 2.0 * tolerance;
            let mut prev = values[0];
            let mut deltas = Vec::with_capacity(n);
            for &v in &values[1..] {
                let d = ((v - prev) / step).round() as i64;
                prev += step * d as f64;
                deltas.push(d);
            }
            let widest = deltas.iter().map(|d| d.unsigned_abs()).max().unwrap_or(0);
            let bits = (64 - widest.leading_zeros() + 1).clamp(1, 32) as u8;
            if widest < (1u64 << 31) {
                let mask = if bits == 64 { u64::MAX } else { (1u64 << bits) - 1 };
                let encoded = std::iter::once(0u64).chain(deltas.iter().map(|&d| (d as u64) & mask));
                candidates.push(build(Method::Delta { bits }, values[0], step, pack(encoded, bits, n))?);
            }
        }
        // A lower frame rate: keep one sample in k where a cubic through the kept ones fits.
        for k in [2usize, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 48, 64] {
            if n < 2 * k {
                break;
            }
            let idx = kept_indices(n, k);
            let exact = |m: usize| values[idx[m]];
            let (shape_error, _) = max_error(values, |i| resampled_value(i, k, n, &exact));
            if shape_error > tolerance {
                continue;
            }
            // The cubic can grow a quantization error by up to 1.25x; verify, then add a bit if needed.
            let mut budget = (tolerance - shape_error) / 1.25;
            for _ in 0..4 {
                let Some((bits, step)) = fixed_bits(range, budget) else {
                    break;
                };
                let data = pack(
                    idx.iter().map(|&i| ((values[i] - lo) / step).round() as u64),
                    bits,
                    idx.len(),
                );
                let c = build(Method::Resampled { stride: k as u16, bits }, lo, step, data)?;
                if max_error(values, |i| c.sample_value(i)).0 <= tolerance {
                    candidates.push(c);
                    break;
                }
                budget *= 0.5;
            }
            // The kept samples delta-coded (error fed back, so no drift): smooth motion at a lower
            // rate still changes little from one kept sample to the next.
            let mut budget = (tolerance - shape_error) / 1.25;
            for _ in 0..4 {
                if budget <= 0.0 {
                    break;
                }
                let step = 2.0 * budget;
                let mut prev = values[idx[0]];
                let deltas: Vec<i64> = idx[1..]
                    .iter()
                    .map(|&i| {
                        let d = ((values[i] - prev) / step).round() as i64;
                        prev += step * d as f64;
                        d
                    })
                    .collect();
                let widest = deltas.iter().map(|d| d.unsigned_abs()).max().unwrap_or(0);
                if widest >= (1u64 << 31) {
                    break;
                }
                let bits = (64 - widest.leading_zeros() + 1).clamp(1, 32) as u8;
                let mask = (1u64 << bits) - 1;
                let encoded = std::iter::once(0u64).chain(deltas.iter().map(|&d| (d as u64) & mask));
                let c = build(
                    Method::ResampledDelta { stride: k as u16, bits },
                    values[idx[0]],
                    step,
                    pack(encoded, bits, idx.len()),
                )?;
                if max_error(values, |i| c.sample_value(i)).0 <= tolerance {
                    candidates.push(c);
                    break;
                }
                budget *= 0.5;
            }
        }
    }
    // Keep the smallest that verifiably meets the tolerance (raw64 always does).
    let mut best: Option<(CompressedChannel, f64, usize)> = None;
    for c in candidates {
        let (err, at) = max_error(values, |i| c.sample_value(i));
        if err <= tolerance && best.as_ref().is_none_or(|b| c.bytes() < b.0.bytes()) {
            best = Some((c, err, at));
        }
    }
    let (mut c, err, at) = best.ok_or(CompressError::BadSample(0))?;
    c.report = CompressionReport {
        method: c.method,
        bytes: c.bytes(),
        raw_f32_bytes: 4 * n,
        max_error: err,
        worst_sample: at,
    };
    Ok(c)
}

/// Compress every raw (or compressed, re-encoded) channel of a clip in parallel; other
/// kinds are sampled every `period` seconds over their key range first.
/// `tolerance_for(name)` gives each channel's tolerance.
pub fn compress_clip(
    clip: &crate::Clip,
    tolerance_for: impl Fn(&str) -> f64 + Sync,
    period: f64,
    progress: impl Fn(usize) + Sync,
) -> Result<crate::Clip, (String, CompressError)> {
    use rayon::prelude::*;
    let results: Vec<Result<CompressedChannel, (String, CompressError)>> = clip
        .names()
        .par_iter()
        .zip(clip.channels().par_iter())
        .enumerate()
        .map(|(i, (name, ch))| {
            let (start, step, values): (f64, f64, Vec<f64>) = match ch {
                crate::AnyChannel::Raw(r) => (r.start(), r.period(), r.values().to_vec()),
                crate::AnyChannel::Compressed(c) => (
                    c.timing().0,
                    c.timing().1,
                    (0..c.len()).map(|k| c.sample_value(k)).collect(),
                ),
                other => {
                    let (a, b) = other.key_range().unwrap_or(clip.range());
                    let count = (((b - a) / period) + 1e-9).floor() as usize + 1;
                    (
                        a,
                        period,
                        (0..count).map(|k| other.evaluate(a + k as f64 * period)).collect(),
                    )
                }
            };
            let (before, after) = ch.extrapolation();
            let out = compress(start, step, &values, tolerance_for(name))
                .map(|c| c.with_extrapolation(before, after))
                .map_err(|e| (name.clone(), e));
            progress(i);
            out
        })
        .collect();
    let mut out = crate::Clip::new(clip.range());
    for (name, r) in clip.names().iter().zip(results) {
        let _ = out.push(name.clone(), r?);
    }
    Ok(out)
}
