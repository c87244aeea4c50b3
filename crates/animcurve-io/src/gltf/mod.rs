//! glTF 2.0 import (`.gltf` with external or data-URI buffers, `.glb`): the container is
//! the `gltf` crate's; what the animation means is ours.
//!
//! Every animation becomes a [`Clip`]: a node's `translation` and `scale` three channels
//! (`node.translation.x`, ...), `weights` one per morph target (`node.weights.0`, ...),
//! `rotation` one rotation track (`node.rotation`). Samplers, as the specification says:
//! - `STEP`: each key held until the next (a channel key with a `step` out-rule; a rotation
//!   track of `Step` interpolation).
//! - `LINEAR`: straight lines between keys (keys with `linear` rules); rotations slerp on the
//!   shorter arc.
//! - `CUBICSPLINE`: per key an in-tangent, the value and an out-tangent, per second: the
//!   Hermite of our keys with those fixed slopes, exactly (the span's length scales them in
//!   both); rotations are the components' Hermite, normalized (`CubicSpline`).
//! - Rotation keys are normalized first, as every rotation key is (files hold keys a few
//!   `1e-4` off unit: SimpleSkin's); glTF asks for unit quaternions, so this changes only
//!   such files, by that much.
//! - Outside the key range the value is the end key's (the specification clamps): constant
//!   extrapolation. The clip's range is the animation's first to last key time.
//!
//! `KHR_animation_pointer` channels are read too (`pointer.rs`): a node's properties by
//! pointer become its own channels, any other property a channel named by its pointer.
//!
//! Normalized integer outputs (rotations and weights as signed or unsigned bytes or
//! shorts) are decoded as the specification says (`max(c / 127, -1)`, `c / 255`, ...), by
//! the `gltf` crate's reader. A node without a name is `node3` (its index); names that
//! repeat get `#index` appended so channel names stay unique.
//!
//! Bad files are refused naming the animation, channel, sampler or accessor: counts that
//! disagree, times that do not increase, a CUBICSPLINE output of the wrong length, missing
//! or short buffers, views past their buffer.

use std::path::Path;

use animcurve::Clip;
use glam::DQuat;

use crate::FormatError;

mod animation;
mod buffers;
pub mod export;
mod pointer;
mod skins;

pub use export::{export, ExportOptions, Exported};

use animation::animation_clip;
use buffers::load_buffers;
pub use buffers::{external_buffer_path, given_buffers, ExternalBuffers};
use skins::skins;

/// A node's rest transform and place in the hierarchy (glTF's nodes, USD's joints).
pub use crate::nodes::TrsNode as GltfNode;

/// One animation of a file.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfAnimation {
    /// Its name, or `animation3` (its index).
    pub name: String,
    /// Its channels and rotation tracks.
    pub clip: Clip,
}

/// A skin: the nodes that are its joints and the matrix that takes the mesh into each
/// joint's space at bind time (column-major, as the file has it).
#[derive(Clone, Debug, PartialEq)]
pub struct GltfSkin {
    /// Its name, or `skin3` (its index).
    pub name: String,
    /// Its joints, as node indices.
    pub joints: Vec<usize>,
    /// One inverse bind matrix per joint (identity when the file gives none).
    pub inverse_bind_matrices: Vec<glam::DMat4>,
}

/// What an imported glTF file holds.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfFile {
    /// Every node, in file order.
    pub nodes: Vec<GltfNode>,
    /// Every animation, in file order.
    pub animations: Vec<GltfAnimation>,
    /// Every skin, in file order (kept for writing back and for skinning; the rig is the nodes).
    pub skins: Vec<GltfSkin>,
}

impl GltfFile {
    /// The animation called `name`, or with that index.
    pub fn animation(&self, name: &str) -> Option<&GltfAnimation> {
        self.animations
            .iter()
            .find(|a| a.name == name)
            .or_else(|| name.parse::<usize>().ok().and_then(|i| self.animations.get(i)))
    }
}

pub(crate) fn refused(file: &str, what: impl std::fmt::Display) -> FormatError {
    FormatError::Unsupported(format!("{file}: {what}"))
}

/// Read a `.gltf` or `.glb` file (external buffers relative to its folder).
pub fn load(path: &Path) -> Result<GltfFile, FormatError> {
    let bytes = crate::read_bytes(path)?;
    parse(&path.display().to_string(), &bytes, path.parent())
}

/// Parse `.gltf` JSON or `.glb` bytes; `file` names them in errors, `folder` is where
/// external buffers are looked for (none: only embedded and data-URI buffers).
pub fn parse(file: &str, bytes: &[u8], folder: Option<&Path>) -> Result<GltfFile, FormatError> {
    parse_with(
        file,
        bytes,
        folder.map_or(ExternalBuffers::None, ExternalBuffers::Folder),
    )
}

/// [`parse`], with the external buffers from where `external` says.
pub fn parse_with(file: &str, bytes: &[u8], external: ExternalBuffers<'_>) -> Result<GltfFile, FormatError> {
    // The GLB header's own length, checked here: the `gltf` crate subtracts its 12 bytes
    // from it unchecked.
    if bytes.starts_with(b"glTF") {
        let declared = bytes.get(8..12).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        match declared {
            Some(n) if n >= 12 => {}
            Some(n) => {
                return Err(refused(
                    file,
                    format!("the GLB header says the file is {n} bytes, less than the header's own 12"),
                ))
            }
            None => {
                return Err(refused(
                    file,
                    format!("a GLB header is 12 bytes; the file has {}", bytes.len()),
                ))
            }
        }
    }
    let (gltf, pointers) = document(file, bytes)?;
    let buffers = load_buffers(file, &gltf, external)?;
    let nodes = nodes(&gltf);
    let mut animations = Vec::new();
    for (a, animation) in gltf.animations().enumerate() {
        let name = animation_name(a, &animation);
        let mine: Vec<&pointer::PointerChannel> = pointers.iter().filter(|p| p.animation == a).collect();
        let clip = animation_clip(file, &name, &animation, gltf.as_json(), &nodes, &buffers, &mine)?;
        animations.push(GltfAnimation { name, clip });
    }
    let skins = skins(file, &gltf, &buffers)?;
    Ok(GltfFile {
        nodes,
        animations,
        skins,
    })
}

/// The names of a glTF's animations, in order (`file#name` picks one; an unnamed one is
/// `animation<i>`), read from the document alone: its buffers are not needed. Bytes that
/// are not a glTF are refused.
pub fn animation_names(file: &str, bytes: &[u8]) -> Result<Vec<String>, FormatError> {
    if crate::registry::detect(bytes) != Some(crate::registry::Format::Gltf) {
        return Err(refused(
            file,
            "not a glTF (.gltf or .glb): only a glTF has named animations",
        ));
    }
    let (gltf, _) = document(file, bytes)?;
    Ok(gltf
        .animations()
        .enumerate()
        .map(|(a, animation)| animation_name(a, &animation))
        .collect())
}

/// Animation `a`'s name: its own, or `animation<a>` without one.
fn animation_name(a: usize, animation: &::gltf::Animation<'_>) -> String {
    animation.name().map_or_else(|| format!("animation{a}"), str::to_string)
}

/// The files a `.gltf` names for its buffers (external URIs, as spelled there), for a
/// caller that reads them itself and gives them to [`parse_with`]: none for a `.glb`, a
/// `.gltf` whose buffers are embedded, or bytes that are not a valid glTF (whose refusal
/// [`parse_with`] words).
pub fn external_buffer_uris(bytes: &[u8]) -> Vec<String> {
    let Ok((gltf, _)) = document("", bytes) else {
        return Vec::new();
    };
    gltf.buffers()
        .filter_map(|b| match b.source() {
            ::gltf::buffer::Source::Uri(uri) if !uri.starts_with("data:") => Some(uri.to_string()),
            _ => None,
        })
        .collect()
}

/// The document, with its `KHR_animation_pointer` channels taken out (the `gltf` crate's
/// schema requires a target node) and returned beside it.
fn document(file: &str, bytes: &[u8]) -> Result<(::gltf::Gltf, Vec<pointer::PointerChannel>), FormatError> {
    let invalid = |e: &dyn std::fmt::Display| refused(file, format!("not a valid glTF: {e}"));
    if !bytes.windows(21).any(|w| w == b"KHR_animation_pointer") {
        let gltf = ::gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| invalid(&e))?;
        let document = validated(file, gltf.document.into_json())?;
        return Ok((
            ::gltf::Gltf {
                document,
                blob: gltf.blob,
            },
            Vec::new(),
        ));
    }
    let (json, blob) = if bytes.starts_with(b"glTF") {
        let glb = ::gltf::Glb::from_slice(bytes).map_err(|e| invalid(&e))?;
        (glb.json.into_owned(), glb.bin.map(|b| b.into_owned()))
    } else {
        (bytes.to_vec(), None)
    };
    let mut value: serde_json::Value = serde_json::from_slice(&json).map_err(|e| invalid(&e))?;
    let pointers = pointer::take_pointer_channels(file, &mut value)?;
    let root: ::gltf::json::Root = serde_json::from_value(value).map_err(|e| invalid(&e))?;
    Ok((
        ::gltf::Gltf {
            document: validated(file, root)?,
            blob,
        },
        pointers,
    ))
}

/// The `gltf` crate's validation of `root`, after the one check it indexes without
/// making (a mesh's `POSITION` accessor: past the end, version 1.4.1 panics).
fn validated(file: &str, root: ::gltf::json::Root) -> Result<::gltf::Document, FormatError> {
    use ::gltf::json::validation::Checked;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive.attributes.get(&Checked::Valid(::gltf::Semantic::Positions));
            if let Some(index) = position.filter(|a| a.value() >= root.accessors.len()) {
                return Err(refused(
                    file,
                    format!(
                        "mesh {m}, primitive {p}: its POSITION accessor {} is not in the file ({} accessors)",
                        index.value(),
                        root.accessors.len()
                    ),
                ));
            }
        }
    }
    ::gltf::Document::from_json(root).map_err(|e| refused(file, format!("not a valid glTF: {e}")))
}

/// The nodes with unique names and their parents.
fn nodes(gltf: &::gltf::Gltf) -> Vec<GltfNode> {
    let count = gltf.nodes().count();
    let mut parent = vec![None; count];
    for node in gltf.nodes() {
        for child in node.children() {
            parent[child.index()] = Some(node.index());
        }
    }
    let mut seen = std::collections::HashMap::new();
    gltf.nodes()
        .map(|node| {
            let i = node.index();
            let base = node.name().map_or_else(|| format!("node{i}"), str::to_string);
            let name = if seen.insert(base.clone(), i).is_some() {
                format!("{base}#{i}")
            } else {
                base
            };
            let (t, r, s) = node.transform().decomposed();
            GltfNode {
                name,
                parent: parent[i],
                translation: t.map(f64::from),
                // Normalized, as rotation keys are (f32 data is unit only to its rounding).
                rotation: {
                    let q = DQuat::from_xyzw(r[0] as f64, r[1] as f64, r[2] as f64, r[3] as f64);
                    if q.length() > 0.0 && q.is_finite() {
                        q.normalize()
                    } else {
                        DQuat::IDENTITY
                    }
                },
                scale: s.map(f64::from),
            }
        })
        .collect()
}

impl GltfFile {
    /// The node hierarchy as a rig that `clip` (one of this file's animations, or any clip
    /// with the same channel names) drives: every node a joint, parents first, its rest
    /// translation, rotation and scale; `node.translation.*` replace the translation,
    /// `node.rotation` the rotation (or, without one, the rotation vector
    /// `node.rotvec.x/y/z`, radians, as a compressed clip has it), `node.scale.*` the
    /// scale, as glTF's `T * R * S`.
    pub fn rig_for(&self, clip: &Clip) -> animcurve::rig::Rig {
        crate::nodes::rig_for(&self.nodes, clip)
    }
}
