//! # animcurve-io
//!
//! File formats for [`animcurve`]: the CSE169 course's `.anim` keyframe format (and,
//! in later modules, `.skel`, BVH and glTF). Every reader reports errors as
//! `file:line:column: expected ..., found ...`; every writer saves atomically.
#![warn(missing_docs)]

pub mod anim;
pub mod text;

use std::io::Write;
use std::path::{Path, PathBuf};

pub use text::{ParseError, Position};

/// Why a file could not be read, parsed or written.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The file does not exist.
    #[error("{}: no such file", path.display())]
    NotFound {
        /// The path asked for.
        path: PathBuf,
    },
    /// Reading failed for another reason.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The path.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The text is not valid for its format.
    #[error(transparent)]
    Parse(#[from] ParseError),
    /// Writing failed; the file that was there before is unchanged.
    #[error("{}: cannot save ({source}); the existing file was left unchanged", path.display())]
    Write {
        /// The path.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The data cannot be expressed in the target format.
    #[error("{0}")]
    Unsupported(String),
}

/// Read a whole text file, naming the path in errors.
pub fn read_text(path: &Path) -> Result<String, FormatError> {
    let bytes = std::fs::read(path).map_err(|source| match source.kind() {
        std::io::ErrorKind::NotFound => FormatError::NotFound {
            path: path.to_path_buf(),
        },
        _ => FormatError::Read {
            path: path.to_path_buf(),
            source,
        },
    })?;
    String::from_utf8(bytes).map_err(|e| FormatError::Read {
        path: path.to_path_buf(),
        source: std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (first bad byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        ),
    })
}

/// Write `bytes` to `path` through a temporary file in the same folder and a rename,
/// so that a failure at any point leaves the old file as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    let fail = |source| FormatError::Write {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".animcurve-save-")
        .tempfile_in(dir)
        .map_err(fail)?;
    tmp.write_all(bytes).map_err(fail)?;
    tmp.as_file().sync_all().map_err(fail)?;
    tmp.persist(path).map_err(|e| fail(e.error))?;
    Ok(())
}
