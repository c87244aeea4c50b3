//! Baking: sampling a clip at a frame rate into the frames of a [`BakedClip`] (the runtime
//! form, [`crate::runtime::baked`]), and turning baked frames back into raw channels.

use crate::clip::{Clip, Pose};
use crate::format::format_f64;
use crate::limits::MAX_BAKED_VALUES;
use crate::raw::{Interpolation, RawChannel, RawError};
use crate::runtime::baked::BakedClip;
use crate::runtime::table::LineAlignedTable;

/// Why a bake was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BakeError {
    /// The rate is not positive and finite.
    #[error("the bake rate must be a positive finite number of frames per second, found {}", format_f64(*.0))]
    BadRate(f64),
    /// The range would need more values (frames x channels) than [`MAX_BAKED_VALUES`].
    #[error(
        "baking {} s at {} fps needs {} frames of {channels} channels; the limit is {MAX_BAKED_VALUES} values (frames x channels)",
        format_f64(*.seconds), format_f64(*.rate), format_f64(*.frames)
    )]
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
        let channels = clip.len() + 4 * clip.rotation_count();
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
        let mut data = LineAlignedTable::zeros(frames * channels);
        let mut cursors = vec![crate::Cursor::default(); clip.len()];
        let mut pose = Pose::for_clip(clip);
        let mut previous = pose.rotations.clone();
        for f in 0..frames {
            let t = start + f as f64 / rate;
            let _ = clip.evaluate_with(t, &mut cursors, &mut pose);
            let (values, rotations) = data[f * channels..(f + 1) * channels].split_at_mut(pose.values.len());
            for (to, &v) in values.iter_mut().zip(&pose.values) {
                *to = v as f32;
            }
            // Each frame in the hemisphere of the one before: the lerp takes the short arc.
            for ((q, before), to) in pose
                .rotations
                .iter()
                .zip(&mut previous)
                .zip(rotations.chunks_exact_mut(4))
            {
                let q = if f > 0 && q.dot(*before) < 0.0 { -*q } else { *q };
                to.copy_from_slice(&[q.w, q.x, q.y, q.z].map(|x| x as f32));
                *before = q;
            }
        }
        Ok(BakedClip {
            names: clip.names().to_vec(),
            start,
            rate,
            frames,
            channels,
            scalars: clip.len(),
            rotation_names: clip.rotation_names().to_vec(),
            data,
        })
    }

    /// The baked frames as a clip of raw channels (linear interpolation), for fitting,
    /// and rotation tracks keyed at the frames (nlerp, as the baked form plays them).
    pub fn to_clip(&self) -> Result<Clip, RawError> {
        let end = self.start + (self.frames.saturating_sub(1)) as f64 / self.rate;
        let mut clip = Clip::new((self.start, end));
        let times: Vec<f64> = (0..self.frames).map(|f| self.start + f as f64 / self.rate).collect();
        for (r, name) in self.rotation_names.iter().enumerate() {
            let at = |f: usize| &self.data[f * self.channels + self.scalars + 4 * r..][..4];
            let values = (0..self.frames)
                .map(|f| {
                    let q = at(f);
                    glam::DQuat::from_xyzw(q[1] as f64, q[2] as f64, q[3] as f64, q[0] as f64)
                })
                .collect();
            // Frames of a bake are finite unit quaternions at increasing times; a track that
            // is not (NaN in the source) is left out rather than failing the scalars.
            if let Ok(track) = crate::rotation::RotationChannel::with_interpolation(
                times.clone(),
                values,
                crate::rotation::RotationInterpolation::Nlerp,
            ) {
                let _ = clip.push_rotation(name.clone(), track);
            }
        }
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
