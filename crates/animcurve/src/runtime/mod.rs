//! The runtime side: the playback forms and what plays them (ozz-animation's `runtime/`,
//! ACL's `decompression/`). Each form is built once on the offline side and read here by
//! many instances at once; each instance keeps its own small state.

pub mod baked;
pub mod compiled;
pub mod packed;
