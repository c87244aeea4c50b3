//! The runtime side: the playback forms and what plays them (ozz-animation's `runtime/`,
//! ACL's `decompression/`). Each form is built once on the offline side and read here by
//! many instances at once; each instance keeps its own small state.

pub mod baked;
pub mod compiled;
pub mod compiled_mixer;
pub mod fold;
mod locate;
pub mod packed;
pub(crate) mod rotation_lanes;
mod row_order;
pub(crate) mod scalar_rows;
pub(crate) mod table;

/// The one shape every playback form has: a form is shared and read-only; each playing
/// instance keeps its own [`Instance`](Playback::Instance) (24 bytes for a compiled clip,
/// a few hundred for a packed one, nothing for a baked one), and a pose is one value per
/// channel at a clip time.
///
/// ```
/// use animcurve::runtime::Playback;
/// use animcurve::{baked::BakedClip, compiled::CompiledClip, Channel, Clip, Key};
/// let mut clip = Clip::new((0.0, 1.0));
/// clip.push("x", Channel::from_keys([Key::new(0.0, 0.0), Key::new(1.0, 2.0)]).unwrap()).unwrap();
/// fn at<P: Playback>(form: &P, t: f64) -> Vec<P::Value> {
///     let mut instance = form.instance();
///     let mut pose = vec![P::Value::default(); form.channels()];
///     form.pose_at(t, &mut instance, &mut pose).unwrap();
///     pose
/// }
/// assert_eq!(at(&CompiledClip::compile(&clip), 0.5), [1.0]);
/// assert_eq!(at(&BakedClip::bake(&clip, 10.0).unwrap(), 0.5), [1.0]);
/// let e = CompiledClip::compile(&clip).pose_at(0.5, &mut Default::default(), &mut []).unwrap_err();
/// assert_eq!(e.to_string(), "the pose holds 0 values; it needs 1");
/// ```
pub trait Playback {
    /// One playing instance's state.
    type Instance: Clone + Send;
    /// The number type of a pose (`f32` for the compiled and baked forms, `f64` for packed).
    type Value: Copy + Default;

    /// Values in a pose: one per scalar channel, then four (`w x y z`) per rotation track
    /// (the compiled and baked forms play rotation tracks; the packed form plays channels).
    fn channels(&self) -> usize;

    /// A fresh instance; an instance made for another clip is reset on use, never misread.
    fn instance(&self) -> Self::Instance;

    /// Every channel at clip time `t` into `pose` (exactly [`channels`](Self::channels)
    /// values), moving `instance` there.
    fn pose_at(&self, t: f64, instance: &mut Self::Instance, pose: &mut [Self::Value]) -> Result<(), PlaybackError>;

    /// One pose per time: `poses` holds `times.len()` poses one after another, `instances`
    /// one instance per time. The same numbers as [`pose_at`](Self::pose_at) per time; the
    /// compiled and baked forms do it in batches.
    fn poses_at(
        &self,
        times: &[f64],
        instances: &mut [Self::Instance],
        poses: &mut [Self::Value],
    ) -> Result<(), PlaybackError> {
        let n = self.channels();
        PlaybackError::check_batch(n, times.len(), instances.len(), poses.len())?;
        for ((&t, instance), pose) in times.iter().zip(instances).zip(poses.chunks_exact_mut(n.max(1))) {
            self.pose_at(t, instance, pose)?;
        }
        Ok(())
    }
}

/// A rotation into four `f32` of a pose, `w x y z`.
#[inline]
pub(crate) fn write_rotation(q: glam::DQuat, out: &mut [f32]) {
    out.copy_from_slice(&[q.w as f32, q.x as f32, q.y as f32, q.z as f32]);
}

/// Why a playback call was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlaybackError {
    /// A slice of the wrong length.
    #[error("{what} holds {found} values; it needs {expected}")]
    WrongLength {
        /// Which argument.
        what: &'static str,
        /// The length it needs.
        expected: usize,
        /// The length given.
        found: usize,
    },
}

impl PlaybackError {
    pub(crate) fn check(what: &'static str, expected: usize, found: usize) -> Result<(), PlaybackError> {
        if expected == found {
            Ok(())
        } else {
            Err(PlaybackError::WrongLength { what, expected, found })
        }
    }

    /// `instances` one per time and `poses` a pose per time.
    pub(crate) fn check_batch(
        channels: usize,
        times: usize,
        instances: usize,
        poses: usize,
    ) -> Result<(), PlaybackError> {
        PlaybackError::check("the instances", times, instances)?;
        PlaybackError::check("the poses", times * channels, poses)
    }
}
