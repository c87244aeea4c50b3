//! OpenUSD's text layers (`.usda`): scalar channels as time splines
//! (`double attr.spline = { hermite, pre: ..., post: ..., knots }`), rotation tracks as
//! `quatd` attributes with time samples. What maps to what is in [`spline`]; the layer's
//! `timeCodesPerSecond` (24 when written here, USD's default) turns seconds into time
//! codes; each attribute's `customData` (`animcurve.name`) keeps the channel's name.
//!
//! - Writing ([`write`]): every channel as keys ([`crate::keyframes`]), then a Hermite
//!   spline with our tangents exactly, jumps as dual-valued knots, each extrapolation
//!   mapped. A slerp rotation track held outside its keys is its keys as time samples
//!   (USD interpolates quaternion samples by slerp on the shorter arc, as ours); any other
//!   track is written as slerp samples halved until within 1e-6 rad, over the clip's range.
//! - A rig and its clip as a `UsdSkel` character ([`skel_text`]): the joints' rest and bind
//!   transforms, and a `SkelAnimation` of per-frame translation, rotation and scale samples,
//!   in a layer that says it is Y up in meters.
//! - Reading ([`parse`]): every `.spline` (Hermite, and Bezier where its tangents are a
//!   third of their segment) and every `quatd`/`quatf`/`quath` attribute's time samples;
//!   the first UsdSkel `Skeleton` as joints ([`UsdaFile::skeleton`], a rig by
//!   [`UsdaFile::rig_for`]) and its `SkelAnimation` as channels (`skel_read`: Z up turned
//!   to Y up, units to meters); other prims and attributes are skipped. What a channel
//!   cannot hold is refused with the place and the reason.

use std::path::Path;

use animcurve::Clip;

use crate::FormatError;

mod lexer;
mod read;
mod skel;
mod skel_read;
pub mod spline;
mod values;
mod write;

pub use read::parse;
pub use skel::skel_text;

/// The clip a layer holds and its time codes per second.
#[derive(Clone, Debug, PartialEq)]
pub struct UsdaFile {
    /// Its channels and rotation tracks, in seconds.
    pub clip: Clip,
    /// The layer's `timeCodesPerSecond` (24 when it says none).
    pub time_codes_per_second: f64,
    /// Its first UsdSkel skeleton's joints, Y up in meters, when it has one (its animation's
    /// channels are in `clip`).
    pub skeleton: Option<Vec<crate::nodes::TrsNode>>,
}

impl UsdaFile {
    /// The skeleton as a rig that `clip` (this layer's, or any with its channel names)
    /// drives, as a glTF's nodes are ([`crate::nodes::rig_for`]); `None` without one.
    pub fn rig_for(&self, clip: &Clip) -> Option<animcurve::rig::Rig> {
        self.skeleton.as_ref().map(|nodes| crate::nodes::rig_for(nodes, clip))
    }
}

/// USD's default time codes per second, and this project's when it writes a layer.
pub const TIME_CODES_PER_SECOND: f64 = 24.0;

/// Read a `.usda` file.
pub fn load(path: &Path) -> Result<UsdaFile, FormatError> {
    let file = path.display().to_string();
    let bytes = crate::read_bytes(path)?;
    parse(&file, crate::utf8_text(&file, &bytes)?)
}

/// The layer's text for `clip`, `rate` time codes per second, and notes on what the layer
/// holds differently.
pub fn to_text(clip: &Clip, rate: f64) -> Result<(String, Vec<String>), FormatError> {
    write::write(clip, rate)
}

/// The samples a second a `UsdSkel` character of `clip` is written with: `asked`, else the
/// clip's own sample rate (a BVH's frames), else 30.
pub fn skeleton_rate(clip: &Clip, asked: Option<f64>) -> f64 {
    asked.or_else(|| clip.sample_rate()).unwrap_or(30.0)
}

/// Write `clip` playing `rig` as a `UsdSkel` character (see [`skel_text`]), `fps` samples a
/// second.
pub fn save_skel(path: &Path, rig: &animcurve::rig::Rig, clip: &Clip, fps: f64, rate: f64) -> Result<(), FormatError> {
    crate::write_atomic(path, skel_text(rig, clip, fps, rate)?.as_bytes())
}

/// Write `clip` as a `.usda` layer (replacing `path` in one rename); returns the notes.
pub fn save(path: &Path, clip: &Clip, rate: f64) -> Result<Vec<String>, FormatError> {
    let (text, notes) = to_text(clip, rate)?;
    crate::write_atomic(path, text.as_bytes())?;
    Ok(notes)
}
