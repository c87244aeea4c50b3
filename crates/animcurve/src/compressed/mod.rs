//! The compressed channel kind: samples stored by one of ten methods, decoded within the
//! tolerance they were chosen for, evaluated like a raw channel (linear between samples)
//! through the shared extrapolation mapping. Choosing and encoding a method is the offline
//! side's work ([`crate::offline::compress`]); this is what reads and plays the result.
//!
//! Seams: `method.rs` (the methods, reports, errors), `bits.rs` (bit I/O), `rice.rs` (the
//! Rice coder of `predictive rice`), `range.rs` (the range coder of `predictive range`),
//! `resample.rs` (the kept samples and their cubic).

pub(crate) mod bits;
mod method;
pub(crate) mod predictor;
pub(crate) mod range;
pub(crate) mod resample;
pub(crate) mod rice;

pub use method::{CompressError, CompressionReport, Method, DESCRIPTION_BYTES};

use crate::extrapolation::{evaluate_extrapolated, Ends, Extrapolation, KeyRange, Query};
use bits::{signed, unpack};
use resample::{kept_count, resampled_pair, resampled_value};

/// What a compressed channel stores, field by field: what a file holds and
/// [`CompressedChannel::from_stored`] checks.
#[derive(Clone, Debug, PartialEq)]
pub struct CompressedParts {
    /// Time of sample 0.
    pub start: f64,
    /// Seconds per sample (> 0).
    pub period: f64,
    /// Number of samples.
    pub count: usize,
    /// How they are stored.
    pub method: Method,
    /// The grid's origin (`constant`: the value; `delta`: the first sample).
    pub min: f64,
    /// The grid's step.
    pub step: f64,
    /// The packed data.
    pub data: Vec<u8>,
    /// Extrapolation before and after.
    pub extrapolation: (Extrapolation, Extrapolation),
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
    #[deprecated(
        since = "0.2.0",
        note = "use `CompressedChannel::from_stored(CompressedParts { .. })`"
    )]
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
        CompressedChannel::from_stored(CompressedParts {
            start,
            period,
            count,
            method,
            min,
            step,
            data,
            extrapolation,
        })
    }

    /// Rebuild a channel from its stored parts (what a file reader does): checks every
    /// size against the data present before anything is allocated, and every sample.
    pub fn from_stored(parts: CompressedParts) -> Result<CompressedChannel, CompressError> {
        let CompressedParts {
            start,
            period,
            count,
            method,
            min,
            step,
            data,
            extrapolation,
        } = parts;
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
            Method::Predictive { .. } | Method::PredictiveRange { .. } => data.len(),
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
            Method::Predictive { .. } | Method::PredictiveRange { .. } => {
                let grid = c.predicted_grid().map_err(CompressError::Corrupt)?;
                c.decoded = on_grid(min, step, &grid);
            }
            Method::Delta { bits } => c.decoded = on_grid(min, step, &running_sums(&c.data, bits, count)),
            Method::ResampledDelta { stride, bits } => {
                let kept = running_sums(&c.data, bits, kept_count(count, stride as usize));
                c.decoded = on_grid(min, step, &kept)
            }
            _ => {}
        }
        if let Some(index) = c.first_non_finite() {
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

    /// The first sample that decodes to NaN or an infinity. Grid methods without prediction
    /// are bounded by their origin, step and width, so most channels are cleared without a
    /// scan (a constant channel may claim millions of samples in a few bytes).
    fn first_non_finite(&self) -> Option<usize> {
        let bounded = |bits: u8| (self.min.abs() + self.step.abs() * 2f64.powi(bits as i32)).is_finite();
        let cleared = match self.method {
            Method::Constant => self.min.is_finite(),
            Method::Quantize16 => bounded(16),
            Method::Fixed { bits } => bounded(bits),
            _ => false,
        };
        if cleared {
            return None;
        }
        (0..self.count).find(|&i| !self.sample_value(i).is_finite())
    }

    /// This channel with the error its encoder measured over every sample in its report.
    pub(crate) fn with_measured_error(mut self, max_error: f64, worst_sample: usize) -> CompressedChannel {
        self.report = CompressionReport {
            method: self.method,
            bytes: self.bytes(),
            raw_f32_bytes: 4 * self.count,
            max_error,
            worst_sample,
        };
        self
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
            Method::Delta { .. } | Method::Predictive { .. } | Method::PredictiveRange { .. } => {
                self.decoded.get(i).copied().unwrap_or(self.min)
            }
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
    /// The grid indices of a predictive method's stream.
    fn predicted_grid(&self) -> Result<Vec<i64>, String> {
        match self.method {
            Method::Predictive { order } => rice::decode(&self.data, self.count, order),
            Method::PredictiveRange { order } => range::decode(&self.data, self.count, order),
            _ => Err(format!("{} is not predictive", self.method)),
        }
    }

    /// The grid indices behind the samples, for the methods that have them.
    pub(crate) fn grid_form(&self) -> Option<GridForm> {
        let n = self.count;
        let fixed = |bits: u8, count: usize| (0..count).map(|i| unpack(&self.data, bits, i) as i64).collect();
        Some(match self.method {
            Method::Quantize16 => GridForm::Samples(fixed(16, n)),
            Method::Fixed { bits } => GridForm::Samples(fixed(bits, n)),
            Method::Delta { bits } => GridForm::Samples(running_sums(&self.data, bits, n)),
            Method::Predictive { .. } | Method::PredictiveRange { .. } => {
                GridForm::Samples(self.predicted_grid().ok()?)
            }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_corrupt_sample_count_is_refused_without_allocating() {
        // Found by fuzzing acz_read: 4e9 samples claimed, 8 bytes of data.
        let e = CompressedChannel::from_stored(CompressedParts {
            start: 0.0,
            period: 0.1,
            count: 4_000_000_000,
            method: Method::Resampled { stride: 3, bits: 8 },
            min: 0.0,
            step: 1.0,
            data: vec![0; 8],
            extrapolation: (Extrapolation::Constant, Extrapolation::Constant),
        });
        assert!(matches!(e, Err(CompressError::Corrupt(_))));
    }
}
