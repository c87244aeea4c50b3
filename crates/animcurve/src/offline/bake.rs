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
    /// Samples that cannot be taken or played back (a range that is not one, a NaN where
    /// a channel had no value).
    #[error("{0}")]
    Unplayable(String),
}

/// How many frames `rate` takes over `(start, end)`, frame `i` at `start + i / rate` and
/// the last at or after `end`, within [`MAX_BAKED_VALUES`] for `channels` values a frame.
fn frame_count((start, end): (f64, f64), rate: f64, channels: usize) -> Result<usize, BakeError> {
    if !(rate.is_finite() && rate > 0.0) {
        return Err(BakeError::BadRate(rate));
    }
    let frames = ((end - start) * rate - 1e-9).ceil().max(0.0) + 1.0;
    let values = frames * channels.max(1) as f64;
    if values.is_nan() || values > MAX_BAKED_VALUES as f64 {
        return Err(BakeError::TooLong {
            seconds: end - start,
            rate,
            frames,
            channels,
        });
    }
    Ok(frames as usize)
}

impl BakedClip {
    /// Sample `clip` over its range at `rate` frames per second (frame `i` at `start + i / rate`,
    /// the last frame at or after the range end).
    pub fn bake(clip: &Clip, rate: f64) -> Result<BakedClip, BakeError> {
        let (start, end) = clip.range();
        let channels = clip.len() + 4 * clip.rotation_count();
        let frames = frame_count((start, end), rate, channels)?;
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

/// `clip` sampled at `rate` frames per second over `range` (frames as [`BakedClip::bake`]
/// takes them: frame `i` at `start + i / rate`, the last at or after `end`), in `f64`:
/// each channel a raw channel joined by lines between the frames, each rotation track
/// keyed at the frames (slerp, each in the hemisphere of the one before), the markers
/// kept. What a format that holds samples exactly but no tangents (a glTF for Blender's
/// importer, which drops CUBICSPLINE tangents) is given.
pub fn sampled(clip: &Clip, (start, end): (f64, f64), rate: f64) -> Result<Clip, BakeError> {
    if !(rate.is_finite() && rate > 0.0) {
        return Err(BakeError::BadRate(rate));
    }
    if !(start.is_finite() && end.is_finite() && start <= end) {
        return Err(BakeError::Unplayable(format!(
            "the times to sample must be finite, start <= end; found {} to {}",
            format_f64(start),
            format_f64(end)
        )));
    }
    let frames = frame_count((start, end), rate, clip.len() + 4 * clip.rotation_count())?;
    let times: Vec<f64> = (0..frames).map(|f| start + f as f64 / rate).collect();
    let mut values = vec![Vec::with_capacity(times.len()); clip.len()];
    let mut rotations = vec![Vec::with_capacity(times.len()); clip.rotation_count()];
    let mut cursors = vec![crate::Cursor::default(); clip.len()];
    let mut pose = Pose::for_clip(clip);
    for &t in &times {
        let _ = clip.evaluate_with(t, &mut cursors, &mut pose);
        for (to, &v) in values.iter_mut().zip(&pose.values) {
            to.push(v);
        }
        for (to, &q) in rotations.iter_mut().zip(&pose.rotations) {
            let before = to.last().copied().unwrap_or(q);
            to.push(if q.dot(before) < 0.0 { -q } else { q });
        }
    }
    let last = times.last().copied().unwrap_or(start);
    let mut out = Clip::new((start, last.max(end)));
    let failed = |e: &dyn std::fmt::Display| BakeError::Unplayable(e.to_string());
    for (name, v) in clip.names().iter().zip(values) {
        let raw = RawChannel::new(start, rate, v, Interpolation::Linear).map_err(|e| failed(&e))?;
        out.push(name.clone(), raw).map_err(|e| failed(&e))?;
    }
    for (name, q) in clip.rotation_names().iter().zip(rotations) {
        let track = crate::rotation::RotationChannel::new(times.clone(), q).map_err(|e| failed(&e))?;
        out.push_rotation(name.clone(), track).map_err(|e| failed(&e))?;
    }
    let (first, last) = out.range();
    let markers = clip
        .markers()
        .iter()
        .filter(|m| m.time >= first && m.time <= last)
        .map(|m| (m.name.clone(), m.time))
        .collect();
    out.add_markers(markers).map_err(|e| failed(&e))?;
    Ok(out)
}
