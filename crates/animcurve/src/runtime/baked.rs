//! The array-of-poses form: a clip sampled at a frame rate into one contiguous
//! `frames x channels` block of `f32`.
//!
//! The seed's trade-off, measured in `docs/benchmarks.md`: baked poses are the fastest
//! to play (two rows and a lerp) and the largest to store; channels are the smallest.
//! Evaluation interpolates the two nearest frames linearly and holds the first and
//! last frame outside the baked range. [`BakedClip::to_clip`] gives raw sampled
//! channels back (the input of curve fitting).
//!
//! ```
//! use animcurve::{baked::BakedClip, Channel, Clip, Key};
//! let mut clip = Clip::new((0.0, 1.0));
//! clip.push("x", Channel::from_keys([Key::new(0.0, 0.0), Key::new(1.0, 2.0)]).unwrap()).unwrap();
//! let baked = BakedClip::bake(&clip, 10.0).unwrap();
//! assert_eq!(baked.frames(), 11);
//! let mut pose = [0.0f32];
//! baked.sample(0.55, &mut pose);
//! assert!((pose[0] - 1.1).abs() < 1e-6);
//! ```

use crate::clip::{Clip, Pose};
use crate::limits::MAX_BAKED_VALUES;
use crate::raw::{Interpolation, RawChannel, RawError};

/// `out = a + w (b - a)`, row by row: a straight vector loop, compiled for AVX2 as well
/// as the baseline and picked at run time (no fused multiply-add, so the bits agree).
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
fn lerp_rows(a: &[f32], b: &[f32], w: f32, out: &mut [f32]) {
    lerp(a, b, w, out)
}

/// The loop of [`lerp_rows`], inlined into each compiled version of its callers.
#[inline(always)]
fn lerp(a: &[f32], b: &[f32], w: f32, out: &mut [f32]) {
    let n = out.len().min(a.len()).min(b.len());
    let (a, b, out) = (&a[..n], &b[..n], &mut out[..n]);
    for k in 0..n {
        out[k] = a[k] + w * (b[k] - a[k]);
    }
}

/// [`BakedClip::sample`] for many times, compiled for AVX2 as well as the baseline.
/// The frame rows and weights of eight times are found together (a vector loop), then
/// their rows are interpolated.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
fn sample_rows(baked: &BakedClip, times: &[f64], poses: &mut [f32]) {
    const GROUP: usize = 8;
    let c = baked.channels;
    for (ts, block) in times.chunks(GROUP).zip(poses.chunks_mut(GROUP * c)) {
        let mut at = [(0usize, 0usize, 0f32); GROUP];
        for (k, &t) in ts.iter().enumerate() {
            at[k] = baked.rows_at(t);
        }
        for (pose, &(row, next, w)) in block.chunks_exact_mut(c).zip(&at) {
            lerp(&baked.data[row..row + c], &baked.data[next..next + c], w, pose);
        }
    }
}

/// A clip baked into poses at a fixed rate.
#[derive(Clone, Debug, PartialEq)]
pub struct BakedClip {
    names: Vec<String>,
    start: f64,
    rate: f64,
    frames: usize,
    channels: usize,
    data: Vec<f32>,
}

/// Why a bake was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BakeError {
    /// The rate is not positive and finite.
    #[error("the bake rate must be a positive finite number of frames per second, found {0}")]
    BadRate(f64),
    /// The range would need more values (frames x channels) than [`MAX_BAKED_VALUES`].
    #[error("baking {seconds} s at {rate} fps needs {frames} frames of {channels} channels; the limit is {MAX_BAKED_VALUES} values (frames x channels)")]
    TooLong {
        /// The range length.
        seconds: f64,
        /// The rate.
        rate: f64,
        /// The frames it would take.
        frames: f64,
        /// The clip's channels.
        channels: usize,
    },
}

impl BakedClip {
    /// Sample `clip` over its range at `rate` frames per second (frame `i` at `start + i / rate`,
    /// the last frame at or after the range end).
    pub fn bake(clip: &Clip, rate: f64) -> Result<BakedClip, BakeError> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(BakeError::BadRate(rate));
        }
        let (start, end) = clip.range();
        let frames_f = ((end - start) * rate - 1e-9).ceil().max(0.0) + 1.0;
        let channels = clip.len();
        let values = frames_f * channels.max(1) as f64;
        if values.is_nan() || values > MAX_BAKED_VALUES as f64 {
            return Err(BakeError::TooLong {
                seconds: end - start,
                rate,
                frames: frames_f,
                channels,
            });
        }
        let frames = frames_f as usize;
        let mut data = Vec::with_capacity(frames * channels);
        let mut cursors = vec![crate::Cursor::default(); channels];
        let mut pose = Pose::for_clip(clip);
        for f in 0..frames {
            let t = start + f as f64 / rate;
            let _ = clip.evaluate_with(t, &mut cursors, &mut pose);
            data.extend(pose.values.iter().map(|&v| v as f32));
        }
        Ok(BakedClip {
            names: clip.names().to_vec(),
            start,
            rate,
            frames,
            channels,
            data,
        })
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Number of channels per frame.
    pub fn len(&self) -> usize {
        self.channels
    }

    /// True without channels.
    pub fn is_empty(&self) -> bool {
        self.channels == 0
    }

    /// Frames per second.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// Time of frame 0.
    pub fn start(&self) -> f64 {
        self.start
    }

    /// Frame `f`'s values.
    pub fn frame(&self, f: usize) -> Option<&[f32]> {
        self.data.get(f * self.channels..(f + 1) * self.channels)
    }

    /// Bytes of pose data.
    pub fn bytes(&self) -> usize {
        4 * self.data.len()
    }

    /// Fill `pose` at time `t`: the two nearest frames, interpolated.
    #[inline]
    pub fn sample(&self, t: f64, pose: &mut [f32]) {
        let n = self.channels.min(pose.len());
        if self.frames == 0 || n == 0 {
            return;
        }
        let (row, next, w) = self.rows_at(t);
        lerp_rows(&self.data[row..row + n], &self.data[next..next + n], w, &mut pose[..n]);
    }

    /// Where the two frames around `t` start in `data`, and the weight of the second.
    /// Needs at least one frame.
    #[inline(always)]
    fn rows_at(&self, t: f64) -> (usize, usize, f32) {
        let last = (self.frames - 1) as f64;
        let f = ((t - self.start) * self.rate).clamp(0.0, last);
        let f = if f.is_nan() { 0.0 } else { f };
        // `f` is in [0, frames - 1], so the signed conversion (one instruction, unlike the
        // unsigned one) is exact.
        let i = (f as i64 as usize).min(self.frames.saturating_sub(2));
        let w = (f - i as f64) as f32;
        let row = i * self.channels;
        let next = if self.frames > 1 { row + self.channels } else { row };
        (row, next, w)
    }

    /// Fill one pose per time into `poses`, laid out pose after pose (`channels()` values
    /// each; `poses` must hold `times.len() * channels()`). The same numbers as
    /// [`sample`](Self::sample) for each time, with one run-time CPU dispatch for the batch
    /// instead of one per pose: the form an engine steps all instances of a clip in.
    ///
    /// ```
    /// # use animcurve::{baked::BakedClip, Channel, Clip, Key};
    /// # let mut clip = Clip::new((0.0, 1.0));
    /// # clip.push("x", Channel::from_keys([Key::new(0.0, 0.0), Key::new(1.0, 2.0)]).unwrap()).unwrap();
    /// let baked = BakedClip::bake(&clip, 10.0).unwrap();
    /// let mut poses = [0.0f32; 2];
    /// baked.sample_many(&[0.25, 0.75], &mut poses);
    /// let mut one = [0.0f32];
    /// baked.sample(0.75, &mut one);
    /// assert_eq!(poses[1], one[0]);
    /// ```
    pub fn sample_many(&self, times: &[f64], poses: &mut [f32]) {
        if self.channels == 0 || self.frames == 0 {
            return;
        }
        sample_rows(self, times, poses);
    }

    /// The baked frames as a clip of raw channels (linear interpolation), for fitting.
    pub fn to_clip(&self) -> Result<Clip, RawError> {
        let end = self.start + (self.frames.saturating_sub(1)) as f64 / self.rate;
        let mut clip = Clip::new((self.start, end));
        for (c, name) in self.names.iter().enumerate() {
            let values: Vec<f64> = (0..self.frames)
                .map(|f| self.data[f * self.channels + c] as f64)
                .collect();
            let raw = RawChannel::new(self.start, self.rate, values, Interpolation::Linear)?;
            // Names were unique in the baked clip, so this cannot collide.
            let _ = clip.push(name.clone(), raw);
        }
        Ok(clip)
    }
}
