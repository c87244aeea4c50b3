//! The offline side: the work that builds data from channels, done once before playing
//! (ozz-animation's `offline/`, ACL's `compression/`). Fitting keys to samples, choosing a
//! compression for each channel, and building the playback forms (compiling, baking,
//! packing). It reads the model (keys, channels, clips) and writes the model's compressed
//! channels and the runtime's forms; nothing in the model or the runtime calls back here.

pub mod bake;
pub mod compile;
pub mod compress;
pub mod fit;
pub mod pack;
mod rotation_rows;
pub mod world;

use std::fmt;

/// A clip-wide job that failed on one channel: which one, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelFailure<E> {
    /// The channel's name.
    pub channel: String,
    /// What went wrong with it.
    pub error: E,
}

impl<E> ChannelFailure<E> {
    pub(crate) fn new(channel: &str, error: E) -> ChannelFailure<E> {
        ChannelFailure {
            channel: channel.to_string(),
            error,
        }
    }
}

impl<E: fmt::Display> fmt::Display for ChannelFailure<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "channel {}: {}", self.channel, self.error)
    }
}

impl<E: std::error::Error + 'static> std::error::Error for ChannelFailure<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}
