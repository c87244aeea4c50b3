//! Baking: sampling a clip at a frame rate into the frames of a [`BakedClip`] (the runtime
//! form, [`crate::runtime::baked`]), and turning baked frames back into raw channels.

use crate::clip::{Clip, Pose};
use crate::limits::MAX_BAKED_VALUES;
use crate::raw::{Interpolation, RawChannel, RawError};
use crate::runtime::baked::BakedClip;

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
