//! # animcurve
//!
//! Animation channels and keyframes, after the CSE169 lecture "Channels & Keyframes":
//! keys with tangent rules, cubic Hermite spans with precomputed coefficients,
//! extrapolation on both sides, and fast evaluation for any time.
//!
//! The evaluation contract (what every front end returns for every time) is
//! `docs/semantics.md`; this crate is its reference implementation. It does no file
//! I/O: formats live in `animcurve-io`.
//!
//! ```
//! use animcurve::{Channel, Extrapolation, Key, TangentRule};
//! let ch = Channel::from_keys([
//!     Key::new(0.0, 0.0),
//!     Key::new(1.0, 1.0).rules(TangentRule::Flat, TangentRule::Step),
//!     Key::new(2.0, 0.0),
//! ]).unwrap().with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle);
//! assert_eq!(ch.evaluate(1.5), 1.0);      // held by the step
//! assert_eq!(ch.evaluate_left(2.0), 1.0); // the limit from the left at the end of the step
//! assert_eq!(ch.evaluate(2.0), 0.0);      // the key itself
//! assert_eq!(ch.evaluate(3.5), 1.0);      // the next copy
//! ```
#![warn(missing_docs)]

// The model: keys, channels of every kind, clips, the one time mapping. Both sides use it.
pub mod channel;
pub mod clip;
pub mod compressed;
mod error_free;
pub mod expression;
pub mod extrapolation;
pub mod format;
mod fused;
pub mod handles;
pub mod key;
pub mod limits;
pub mod lookup;
mod prefetch;
pub mod raw;
pub mod rig;
pub mod rotation;
pub mod skeleton;
#[cfg(test)]
mod test_units;
pub mod time;
pub mod vector;

// Building (fit, compress, compile, bake, pack) and playing (sample, decode): data flows
// from the model through `offline` into the `runtime` forms, never back.
pub mod offline;
pub mod runtime;

pub use offline::fit;
pub use runtime::{compiled, compiled_mixer, packed};

/// The array-of-poses form ([`runtime::baked`]), the error of baking it, and a clip sampled
/// into raw channels ([`offline::bake`]).
pub mod baked {
    pub use crate::offline::bake::{sampled, BakeError};
    pub use crate::runtime::baked::*;
}

/// Compression under a tolerance: the chooser and encoders ([`offline::compress`]) and the
/// compressed channel kind they produce ([`compressed`]), under the one name they had.
pub mod compress {
    pub use crate::compressed::{
        CompressError, CompressedChannel, CompressedParts, CompressionReport, Method, DESCRIPTION_BYTES,
    };
    pub use crate::offline::compress::{
        compress, compress_channel, compress_clip, compress_clip_preferring, compress_preferring, Prefer,
    };
}

pub use channel::{Channel, ChannelError, Cursor, Span, SpanSearch};
pub use clip::{
    finite_speed, play_time, step_players, AnyChannel, Clip, ClipError, Event, Marker, NonFiniteSpeed, PlayMode,
    Player, Pose, RootDelta, RootMotion, TooManyEvents, Track,
};
pub use expression::{ExpressionChannel, ExpressionError};
pub use extrapolation::{evaluate_extrapolated, locate, Ends, Extrapolation, KeyRange, Located, Query, UnknownQuery};
pub use format::format_f64;
pub use key::{Key, TangentRule};
pub use raw::{Interpolation, RawChannel, RawError};
pub use runtime::{Playback, PlaybackError};

/// The README's Rust example, compiled and run as a doctest so it cannot go stale.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
