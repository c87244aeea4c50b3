//! The array-of-poses form: a clip sampled at a frame rate into one contiguous
//! `frames x channels` block of `f32`.
//!
//! The seed's trade-off, measured in `docs/benchmarks.md`: baked poses are the fastest
//! to play (two rows and a lerp) and the largest to store; channels are the smallest.
//! Evaluation interpolates the two nearest frames linearly and holds the first and
//! last frame outside the baked range.
//!
//! A rotation track is baked as four values per frame (`w x y z`, after the scalar
//! channels), each frame's quaternion in the hemisphere of the frame before, so the lerp
//! of two frames then normalized is the *nlerp* of the shorter arc: at frame times exact
//! (to `f32`), between them off slerp by at most `2 atan2(u sin(th/2), 1 - u + u cos(th/2)) - u th`
//! for a frame-to-frame turn `th` (0.00058 rad at 30 degrees a frame; about `th^3 / 32`). Baking and [`BakedClip::to_clip`] (raw sampled
//! channels back, the input of curve fitting) are the offline side, [`crate::offline::bake`].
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

use crate::runtime::rotation_lanes;
use crate::runtime::table::LineAlignedTable;
use crate::runtime::PlaybackError;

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
            if c > baked.scalars {
                rotation_lanes::normalize(&mut pose[baked.scalars..], rotation_lanes::vector_lanes());
            }
        }
    }
}

/// A clip baked into poses at a fixed rate.
#[derive(Clone, Debug, PartialEq)]
pub struct BakedClip {
    pub(crate) names: Vec<String>,
    pub(crate) start: f64,
    pub(crate) rate: f64,
    pub(crate) frames: usize,
    /// Values per frame: the scalar channels, then four per rotation track.
    pub(crate) channels: usize,
    /// The scalar channels (the rotation tracks' values follow).
    pub(crate) scalars: usize,
    /// The rotation tracks' names.
    pub(crate) rotation_names: Vec<String>,
    pub(crate) data: LineAlignedTable,
}

impl BakedClip {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Number of values per frame (one per scalar channel, four per rotation track).
    pub fn len(&self) -> usize {
        self.channels
    }

    /// Number of rotation tracks (their values follow the scalar channels').
    pub fn rotation_count(&self) -> usize {
        self.rotation_names.len()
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
        if n == self.channels && n > self.scalars {
            rotation_lanes::normalize(&mut pose[self.scalars..n], rotation_lanes::vector_lanes());
        }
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
}

/// A baked clip's per-instance state: none (a time is all it needs); the type is there so
/// every playback form has the same shape.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BakedInstance;

impl crate::runtime::Playback for BakedClip {
    type Instance = BakedInstance;
    type Value = f32;

    fn channels(&self) -> usize {
        self.channels
    }

    fn instance(&self) -> BakedInstance {
        BakedInstance
    }

    fn pose_at(&self, t: f64, _: &mut BakedInstance, pose: &mut [f32]) -> Result<(), PlaybackError> {
        PlaybackError::check("the pose", self.channels, pose.len())?;
        self.sample(t, pose);
        Ok(())
    }

    fn poses_at(&self, times: &[f64], instances: &mut [BakedInstance], poses: &mut [f32]) -> Result<(), PlaybackError> {
        PlaybackError::check_batch(self.channels, times.len(), instances.len(), poses.len())?;
        self.sample_many(times, poses);
        Ok(())
    }
}
