//! The compression methods, what a compression reports, and why one is refused.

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
    /// Samples on a grid, each predicted from the one before (`order` 1: constant value),
    /// the two before (`order` 2: constant velocity) or the three steps before (`order` 3:
    /// weights fitted to the channel, stored in its data), the prediction errors
    /// Rice-coded in blocks of 64 (each block with the Rice parameter that suits it).
    Predictive {
        /// 1, 2 or 3.
        order: u8,
    },
    /// As [`Predictive`](Method::Predictive), the prediction errors coded by an adaptive
    /// binary range coder (each error's bits with probabilities learnt from the errors
    /// before, keyed by the previous error) instead of Rice codes: about the errors'
    /// information, where Rice spends at least a bit on each.
    PredictiveRange {
        /// 1, 2 or 3.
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
            Method::PredictiveRange { order } => write!(f, "predictive range, order {order}"),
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
/// costs, so [`CompressedChannel::bytes`](crate::compressed::CompressedChannel::bytes) counts it. `animcurve-io`'s `.acz` writer lays
/// these fields out and checks at compile time that its header is this size.
pub const DESCRIPTION_BYTES: usize = 46;
