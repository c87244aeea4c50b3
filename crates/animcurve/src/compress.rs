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
//! | `predictive rice` | samples on a grid, each predicted from the two before, the misses Rice-coded | half a step |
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
    /// Samples on a grid, each predicted from the one before (`order` 1: constant value) or
    /// the two before (`order` 2: constant velocity), the prediction errors Rice-coded in
    /// blocks of 64 (each block with the Rice parameter that suits it).
    Predictive {
        /// 1 or 2.
        order: u8,
    },
    /// The samples as `f32`.
    Raw32,
    /// The samples as `f64`.
    Raw64,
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
            Method::Predictive { order } => write!(f, "predictive rice, order {order}"),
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
    /// Resampling the channel at the given period would take too many samples.
    #[error(transparent)]
    TooManySamples(#[from] crate::limits::TooManySamples),
    /// Stored data that does not describe a channel (when reading a file).
    #[error("{0}")]
    Corrupt(String),
}

/// Bytes a channel's description takes besides its name and data (timing, count, modes,
/// method and parameters, origin, step, data length): part of what a compressed channel
/// costs, so [`CompressedChannel::bytes`] counts it. `animcurve-io`'s `.acz` writer lays
/// these fields out and checks at compile time that its header is this size.
pub const DESCRIPTION_BYTES: usize = 46;

/// Fixed-width little-endian bit packing: `count` values of `bits` bits each.
fn pack(values: impl Iterator<Item = u64>, bits: u8, count: usize) -> Vec<u8> {
    let mut w = BitWriter::default();
    for v in values {
        w.put(v, bits as u32);
    }
    let mut out = w.finish();
    out.resize((count * bits as usize).div_ceil(8), 0);
    out
}

/// Bits written least significant first, bytes filled in order: the one writer of every
/// bit-packed method (fixed-width values and the Rice stream).
#[derive(Default)]
pub(crate) struct BitWriter {
    out: Vec<u8>,
    acc: u64,
    filled: u32,
}

impl BitWriter {
    /// Bits written so far.
    pub(crate) fn len(&self) -> usize {
        8 * self.out.len() + self.filled as usize
    }

    /// The low `bits` bits of `value` (at most 40 at a time, so the accumulator never
    /// overflows).
    pub(crate) fn put(&mut self, value: u64, bits: u32) {
        debug_assert!(bits <= 40);
        self.acc |= (value & ((1u64 << bits) - 1)) << self.filled;
        self.filled += bits;
        while self.filled >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.filled -= 8;
        }
    }

    /// `count` one bits.
    fn ones(&mut self, mut count: u64) {
        while count > 0 {
            let n = count.min(32) as u32;
            self.put((1u64 << n) - 1, n);
            count -= n as u64;
        }
    }

    /// The bytes, the last one padded with zero bits.
    pub(crate) fn finish(mut self) -> Vec<u8> {
        if self.filled > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }
}

/// A signed number as an unsigned one, small magnitudes small: 0, -1, 1, -2, ... as 0, 1, 2, 3.
pub(crate) fn zigzag(r: i64) -> u64 {
    ((r << 1) ^ (r >> 63)) as u64
}

/// The inverse of [`zigzag`].
pub(crate) fn unzigzag(z: u64) -> i64 {
    ((z >> 1) as i64) ^ -((z & 1) as i64)
}

/// `bits` (at most 56) bits of `data` from bit `start` on, least significant first; bits
/// past the end read as zero. The one reader of every bit-packed method.
#[inline]
pub(crate) fn read_bits(data: &[u8], start: usize, bits: u32) -> u64 {
    // One unaligned 8-byte read covers up to 56 bits at any bit offset; only the last bytes
    // of the data take the copy (a variable-length copy is a library call).
    let byte = start / 8;
    let word = match data.get(byte..byte + 8) {
        Some(eight) => u64::from_le_bytes(eight.try_into().unwrap_or([0; 8])),
        None => {
            let mut word = [0u8; 8];
            let tail = data.get(byte..).unwrap_or(&[]);
            word[..tail.len()].copy_from_slice(tail);
            u64::from_le_bytes(word)
        }
    };
    (word >> (start % 8)) & ((1u64 << bits) - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The resampled cubic from the list of kept positions: find the span around `i`, take
    /// central differences of the kept values for its end slopes, evaluate the Hermite cubic.
    fn reference_resampled(i: usize, k: usize, count: usize, kept: &dyn Fn(usize) -> f64) -> f64 {
        let at = kept_indices(count, k);
        let values: Vec<f64> = (0..at.len()).map(kept).collect();
        if let Some(m) = at.iter().position(|&p| p == i) {
            return values[m];
        }
        let m = at.iter().rposition(|&p| p < i).unwrap();
        let central = |j: usize| -> f64 {
            let (lo, hi) = (j.max(1) - 1, (j + 1).min(at.len() - 1));
            if hi == lo {
                return 0.0;
            }
            (values[hi] - values[lo]) / (at[hi] - at[lo]) as f64
        };
        let d = (at[m + 1] - at[m]) as f64;
        let u = (i - at[m]) as f64 / d;
        let (u2, u3) = (u * u, u * u * u);
        (2.0 * u3 - 3.0 * u2 + 1.0) * values[m]
            + (u3 - 2.0 * u2 + u) * d * central(m)
            + (-2.0 * u3 + 3.0 * u2) * values[m + 1]
            + (u3 - u2) * d * central(m + 1)
    }

    #[test]
    fn resampled_pairs_are_the_single_values_bit_for_bit() {
        for count in 1..50usize {
            for k in 2..8usize {
                let kept = |m: usize| ((m * 7919) % 113) as f64 * 0.37 - 20.0;
                for i in 0..count {
                    let next = (i + 1).min(count - 1);
                    let want = (
                        reference_resampled(i, k, count, &kept),
                        reference_resampled(next, k, count, &kept),
                    );
                    let single = (
                        resampled_value(i, k, count, &kept),
                        resampled_value(next, k, count, &kept),
                    );
                    let pair = resampled_pair(i, k, count, &kept);
                    assert_eq!(
                        (single.0.to_bits(), single.1.to_bits()),
                        (want.0.to_bits(), want.1.to_bits()),
                        "{count} {k} {i}"
                    );
                    assert_eq!(
                        (pair.0.to_bits(), pair.1.to_bits()),
                        (want.0.to_bits(), want.1.to_bits()),
                        "{count} {k} {i}"
                    );
                }
            }
        }
    }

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

/// Grid indices `q` (value `origin + q step`) within `tolerance` of every sample, each the
/// one nearest the prediction of [`rice`] of that `order`.
fn tube_grid(values: &[f64], origin: f64, step: f64, tolerance: f64, order: u8) -> Vec<i64> {
    // A hair inside the tube, so the decoded value's rounding cannot step outside it.
    let reach = tolerance * (1.0 - 1e-9);
    let window = |v: f64| {
        let lo = ((v - reach - origin) / step).ceil() as i64;
        let hi = ((v + reach - origin) / step).floor() as i64;
        let nearest = ((v - origin) / step).round() as i64;
        if lo <= hi {
            (lo, hi)
        } else {
            (nearest, nearest)
        }
    };
    let distance = |x: i64, (lo, hi): (i64, i64)| (lo - x).max(x - hi).max(0);
    let mut q: Vec<i64> = Vec::with_capacity(values.len());
    for (i, &v) in values.iter().enumerate() {
        let (lo, hi) = window(v);
        if i == 0 {
            q.push(((v - origin) / step).round() as i64);
            continue;
        }
        let predicted = rice::prediction(&q, i, order);
        // Of the points in the window, the one whose error now plus the least error the next
        // sample can then have is smallest (ties: the nearest to the prediction). One step of
        // look-ahead keeps the velocity from being bent late and then overshooting.
        let next = values.get(i + 1).map(|&w| window(w));
        let cost = |c: i64| {
            let now = (c - predicted).abs();
            let later = next.map_or(0, |win| {
                let following = if order >= 2 { 2 * c - q[i - 1] } else { c };
                distance(following, win)
            });
            (now + later, now)
        };
        let mut best = predicted.clamp(lo, hi);
        let mut best_cost = cost(best);
        if hi - lo <= 8 {
            for c in lo..=hi {
                let k = cost(c);
                if k < best_cost {
                    best = c;
                    best_cost = k;
                }
            }
        }
        q.push(best);
    }
    q
}

/// Prediction and Rice coding of grid indices: the `predictive rice` method's bit stream.
///
/// Layout (bits least significant first): sample 0 as 32 bits; then for each block of up to
/// 64 following samples a 5-bit Rice parameter `k` and, per sample, the zigzagged error of
/// the prediction (order 1: `q[i-1]`; order 2: `2 q[i-1] - q[i-2]`, and `q[0]` for sample 1):
/// its quotient by `2^k` in unary
/// (ones ended by a zero) and `k` low bits; a quotient of 32 or more is written as 32 ones
/// and the error's 40 bits instead.
mod rice {
    const BLOCK: usize = 64;
    const ESCAPE: u64 = 32;

    struct Reader<'a> {
        data: &'a [u8],
        pos: usize,
    }

    impl Reader<'_> {
        fn bit(&mut self) -> Result<u64, String> {
            self.take(1)
        }
        fn take(&mut self, bits: u32) -> Result<u64, String> {
            if self.pos + bits as usize > 8 * self.data.len() {
                return Err("the predictive data ends early".into());
            }
            let v = super::read_bits(self.data, self.pos, bits);
            self.pos += bits as usize;
            Ok(v)
        }
    }

    use super::{unzigzag, zigzag};

    /// The prediction of sample `i >= 1` from the ones before it.
    pub(super) fn prediction(q: &[i64], i: usize, order: u8) -> i64 {
        if order >= 2 && i >= 2 {
            2 * q[i - 1] - q[i - 2]
        } else {
            q[i - 1]
        }
    }

    /// The cheapest Rice parameter for a block of zigzagged errors.
    fn best_k(block: &[u64]) -> u32 {
        (0..=24u32)
            .min_by_key(|&k| {
                block
                    .iter()
                    .map(|&z| {
                        let q = z >> k;
                        if q >= ESCAPE {
                            ESCAPE + 40
                        } else {
                            q + 1 + k as u64
                        }
                    })
                    .sum::<u64>()
            })
            .unwrap_or(0)
    }

    /// Encode grid indices (each below 2^31).
    pub(super) fn encode(q: &[i64], order: u8) -> Vec<u8> {
        let mut w = super::BitWriter::default();
        if q.is_empty() {
            return Vec::new();
        }
        w.put(q[0] as u64, 32);
        let errors: Vec<u64> = (1..q.len()).map(|i| zigzag(q[i] - prediction(q, i, order))).collect();
        for block in errors.chunks(BLOCK) {
            let k = best_k(block);
            w.put(k as u64, 5);
            for &z in block {
                let quotient = z >> k;
                if quotient >= ESCAPE {
                    w.ones(ESCAPE);
                    w.put(z, 40);
                } else {
                    w.ones(quotient);
                    w.put(0, 1);
                    w.put(z, k);
                }
            }
        }
        w.finish()
    }

    /// Decode `count` grid indices; an error (never a panic or an endless loop) for data that
    /// does not hold them.
    pub(super) fn decode(data: &[u8], count: usize, order: u8) -> Result<Vec<i64>, String> {
        if count == 0 {
            return Ok(Vec::new());
        }
        // Every sample takes at least one bit: a corrupt count is refused before allocating.
        if count > 32 + 8 * data.len() {
            return Err(format!("{count} predictive samples cannot fit in {} bytes", data.len()));
        }
        let mut r = Reader { data, pos: 0 };
        let mut q = Vec::with_capacity(count);
        q.push(r.take(32)? as i64);
        let mut k = 0;
        for i in 1..count {
            if (i - 1) % BLOCK == 0 {
                k = r.take(5)? as u32;
            }
            let mut quotient = 0u64;
            while quotient < ESCAPE && r.bit()? == 1 {
                quotient += 1;
            }
            let z = if quotient >= ESCAPE {
                r.take(40)?
            } else {
                (quotient << k) | r.take(k)?
            };
            let v = prediction(&q, i, order)
                .checked_add(unzigzag(z))
                .filter(|v| v.unsigned_abs() < (1u64 << 40))
                .ok_or("a predictive sample is out of range")?;
            q.push(v);
        }
        Ok(q)
    }
}

#[inline]
fn unpack(data: &[u8], bits: u8, index: usize) -> u64 {
    read_bits(data, index * bits as usize, bits as u32)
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
        if count > crate::limits::MAX_SAMPLES {
            return Err(CompressError::Corrupt(format!(
                "{count} samples claimed; the limit is {} a channel",
                crate::limits::MAX_SAMPLES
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
            // Variable length: checked by decoding below.
            Method::Predictive { .. } => data.len(),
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
            Method::Predictive { order } => {
                let grid = rice::decode(&c.data, count, order).map_err(CompressError::Corrupt)?;
                c.decoded = on_grid(min, step, &grid);
            }
            Method::Delta { bits } => c.decoded = on_grid(min, step, &running_sums(&c.data, bits, count)),
            Method::ResampledDelta { stride, bits } => {
                let kept = running_sums(&c.data, bits, kept_count(count, stride as usize));
                c.decoded = on_grid(min, step, &kept)
            }
            _ => {}
        }
        if let Some(index) = (0..count).find(|&i| !c.sample_value(i).is_finite()) {
            return Err(CompressError::Corrupt(format!(
                "sample {index} decodes to {}; samples must be finite",
                c.sample_value(index)
            )));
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

    /// Bytes stored in the file: the channel's header and its packed data, what the
    /// compression ratio counts. This is not what the channel holds in memory: the methods
    /// without random access (delta, resampled delta, predictive) also keep their samples
    /// decoded as `f64` from the moment they are loaded; see [`memory_bytes`](Self::memory_bytes).
    pub fn bytes(&self) -> usize {
        DESCRIPTION_BYTES
            + if self.method == Method::Constant {
                0
            } else {
                self.data.len()
            }
    }

    /// Bytes this channel holds in memory: the packed data plus, for the methods decoded
    /// at load (delta, resampled delta, predictive), 8 bytes per decoded sample. A player
    /// that wants the compressed size in memory plays a [`PackedClip`](crate::packed::PackedClip).
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.data.len() + 8 * self.decoded.len()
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
            Method::Delta { .. } | Method::Predictive { .. } => self.decoded.get(i).copied().unwrap_or(self.min),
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

/// The sample at or before `local` (a time in the sampled range of `count >= 1` samples
/// from `start`, `period` apart) and the fraction of the way to the next one; times within
/// rounding of a sample land on it.
#[inline]
pub(crate) fn sample_position(start: f64, period: f64, count: usize, local: f64) -> (usize, f64) {
    crate::raw::snap_to_sample(((local - start) / period).max(0.0), count)
}

/// What a playback form needs to keep a channel compressed: its samples (or kept samples) as
/// indices on its grid, each sample being `min + step * index`.
pub(crate) enum GridForm {
    /// Every sample on the grid (fixed point, delta, predictive).
    Samples(Vec<i64>),
    /// Every `stride`-th sample and the last on the grid, the cubic in between.
    Kept { stride: usize, kept: Vec<i64> },
}

impl CompressedChannel {
    /// The grid indices behind the samples, for the methods that have them.
    pub(crate) fn grid_form(&self) -> Option<GridForm> {
        let n = self.count;
        let fixed = |bits: u8, count: usize| (0..count).map(|i| unpack(&self.data, bits, i) as i64).collect();
        Some(match self.method {
            Method::Quantize16 => GridForm::Samples(fixed(16, n)),
            Method::Fixed { bits } => GridForm::Samples(fixed(bits, n)),
            Method::Delta { bits } => GridForm::Samples(running_sums(&self.data, bits, n)),
            Method::Predictive { order } => GridForm::Samples(rice::decode(&self.data, n, order).ok()?),
            Method::Resampled { stride, bits } => GridForm::Kept {
                stride: stride as usize,
                kept: fixed(bits, kept_count(n, stride as usize)),
            },
            Method::ResampledDelta { stride, bits } => GridForm::Kept {
                stride: stride as usize,
                kept: running_sums(&self.data, bits, kept_count(n, stride as usize)),
            },
            Method::Constant | Method::Raw32 | Method::Raw64 => return None,
        })
    }
}

impl KeyRange for CompressedChannel {
    type Cursor = ();

    fn ends(&self) -> Option<Ends> {
        self.ends
    }

    fn in_range(&self, local: f64, query: Query, _: &mut ()) -> f64 {
        let (i, u) = self.position(local);
        let on_sample = u == 0.0;
        if matches!(query, Query::Value | Query::ValueLeft) {
            return self.value_between(i, u);
        }
        let (a, b) = (self.sample_value(i), self.sample_value(i + 1));
        match query {
            Query::DerivativeLeft if on_sample && i > 0 => (a - self.sample_value(i - 1)) / self.period,
            _ => (b - a) / self.period,
        }
    }
}

impl CompressedChannel {
    /// The sample at or before `local` (a time in the sampled range) and the fraction of the
    /// way to the next one; times within rounding of a sample land on it.
    #[inline]
    fn position(&self, local: f64) -> (usize, f64) {
        sample_position(self.start, self.period, self.count, local)
    }

    /// The value a fraction `u` of the way from sample `i` to the next (on a sample, only
    /// that sample is decoded).
    #[inline]
    pub(crate) fn value_between(&self, i: usize, u: f64) -> f64 {
        if u == 0.0 {
            return self.sample_value(i);
        }
        let i = i.min(self.count.saturating_sub(1));
        let (a, b) = match self.method {
            // Both samples from one read of their span (the same values as two reads).
            Method::Resampled { stride, bits } => {
                let kept = |m: usize| self.min + self.step * unpack(&self.data, bits, m) as f64;
                resampled_pair(i, stride as usize, self.count, &kept)
            }
            Method::ResampledDelta { stride, .. } => {
                let kept = |m: usize| self.decoded.get(m).copied().unwrap_or(self.min);
                resampled_pair(i, stride as usize, self.count, &kept)
            }
            _ => (self.sample_value(i), self.sample_value(i + 1)),
        };
        a + u * (b - a)
    }
}

/// The values of grid indices: `min + step * index`, the one expression every grid method
/// decodes with (so the packed playback form gives the same bits).
fn on_grid(min: f64, step: f64, indices: &[i64]) -> Vec<f64> {
    indices.iter().map(|&q| min + step * q as f64).collect()
}

/// The running grid index `0, d[1], d[1] + d[2], ...` of `count` packed signed differences:
/// sample `i` is `start + step * sums[i]`, the same expression as every grid method, so a
/// playback form that keeps the integers compressed gives the same bits.
fn running_sums(data: &[u8], bits: u8, count: usize) -> Vec<i64> {
    let mut q = 0i64;
    (0..count)
        .map(|i| {
            if i > 0 {
                q = q.wrapping_add(signed(unpack(data, bits, i), bits));
            }
            q
        })
        .collect()
}

/// Differences on a grid of `step` from the first value, each taken from the decoded value
/// before it (the error fed back, so no drift): the encoder of `delta` and `resampled delta`.
fn fed_back_deltas(values: impl Iterator<Item = f64>, step: f64) -> Vec<i64> {
    let mut values = values;
    let Some(first) = values.next() else {
        return Vec::new();
    };
    let mut q = 0i64;
    values
        .map(|v| {
            let d = ((v - (first + step * q as f64)) / step).round() as i64;
            q = q.wrapping_add(d);
            d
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
fn resampled_value(i: usize, k: usize, count: usize, kept: &impl Fn(usize) -> f64) -> f64 {
    let m = i / k; // kept sample at or before i
    if kept_position(m, k, count) == i {
        return kept(m);
    }
    KeptSpan::read(m, k, count, kept).value(i)
}

/// [`resampled_value`] of samples `i` and `i + 1` (clamped to the last) together: both lie
/// in one span between kept samples, so its kept values and slopes are read once (the
/// values are the same bits as two separate calls give).
fn resampled_pair(i: usize, k: usize, count: usize, kept: &impl Fn(usize) -> f64) -> (f64, f64) {
    let next = (i + 1).min(count - 1);
    let m = i / k;
    if kept_position(m, k, count) == i {
        if next == i {
            return (kept(m), kept(m));
        }
        if kept_position(m + 1, k, count) == next {
            return (kept(m), kept(m + 1));
        }
    }
    let span = KeptSpan::read(m, k, count, kept);
    (span.value(i), span.value(next))
}

/// The slope at kept sample `j` (per sample) is `(kept(b) - kept(a)) / samples` with
/// these neighbours (one-sided at the ends), or 0 when there is only one kept sample.
/// `n_kept` is `kept_count(count, k)`.
#[inline]
pub(crate) fn kept_slope_between(j: usize, k: usize, count: usize, n_kept: usize) -> Option<(usize, usize, f64)> {
    let (a, b) = (j.saturating_sub(1), (j + 1).min(n_kept - 1));
    let pos = |m: usize| kept_position(m, k, count);
    (b > a).then(|| (a, b, (pos(b) - pos(a)) as f64))
}

/// Where kept sample `m` is among the `count` samples (every `k`-th, and the last).
fn kept_position(m: usize, k: usize, count: usize) -> usize {
    (m * k).min(count - 1)
}

/// The span from kept sample `m` to the next: where they are, their values, and the
/// slopes per sample from their neighbouring kept samples (one-sided at the ends).
struct KeptSpan {
    p0: usize,
    p1: usize,
    v0: f64,
    v1: f64,
    slope0: f64,
    slope1: f64,
}

impl KeptSpan {
    fn read(m: usize, k: usize, count: usize, kept: &impl Fn(usize) -> f64) -> KeptSpan {
        let pos = |m: usize| kept_position(m, k, count);
        let n_kept = kept_count(count, k);
        let slope = |j: usize| -> f64 {
            match kept_slope_between(j, k, count, n_kept) {
                Some((a, b, samples)) => (kept(b) - kept(a)) / samples,
                None => 0.0,
            }
        };
        KeptSpan {
            p0: pos(m),
            p1: pos(m + 1),
            v0: kept(m),
            v1: kept(m + 1),
            slope0: slope(m),
            slope1: slope(m + 1),
        }
    }

    /// The cubic Hermite value at sample `i` (a kept sample gives its own value).
    fn value(&self, i: usize) -> f64 {
        if i == self.p0 {
            return self.v0;
        }
        if i == self.p1 {
            return self.v1;
        }
        let [a, b, c, d] = hermite_phase_weights(i - self.p0, self.p1 - self.p0);
        a * self.v0 + b * self.slope0 + c * self.v1 + d * self.slope1
    }
}

/// The weights of a span's end values and slopes (per sample) at sample `j` of `d`: the
/// cubic Hermite basis, the slope terms scaled by `d`. One formula for every decoder, so the
/// packed form's weights, computed once per stride, give the same bits as `KeptSpan::value`.
pub(crate) fn hermite_phase_weights(j: usize, d: usize) -> [f64; 4] {
    // Through i64: the same values (far below 2^53), and one instruction each where an
    // unsigned conversion is several on baseline x86-64.
    let d = d as i64 as f64;
    let u = j as i64 as f64 / d;
    let (u2, u3) = (u * u, u * u * u);
    [
        2.0 * u3 - 3.0 * u2 + 1.0,
        (u3 - 2.0 * u2 + u) * d,
        -2.0 * u3 + 3.0 * u2,
        (u3 - u2) * d,
    ]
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

/// What the per-channel choice optimizes once the tolerance is met.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Prefer {
    /// The fewest bytes, every method a candidate (what `compress` does).
    #[default]
    Size,
    /// The fastest whole-frame playback from the compressed form: no `resampled` methods,
    /// whose cubic costs a span's setup and four multiply-adds a sample, so that
    /// [`PackedClip`](crate::packed::PackedClip) decodes each frame as one row of grid
    /// indices. Somewhat larger; the same tolerance guarantee.
    Playback,
}

/// Compress samples taken every `period` seconds from `start`, meeting `tolerance`.
pub fn compress(start: f64, period: f64, values: &[f64], tolerance: f64) -> Result<CompressedChannel, CompressError> {
    compress_preferring(start, period, values, tolerance, Prefer::Size)
}

/// [`compress`] with the candidates `prefer` allows.
pub fn compress_preferring(
    start: f64,
    period: f64,
    values: &[f64],
    tolerance: f64,
    prefer: Prefer,
) -> Result<CompressedChannel, CompressError> {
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
            let deltas = fed_back_deltas(values.iter().copied(), step);
            let widest = deltas.iter().map(|d| d.unsigned_abs()).max().unwrap_or(0);
            let bits = (64 - widest.leading_zeros() + 1).clamp(1, 32) as u8;
            if widest < (1u64 << 31) {
                let mask = if bits == 64 { u64::MAX } else { (1u64 << bits) - 1 };
                let encoded = std::iter::once(0u64).chain(deltas.iter().map(|&d| (d as u64) & mask));
                candidates.push(build(Method::Delta { bits }, values[0], step, pack(encoded, bits, n))?);
            }
        }
        // On a grid of step 2 x tolerance (error at most half a step), predicted from the two
        // samples before, the prediction errors Rice-coded: smooth motion misses by little.
        if tolerance > 0.0 && range / (2.0 * tolerance) < (1u64 << 31) as f64 {
            let step = 2.0 * tolerance;
            let grid: Vec<i64> = values.iter().map(|v| ((v - lo) / step).round() as i64).collect();
            let order = 2;
            candidates.push(build(
                Method::Predictive { order },
                lo,
                step,
                rice::encode(&grid, order),
            )?);
            // A finer grid leaves a choice: of the points within the tolerance of a sample,
            // take the one nearest the prediction, so the errors to code are mostly zero (the
            // decoded curve keeps its value or velocity until the tolerance tube turns it).
            for order in [1u8, 2] {
                for fraction in [0.25, 0.5, 0.75, 1.0, 1.5] {
                    let step = fraction * tolerance;
                    if (range + 2.0 * tolerance) / step >= (1u64 << 31) as f64 {
                        continue;
                    }
                    // Half a step off too: data already rounded to the tolerance (mocap files
                    // often are) then has two grid points in reach instead of one.
                    for shift in [0.0, 0.5] {
                        let origin = lo - tolerance - shift * step;
                        let grid = tube_grid(values, origin, step, tolerance, order);
                        let data = rice::encode(&grid, order);
                        candidates.push(build(Method::Predictive { order }, origin, step, data)?);
                    }
                }
            }
        }
        // A lower frame rate: keep one sample in k where a cubic through the kept ones fits.
        let strides: &[usize] = match prefer {
            Prefer::Size => &[2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 48, 64],
            Prefer::Playback => &[],
        };
        for &k in strides {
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
                let deltas = fed_back_deltas(idx.iter().map(|&i| values[i]), step);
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
    compress_clip_preferring(clip, tolerance_for, period, Prefer::Size, progress)
}

/// [`compress_clip`] with the candidates `prefer` allows.
pub fn compress_clip_preferring(
    clip: &crate::Clip,
    tolerance_for: impl Fn(&str) -> f64 + Sync,
    period: f64,
    prefer: Prefer,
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
                    let count = crate::limits::samples_over(b - a, period).map_err(|e| (name.clone(), e.into()))?;
                    (
                        a,
                        period,
                        (0..count).map(|k| other.evaluate(a + k as f64 * period)).collect(),
                    )
                }
            };
            let (before, after) = ch.extrapolation();
            let out = compress_preferring(start, step, &values, tolerance_for(name), prefer)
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
