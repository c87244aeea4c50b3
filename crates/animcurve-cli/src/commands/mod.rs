//! The subcommands, by what they do: `inspect` (info, eval), `build` (fit, bake),
//! `compress`, `convert`, `draw` (plot, pose, demo). Each returns `Err` with a message meant for the user.

mod bake;
mod batch;
mod build;
mod compress;
mod convert;
mod draw;
mod inspect;
mod timing;
mod world;

pub use animcurve_io::rate::Rate;
pub use bake::*;
pub use batch::{batch, BatchArgs};
use build::flag_error;
pub use build::*;
pub use compress::*;
pub use convert::*;
pub use draw::*;
pub use inspect::*;
pub use timing::TimeArgs;

use std::path::Path;

use animcurve::Clip;
use animcurve_io::FormatError;

/// A message for the user; the binary prints it after `animcurve: `.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A file could not be read or written.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// Anything else, already worded for the user.
    #[error("{0}")]
    Message(String),
}

type Result<T> = std::result::Result<T, CliError>;

fn message(text: impl Into<String>) -> CliError {
    CliError::Message(text.into())
}

/// `--euler ORDER` read as an Euler order (for `eval` and `plot`), the refusal naming it.
fn euler_order(order: &str) -> Result<animcurve::rotation::EulerOrder> {
    order.parse().map_err(|e| message(format!("--euler {order}: {e}")))
}

/// Load any file the project reads as a clip, by its content (the registry of
/// `animcurve-io`; the extension does not matter).
pub fn load(path: &Path) -> Result<Clip> {
    Ok(animcurve_io::registry::load_clip(path)?)
}
