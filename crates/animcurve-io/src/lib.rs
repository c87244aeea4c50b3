//! # animcurve-io
//!
//! File formats for [`animcurve`]: the CSE169 course's `.anim` keyframe format and
//! `.skel` skeleton format (BVH and glTF come next). Every reader reports errors as
//! `file:line:column: expected ..., found ...`; every writer saves atomically.
#![warn(missing_docs)]

pub mod acz;
pub mod anim;
pub mod bvh;
pub(crate) mod curve_keys;
pub mod gltf;
pub mod keyframes;
pub mod nodes;
pub mod rate;
pub mod registry;
pub mod samples_csv;
pub mod skel;
pub mod table;
pub mod text;
pub mod usda;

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
    #[error("{}: cannot save ({source}); {}", path.display(), if *existed { "the existing file was left unchanged" } else { "nothing was written" })]
    Write {
        /// The path.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
        /// Whether a file was there (and is still, unchanged).
        existed: bool,
    },
    /// The data cannot be expressed in the target format.
    #[error("{0}")]
    Unsupported(String),
}

/// The most a path that is not a regular file (a pipe, `/dev/stdin`, a device) is read:
/// such a stream may never end (`/dev/zero`), so it is not read without bound.
pub const MAX_STREAM_BYTES: u64 = 1 << 28;

/// Read a whole file, naming the path in errors. A folder is refused as one; a stream
/// (not a regular file) is read up to [`MAX_STREAM_BYTES`].
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, FormatError> {
    use std::io::Read as _;
    let failed = |source: std::io::Error| match source.kind() {
        std::io::ErrorKind::NotFound => FormatError::NotFound {
            path: path.to_path_buf(),
        },
        _ => FormatError::Read {
            path: path.to_path_buf(),
            source,
        },
    };
    let kind = std::fs::metadata(path).map_err(failed)?.file_type();
    if kind.is_dir() {
        return Err(FormatError::Unsupported(format!(
            "{}: a folder, not a file (`animcurve batch` reads folders)",
            path.display()
        )));
    }
    if kind.is_file() {
        return std::fs::read(path).map_err(failed);
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_STREAM_BYTES + 1).read_to_end(&mut bytes))
        .map_err(failed)?;
    if bytes.len() as u64 > MAX_STREAM_BYTES {
        return Err(FormatError::Unsupported(format!(
            "{}: not a regular file, and more than {} bytes long: not read further",
            path.display(),
            MAX_STREAM_BYTES
        )));
    }
    Ok(bytes)
}

/// `bytes` as UTF-8 text, or the refusal naming `file` and the first bad byte.
pub fn utf8_text<'a>(file: &str, bytes: &'a [u8]) -> Result<&'a str, FormatError> {
    std::str::from_utf8(bytes).map_err(|e| {
        FormatError::Unsupported(format!(
            "{file}: not UTF-8 text (first bad byte at offset {})",
            e.valid_up_to()
        ))
    })
}

/// Read a whole text file, naming the path in errors.
pub fn read_text(path: &Path) -> Result<String, FormatError> {
    let bytes = read_bytes(path)?;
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
///
/// Saving onto a symbolic link writes to the file it points to (atomically, the link
/// kept), as editors do; a chain of links is followed to its end.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    write_atomic_with(path, |tmp| {
        let mut file = std::fs::OpenOptions::new().write(true).truncate(true).open(tmp)?;
        file.write_all(bytes)
    })
}

/// Like [`write_atomic`], for writers that want a path (an image encoder): `write` fills
/// a temporary file that has the same extension as `path`, which then replaces `path` in
/// one rename.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&Path) -> std::io::Result<()>) -> Result<(), FormatError> {
    let existed = path.exists();
    let fail = |source| FormatError::Write {
        path: path.to_path_buf(),
        source,
        existed,
    };
    let target = follow_links(path).map_err(fail)?;
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // Said plainly: the temporary file's own error would name the temporary file. (Other
    // reasons, a folder that cannot be read say, come from making that file.)
    let missing_folder = match std::fs::metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Some(format!("there is no folder {}", dir.display())),
        Ok(m) if !m.is_dir() => Some(format!("{} is not a folder", dir.display())),
        _ => None,
    };
    if let Some(why) = missing_folder {
        return Err(fail(std::io::Error::new(std::io::ErrorKind::NotFound, why)));
    }
    let suffix = target
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let tmp = tempfile::Builder::new()
        .prefix(".animcurve-save-")
        .suffix(&suffix)
        .tempfile_in(dir)
        .map_err(fail)?;
    write(tmp.path()).map_err(fail)?;
    // A temporary file is private (0600); the saved one keeps the old file's mode, or the
    // usual 0644 when it is new.
    let mode = std::fs::metadata(&target)
        .map(|m| m.permissions())
        .ok()
        .or_else(new_file_permissions);
    if let Some(mode) = mode {
        tmp.as_file().set_permissions(mode).map_err(fail)?;
    }
    tmp.as_file().sync_all().map_err(fail)?;
    tmp.persist(&target).map_err(|e| fail(e.error))?;
    Ok(())
}

/// Where a path's chain of symbolic links ends (the path itself when it is no link, or
/// does not exist yet). A relative link is relative to the folder holding it.
fn follow_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut at = path.to_path_buf();
    // Past 40 links the operating system itself gives up (ELOOP); so do we.
    for _ in 0..40 {
        match std::fs::symlink_metadata(&at) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&at)?;
                at = match at.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(at),
        }
    }
    Err(std::io::Error::other("more than 40 symbolic links in a chain"))
}

#[cfg(unix)]
fn new_file_permissions() -> Option<std::fs::Permissions> {
    use std::os::unix::fs::PermissionsExt;
    Some(std::fs::Permissions::from_mode(0o644))
}

/// Elsewhere a temporary file already has ordinary permissions.
#[cfg(not(unix))]
fn new_file_permissions() -> Option<std::fs::Permissions> {
    None
}

/// Locating `../shared/data`, the real files tests read (never copied into the repo).
pub mod shared_data {
    use std::path::PathBuf;

    /// The shared data folder: `$ANIMCURVE_SHARED_DATA`, else `../shared/data` beside
    /// the repository. `None` (with the reason printed, so a skipped test says why)
    /// when it is absent.
    pub fn dir() -> Option<PathBuf> {
        let dir = std::env::var_os("ANIMCURVE_SHARED_DATA")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
        if dir.is_dir() {
            Some(dir)
        } else {
            println!(
                "SKIP: shared data not found at {} (set ANIMCURVE_SHARED_DATA)",
                dir.display()
            );
            None
        }
    }

    /// The shared data file at `path` (e.g. `gltf/Fox.glb`), if it is there.
    pub fn file(path: &str) -> Option<PathBuf> {
        dir().map(|d| d.join(path)).filter(|p| p.is_file())
    }

    /// Every shared BVH capture, read, with its path; prints why when there is none.
    pub fn bvhs() -> Vec<(PathBuf, crate::bvh::Bvh)> {
        let files = files("bvh", "bvh");
        if files.is_empty() {
            println!("SKIP: no BVH files in the shared data");
        }
        files
            .into_iter()
            .map(|p| {
                let b = crate::bvh::load(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                (p, b)
            })
            .collect()
    }

    /// Every file under `sub` of the shared data with extension `ext`, sorted.
    pub fn files(sub: &str, ext: &str) -> Vec<PathBuf> {
        let Some(root) = dir() else { return Vec::new() };
        let mut out = Vec::new();
        let mut stack = vec![root.join(sub)];
        while let Some(d) = stack.pop() {
            let Ok(entries) = std::fs::read_dir(&d) else { continue };
            for e in entries.flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else if p
                    .extension()
                    .and_then(|x| x.to_str())
                    .is_some_and(|x| x.eq_ignore_ascii_case(ext))
                {
                    out.push(p);
                }
            }
        }
        out.sort();
        out
    }
}

/// An `.anim` file as a [`animcurve::Clip`]: channels named by their names (version 2) or
/// their index (`"0"`, `"1"`, ...), its rotation tracks, and the file's range (or the
/// overall key range).
pub fn anim_to_clip(anim: &anim::AnimFile) -> animcurve::Clip {
    // The parser refuses a reversed range and names that repeat, so neither can fail here
    // for a parsed file; a hand-built one with a repeated name loses the repeat.
    let mut clip = animcurve::Clip::new(anim.play_range());
    for (i, ch) in anim.channels.iter().enumerate() {
        let _ = clip.push(anim.channel_name(i), ch.clone());
    }
    for r in &anim.rotations {
        let _ = clip.push_rotation(r.name.clone(), r.channel.clone());
    }
    // The parser keeps markers within the play range.
    for (name, time) in &anim.markers {
        let _ = clip.add_marker(name.clone(), *time);
    }
    clip
}
