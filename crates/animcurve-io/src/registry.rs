//! One format registry for every front end (CLI, Python, the browser document): a file
//! is recognized by its content (magic bytes, first token), never by its name; the
//! extension of an output path only chooses the writer, and a writer asked for an
//! extension it does not write refuses before anything is written.
//!
//! ```
//! use animcurve_io::registry::{detect, Format};
//! assert_eq!(detect(b"HIERARCHY\nROOT hip"), Some(Format::Bvh));
//! assert_eq!(detect(b"  animation {"), Some(Format::Anim));
//! assert_eq!(detect(b"ACZ4...."), Some(Format::Acz));
//! assert_eq!(detect(b"PNG"), None);
//! let e = animcurve_io::registry::output_format("out.bin".as_ref(), "compress", &[Format::Acz]).unwrap_err();
//! assert_eq!(e.to_string(), "out.bin: compress writes .acz files; name the output with that extension (it has '.bin')");
//! ```

use std::fmt;
use std::path::Path;

use animcurve::Clip;

use crate::gltf::ExternalBuffers;
use crate::{acz, anim, bvh, read_bytes, FormatError};

/// The file formats the project reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// The course's keyframe text (`animation {`).
    Anim,
    /// The course's skeleton text (`balljoint`).
    Skel,
    /// Biovision motion capture (`HIERARCHY`).
    Bvh,
    /// The project's compressed clip (`ACZ4`, `ACZ3`, `ACZ2`, `ACZ1`).
    Acz,
    /// glTF 2.0: binary (`glTF` magic) or JSON (an object with an `asset`).
    Gltf,
    /// OpenUSD's text layer (`#usda 1.0`): splines and quaternion time samples.
    Usda,
    /// Comma-separated samples: a header `time,name,...`, a row per time (written by
    /// `bake` and `convert`; read as [`crate::samples_csv`] says).
    Csv,
}

impl Format {
    /// Every format, in the order messages list them.
    pub const ALL: [Format; 7] = [
        Format::Anim,
        Format::Bvh,
        Format::Acz,
        Format::Gltf,
        Format::Usda,
        Format::Skel,
        Format::Csv,
    ];

    /// Every extension its files are named with (glTF: `.gltf` and `.glb`).
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Format::Gltf => &["gltf", "glb"],
            Format::Anim => &["anim"],
            Format::Skel => &["skel"],
            Format::Bvh => &["bvh"],
            Format::Acz => &["acz"],
            Format::Usda => &["usda"],
            Format::Csv => &["csv"],
        }
    }

    /// Whether its files hold a clip's markers (a glTF's export notes any outside its
    /// range).
    pub fn holds_markers(self) -> bool {
        matches!(self, Format::Anim | Format::Acz | Format::Gltf | Format::Usda)
    }

    /// How its content starts, as messages say it.
    fn signature(self) -> &'static str {
        match self {
            Format::Anim => "an .anim text starting with 'animation'",
            Format::Skel => "a .skel text starting with 'balljoint'",
            Format::Bvh => "a BVH text starting with 'HIERARCHY'",
            Format::Acz => "an .acz starting with 'ACZ4', 'ACZ3', 'ACZ2' or 'ACZ1'",
            Format::Gltf => "a glTF (.glb starting with 'glTF', or .gltf JSON with an \"asset\")",
            Format::Usda => "a USD layer starting with '#usda'",
            Format::Csv => "a .csv table whose header starts with 'time,'",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, ".{}", self.extensions()[0])
    }
}

/// What writing `clip` as `format` leaves out, as a note for the person saving it: its
/// markers, when the format holds none. `None` when nothing is left out.
pub fn markers_left_out(clip: &Clip, format: Format) -> Option<String> {
    let names: Vec<&str> = clip.markers().iter().map(|m| m.name.as_str()).collect();
    (!names.is_empty() && !format.holds_markers())
        .then(|| markers_not_written(&names, ".anim, .acz, glTF and .usda keep markers"))
}

/// The note that the markers `names` are not written, and why ("1 marker (step) is",
/// "2 markers (step, land) are").
pub(crate) fn markers_not_written(names: &[&str], why: &str) -> String {
    let verb = if names.len() == 1 { "is" } else { "are" };
    format!(
        "{} ({}) {verb} not written: {why}",
        animcurve::format::counted(names.len(), "marker"),
        names.join(", ")
    )
}

/// The format of a file's content: the `.acz` magic, or the first word of a text (after
/// white space and a UTF-8 byte order mark). `None` when it is none of the readable ones.
pub fn detect(bytes: &[u8]) -> Option<Format> {
    if [b"ACZ4", b"ACZ3", b"ACZ2", b"ACZ1"]
        .iter()
        .any(|m| bytes.starts_with(*m))
    {
        return Some(Format::Acz);
    }
    if bytes.starts_with(b"glTF") {
        return Some(Format::Gltf);
    }
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    // A USD layer's header is its first line, exactly.
    if text.starts_with(b"#usda ") {
        return Some(Format::Usda);
    }
    if crate::samples_csv::looks_like(text) {
        return Some(Format::Csv);
    }
    let start = text.iter().position(|b| !b.is_ascii_whitespace())?;
    // A JSON object with a glTF `asset` (every glTF has one; it may come after the data).
    if text[start] == b'{' && text[start..].windows(7).any(|w| w == b"\"asset\"") {
        return Some(Format::Gltf);
    }
    let word: Vec<u8> = text[start..]
        .iter()
        .take(16)
        .take_while(|b| b.is_ascii_alphanumeric())
        .copied()
        .collect();
    match word.as_slice() {
        b"HIERARCHY" => Some(Format::Bvh),
        b"animation" => Some(Format::Anim),
        b"balljoint" => Some(Format::Skel),
        _ => None,
    }
}

/// A file's content, parsed by the format its content shows.
#[derive(Clone, Debug)]
pub enum Loaded {
    /// An `.anim` file.
    Anim(anim::AnimFile),
    /// A BVH file (its hierarchy is kept for writing BVH back and for its rig).
    Bvh(bvh::Bvh),
    /// An `.acz` clip.
    Acz(Clip),
    /// A glTF file (every animation, its nodes).
    Gltf(crate::gltf::GltfFile),
    /// A `.usda` layer's splines, quaternion samples and UsdSkel skeleton.
    Usda(crate::usda::UsdaFile),
    /// A `.csv` table of samples.
    Csv(Clip),
}

impl Loaded {
    /// The format it was read as.
    pub fn format(&self) -> Format {
        match self {
            Loaded::Anim(_) => Format::Anim,
            Loaded::Bvh(_) => Format::Bvh,
            Loaded::Acz(_) => Format::Acz,
            Loaded::Gltf(_) => Format::Gltf,
            Loaded::Usda(_) => Format::Usda,
            Loaded::Csv(_) => Format::Csv,
        }
    }

    /// As a clip: `.anim` channels named by index, BVH channels `joint.channel`; errors
    /// name `file`.
    pub fn to_clip(&self, file: &str) -> Result<Clip, FormatError> {
        match self {
            Loaded::Anim(a) => Ok(crate::anim_to_clip(a)),
            Loaded::Bvh(b) => b
                .to_clip()
                .map_err(|e| FormatError::Unsupported(format!("{file}: {e}"))),
            Loaded::Acz(c) => Ok(c.clone()),
            Loaded::Gltf(g) => g
                .animations
                .first()
                .map(|a| a.clip.clone())
                .ok_or_else(|| FormatError::Unsupported(format!("{file}: this glTF has no animations"))),
            Loaded::Usda(u) => Ok(u.clip.clone()),
            Loaded::Csv(c) => Ok(c.clone()),
        }
    }

    /// The clip `animation` names (a glTF's animation by name, or by index as `2`), or
    /// with `None` what [`to_clip`](Self::to_clip) gives; a name for a file without named
    /// animations is refused.
    pub fn clip_named(&self, file: &str, animation: Option<&str>) -> Result<Clip, FormatError> {
        let Some(animation) = animation else {
            return self.to_clip(file);
        };
        let Loaded::Gltf(g) = self else {
            return Err(FormatError::Unsupported(format!(
                "{file}: '#{animation}' picks one of a glTF's animations; this file is not a glTF"
            )));
        };
        g.animation(animation).map(|a| a.clip.clone()).ok_or_else(|| {
            let names: Vec<String> = g.animations.iter().map(|a| format!("'{}'", a.name)).collect();
            FormatError::Unsupported(format!(
                "{file}: no animation '{animation}' (it has {})",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ))
        })
    }
}

/// Parse bytes by their content; `file` names them in errors. `.skel` content is refused
/// here (a skeleton is not a clip: see [`crate::skel`]).
pub fn parse(file: &str, bytes: &[u8]) -> Result<Loaded, FormatError> {
    parse_in(file, bytes, None)
}

/// [`parse`], with the folder a glTF's external buffers are read from.
pub fn parse_in(file: &str, bytes: &[u8], folder: Option<&Path>) -> Result<Loaded, FormatError> {
    parse_with(file, bytes, in_folder(folder))
}

/// [`parse`], with a glTF's external buffers from where `external` says.
pub fn parse_with(file: &str, bytes: &[u8], external: ExternalBuffers<'_>) -> Result<Loaded, FormatError> {
    let text = || crate::utf8_text(file, bytes);
    match detect(bytes) {
        Some(Format::Acz) => Ok(Loaded::Acz(acz::from_bytes(file, bytes)?)),
        Some(Format::Bvh) => Ok(Loaded::Bvh(bvh::parse(file, text()?)?)),
        Some(Format::Anim) => Ok(Loaded::Anim(anim::parse(file, text()?)?)),
        Some(Format::Gltf) => Ok(Loaded::Gltf(crate::gltf::parse_with(file, bytes, external)?)),
        Some(Format::Usda) => Ok(Loaded::Usda(crate::usda::parse(file, text()?)?)),
        Some(Format::Skel) => Err(FormatError::Unsupported(format!(
            "{file}: this is a skeleton (.skel), not an animation; give it where a skeleton is asked for"
        ))),
        Some(Format::Csv) => Ok(Loaded::Csv(crate::samples_csv::parse(file, text()?)?)),
        None => Err(unknown_content(file, bytes)),
    }
}

/// External buffers from `folder`, or from nowhere.
fn in_folder(folder: Option<&Path>) -> ExternalBuffers<'_> {
    folder.map_or(ExternalBuffers::None, ExternalBuffers::Folder)
}

fn unknown_content(file: &str, bytes: &[u8]) -> FormatError {
    let readable: Vec<&str> = [
        Format::Anim,
        Format::Bvh,
        Format::Acz,
        Format::Gltf,
        Format::Usda,
        Format::Csv,
    ]
    .iter()
    .map(|f| f.signature())
    .collect();
    let head: String = String::from_utf8_lossy(&bytes[..bytes.len().min(24)])
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let found = if bytes.iter().all(u8::is_ascii_whitespace) {
        "it is empty".to_string()
    } else {
        format!("it starts with '{}'", head.trim())
    };
    FormatError::Unsupported(format!(
        "{file}: not a file animcurve reads (expected {}); {found}",
        readable.join(", ")
    ))
}

/// A file that can pose a figure, by its content: a course skeleton, a BVH's hierarchy, a
/// glTF's nodes or a `.usda` layer's UsdSkel skeleton.
#[derive(Clone, Debug)]
pub enum LoadedRig {
    /// A `.skel` file.
    Skel(animcurve::skeleton::Skeleton),
    /// A BVH file (its hierarchy is the rig).
    Bvh(bvh::Bvh),
    /// A glTF file (its nodes are the rig).
    Gltf(crate::gltf::GltfFile),
    /// A `.usda` layer's UsdSkel skeleton (its joints are the rig, as a glTF's nodes), and
    /// the layer's clip, which drives it.
    Usda {
        /// The skeleton's joints.
        joints: Vec<crate::nodes::TrsNode>,
        /// The layer's clip.
        clip: Clip,
    },
}

impl LoadedRig {
    /// The rig to pose (the core's one forward kinematics); a glTF's as its first
    /// animation drives it.
    pub fn rig(&self) -> animcurve::rig::Rig {
        match self {
            LoadedRig::Skel(s) => s.rig(),
            LoadedRig::Bvh(b) => b.rig(),
            LoadedRig::Gltf(g) => g.rig_for(
                &g.animations
                    .first()
                    .map(|a| a.clip.clone())
                    .unwrap_or_else(|| Clip::new((0.0, 0.0))),
            ),
            LoadedRig::Usda { joints, clip } => crate::nodes::rig_for(joints, clip),
        }
    }

    /// The rig as `clip` drives it: a glTF's nodes bound to `clip`'s channels by name, a
    /// skeleton's or BVH's by index (by rotation tracks or vectors when the clip has them).
    pub fn rig_for(&self, clip: &Clip) -> animcurve::rig::Rig {
        match self {
            LoadedRig::Gltf(g) => g.rig_for(clip),
            LoadedRig::Usda { joints, .. } => crate::nodes::rig_for(joints, clip),
            other => other.rig().for_clip(clip),
        }
    }
}

/// Parse bytes that hold a rig (`.skel`, BVH or glTF, by content); `file` names them in errors.
pub fn parse_rig(file: &str, bytes: &[u8]) -> Result<LoadedRig, FormatError> {
    parse_rig_in(file, bytes, None)
}

/// [`parse_rig`], with the folder a glTF's external buffers are read from.
pub fn parse_rig_in(file: &str, bytes: &[u8], folder: Option<&Path>) -> Result<LoadedRig, FormatError> {
    parse_rig_with(file, bytes, in_folder(folder))
}

/// [`parse_rig`], with a glTF's external buffers from where `external` says.
pub fn parse_rig_with(file: &str, bytes: &[u8], external: ExternalBuffers<'_>) -> Result<LoadedRig, FormatError> {
    match detect(bytes) {
        Some(Format::Skel) => {
            Ok(LoadedRig::Skel(crate::skel::parse(file, crate::utf8_text(file, bytes)?)?))
        }
        Some(Format::Bvh) => match parse(file, bytes)? {
            Loaded::Bvh(b) => Ok(LoadedRig::Bvh(b)),
            _ => Err(unknown_content(file, bytes)),
        },
        Some(Format::Gltf) => Ok(LoadedRig::Gltf(crate::gltf::parse_with(file, bytes, external)?)),
        Some(Format::Usda) => {
            let layer = crate::usda::parse(file, crate::utf8_text(file, bytes)?)?;
            match layer.skeleton {
                Some(joints) => Ok(LoadedRig::Usda {
                    joints,
                    clip: layer.clip,
                }),
                None => Err(FormatError::Unsupported(format!(
                    "{file}: this USD layer has no UsdSkel Skeleton (with joints) to be a rig"
                ))),
            }
        }
        _ => Err(FormatError::Unsupported(format!(
            "{file}: a rig is a course skeleton (.skel, starting with 'balljoint'), a BVH (starting with 'HIERARCHY'), a glTF or a USD layer with a UsdSkel Skeleton"
        ))),
    }
}

/// Read a rig file by its content.
pub fn load_rig(path: &Path) -> Result<LoadedRig, FormatError> {
    parse_rig_in(&path.display().to_string(), &read_bytes(path)?, path.parent())
}

/// Read a file by its content.
pub fn load(path: &Path) -> Result<Loaded, FormatError> {
    parse_in(&path.display().to_string(), &read_bytes(path)?, path.parent())
}

/// The file a clip path names and the animation it picks: `walk.glb#Run` is `walk.glb`
/// and `Run` when no file has the whole name; any other path is itself and `None`.
pub fn clip_file(path: &Path) -> (std::path::PathBuf, Option<String>) {
    if !path.exists() {
        if let Some((file, animation)) = path.to_string_lossy().rsplit_once('#') {
            return (file.into(), Some(animation.to_string()));
        }
    }
    (path.to_path_buf(), None)
}

/// Read any file the project reads as a clip, by its content. A glTF gives its first
/// animation; `walk.glb#Run` (a name) or `walk.glb#2` (an index) picks another, when no
/// file has that whole name.
pub fn load_clip(path: &Path) -> Result<Clip, FormatError> {
    load_clip_and_format(path).map(|(clip, _)| clip)
}

/// [`load_clip`], with the format the file was read as.
pub fn load_clip_and_format(path: &Path) -> Result<(Clip, Format), FormatError> {
    let (file, animation) = clip_file(path);
    let loaded = load(&file)?;
    let clip = loaded.clip_named(&file.display().to_string(), animation.as_deref())?;
    Ok((clip, loaded.format()))
}

/// The format `command` writes to `path`, chosen by its extension among `writes`; any
/// other extension (or none) is refused, naming what the command writes.
pub fn output_format(path: &Path, command: &str, writes: &[Format]) -> Result<Format, FormatError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if let Some(f) = writes
        .iter()
        .find(|f| ext.as_deref().is_some_and(|e| f.extensions().contains(&e)))
    {
        return Ok(*f);
    }
    let names: Vec<String> = writes
        .iter()
        .map(|f| {
            f.extensions()
                .iter()
                .map(|e| format!(".{e}"))
                .collect::<Vec<_>>()
                .join("/")
        })
        .collect();
    let list = match names.as_slice() {
        [one] => format!("{one} files; name the output with that extension"),
        [init @ .., last] => format!(
            "{} or {last} files; name the output with one of those extensions",
            init.join(", ")
        ),
        [] => "nothing".to_string(),
    };
    let has = ext.map_or_else(|| "no extension".to_string(), |e| format!("'.{e}'"));
    Err(FormatError::Unsupported(format!(
        "{}: {command} writes {list} (it has {has})",
        path.display()
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn content_decides_not_the_name() {
        assert_eq!(detect(b"\xEF\xBB\xBF\r\n\tHIERARCHY"), Some(Format::Bvh));
        assert_eq!(detect(b"animation{"), Some(Format::Anim));
        assert_eq!(detect(b"balljoint root {"), Some(Format::Skel));
        assert_eq!(detect(b"ACZ1"), Some(Format::Acz));
        assert_eq!(detect(b"#usda 1.0\n(\n)"), Some(Format::Usda));
        assert_eq!(detect(b""), None);
        assert_eq!(detect(b"animations {"), None);
        assert_eq!(detect(b"   "), None);
        let e = parse("x.anim", b"\x89PNG\r\n\x1a\n").unwrap_err().to_string();
        assert!(
            e.starts_with("x.anim: not a file animcurve reads (expected an .anim text"),
            "{e}"
        );
        assert!(e.ends_with("it starts with '\u{fffd}PNG'"), "{e}");
        for empty in [&b""[..], b"  \n"] {
            let e = parse("e.anim", empty).unwrap_err().to_string();
            assert!(e.ends_with("); it is empty"), "{e}");
        }
        let e = parse("walker.anim", b"balljoint r { }").unwrap_err().to_string();
        assert!(e.contains("this is a skeleton"), "{e}");
    }

    #[test]
    fn writers_take_only_their_extensions() {
        let two = [Format::Csv, Format::Bvh];
        assert_eq!(output_format(Path::new("a/b.CSV"), "bake", &two).unwrap(), Format::Csv);
        let e = output_format(Path::new("x.anim"), "bake", &two)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "x.anim: bake writes .csv or .bvh files; name the output with one of those extensions (it has '.anim')"
        );
        let e = output_format(Path::new("out"), "fit", &[Format::Anim])
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "out: fit writes .anim files; name the output with that extension (it has no extension)"
        );
    }
}
