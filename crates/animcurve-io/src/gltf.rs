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
//! Normalized integer outputs (rotations and weights as signed or unsigned bytes or
//! shorts) are decoded as the specification says (`max(c / 127, -1)`, `c / 255`, ...), by
//! the `gltf` crate's reader. A node without a name is `node3` (its index); names that
//! repeat get `#index` appended so channel names stay unique.
//!
//! Bad files are refused naming the animation, channel, sampler or accessor: counts that
//! disagree, times that do not increase, a CUBICSPLINE output of the wrong length, missing
//! or short buffers, views past their buffer.

use std::path::Path;

use animcurve::rotation::{RotationChannel, RotationInterpolation};
use animcurve::{Channel, Clip, Key, TangentRule};
use base64::Engine as _;
use glam::DQuat;

use crate::FormatError;

/// A node's rest transform and place in the hierarchy.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfNode {
    /// Its name as channels call it (unique: see the module notes).
    pub name: String,
    /// Its parent node, if any.
    pub parent: Option<usize>,
    /// Rest translation.
    pub translation: [f64; 3],
    /// Rest rotation.
    pub rotation: DQuat,
    /// Rest scale.
    pub scale: [f64; 3],
}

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

fn refused(file: &str, what: impl std::fmt::Display) -> FormatError {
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
    let gltf = ::gltf::Gltf::from_slice(bytes).map_err(|e| refused(file, format!("not a valid glTF: {e}")))?;
    let buffers = load_buffers(file, &gltf, folder)?;
    let nodes = nodes(&gltf);
    let mut animations = Vec::new();
    for (a, animation) in gltf.animations().enumerate() {
        let name = animation.name().map_or_else(|| format!("animation{a}"), str::to_string);
        let clip = animation_clip(file, &name, &animation, gltf.as_json(), &nodes, &buffers)?;
        animations.push(GltfAnimation { name, clip });
    }
    let skins = skins(file, &gltf, &buffers)?;
    Ok(GltfFile {
        nodes,
        animations,
        skins,
    })
}

/// Every skin with its joints and inverse bind matrices (a MAT4 float accessor, one per joint).
fn skins(file: &str, gltf: &::gltf::Gltf, buffers: &[Vec<u8>]) -> Result<Vec<GltfSkin>, FormatError> {
    use ::gltf::json::accessor::{ComponentType as C, Type as T};
    use ::gltf::json::validation::Checked::Valid;
    let root = gltf.as_json();
    let mut out = Vec::new();
    for (k, skin) in root.skins.iter().enumerate() {
        let at = format!("skin {k}");
        let joints: Vec<usize> = skin.joints.iter().map(|j| j.value()).collect();
        if let Some(bad) = joints.iter().find(|&&j| j >= root.nodes.len()) {
            return Err(refused(
                file,
                format!("{at}: joint node {bad} is not in the file ({} nodes)", root.nodes.len()),
            ));
        }
        let inverse_bind_matrices = match skin.inverse_bind_matrices {
            None => vec![glam::DMat4::IDENTITY; joints.len()],
            Some(index) => {
                let index = index.value();
                let json = root
                    .accessors
                    .get(index)
                    .ok_or_else(|| refused(file, format!("{at}: accessor {index} is not in the file")))?;
                let typed = matches!((&json.component_type, &json.type_), (Valid(c), Valid(T::Mat4)) if c.0 == C::F32);
                if !typed || json.buffer_view.is_some_and(|v| v.value() >= root.buffer_views.len()) {
                    return Err(refused(
                        file,
                        format!("{at}: inverse bind matrices (accessor {index}) must be float MAT4"),
                    ));
                }
                let accessor = gltf
                    .accessors()
                    .nth(index)
                    .ok_or_else(|| refused(file, format!("{at}: accessor {index} is not in the file")))?;
                check_accessor(file, &accessor, buffers, &format!("{at}: inverse bind matrices"))?;
                let unreadable = || refused(file, format!("{at}: its inverse bind matrices cannot be read"));
                let skin = gltf.skins().nth(k).ok_or_else(unreadable)?;
                let reader = skin.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
                let matrices: Vec<glam::DMat4> = reader
                    .read_inverse_bind_matrices()
                    .ok_or_else(unreadable)?
                    .map(|m| glam::Mat4::from_cols_array_2d(&m).as_dmat4())
                    .collect();
                if matrices.len() != joints.len() {
                    return Err(refused(
                        file,
                        format!(
                            "{at}: {} inverse bind matrices for {} joints",
                            matrices.len(),
                            joints.len()
                        ),
                    ));
                }
                matrices
            }
        };
        out.push(GltfSkin {
            name: skin.name.clone().unwrap_or_else(|| format!("skin{k}")),
            joints,
            inverse_bind_matrices,
        });
    }
    Ok(out)
}

/// Every buffer's bytes: the GLB's binary chunk, a data URI, or a file beside this one.
fn load_buffers(file: &str, gltf: &::gltf::Gltf, folder: Option<&Path>) -> Result<Vec<Vec<u8>>, FormatError> {
    let mut out = Vec::new();
    for buffer in gltf.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                refused(
                    file,
                    format!("buffer {i} is the GLB's binary chunk, which the file lacks"),
                )
            })?,
            ::gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let (_, payload) = uri
                    .split_once(";base64,")
                    .ok_or_else(|| refused(file, format!("buffer {i}: a data URI must be base64 (';base64,')")))?;
                base64::engine::general_purpose::STANDARD
                    .decode(payload)
                    .map_err(|e| refused(file, format!("buffer {i}: its data URI is not base64 ({e})")))?
            }
            ::gltf::buffer::Source::Uri(uri) => {
                let folder = folder.ok_or_else(|| {
                    refused(
                        file,
                        format!("buffer {i} is the external file '{uri}', and no folder was given to find it in"),
                    )
                })?;
                let name = percent_decoded(uri);
                let path = folder.join(&name);
                std::fs::read(&path).map_err(|e| {
                    refused(
                        file,
                        format!("buffer {i}: cannot read its file '{}' ({e})", path.display()),
                    )
                })?
            }
        };
        if data.len() < buffer.length() {
            return Err(refused(
                file,
                format!("buffer {i} declares {} bytes but holds {}", buffer.length(), data.len()),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// `%20` and friends in a relative URI, decoded.
fn percent_decoded(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(b) = u8::from_str_radix(&uri[i + 1..i + 3], 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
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

/// Check that an accessor's elements lie inside its view and its view inside its buffer
/// (the reader would otherwise index past them).
fn check_accessor(file: &str, accessor: &::gltf::Accessor, buffers: &[Vec<u8>], role: &str) -> Result<(), FormatError> {
    let i = accessor.index();
    if accessor.sparse().is_some() {
        return Err(refused(
            file,
            format!("accessor {i} ({role}) is sparse, which animations are not read from yet"),
        ));
    }
    let Some(view) = accessor.view() else {
        return Err(refused(
            file,
            format!("accessor {i} ({role}) has no buffer view (sparse-only accessors are not read)"),
        ));
    };
    let buffer = &buffers[view.buffer().index()];
    let view_end = view.offset().checked_add(view.length());
    if view_end.is_none_or(|end| end > buffer.len()) {
        return Err(refused(
            file,
            format!(
                "buffer view {} ({role}) runs past its buffer's {} bytes",
                view.index(),
                buffer.len()
            ),
        ));
    }
    let element = accessor.size();
    let stride = view.stride().unwrap_or(element);
    let needed = match accessor.count() {
        0 => {
            return Err(refused(
                file,
                format!("accessor {i} ({role}) has no elements (glTF needs at least one)"),
            ))
        }
        n => (n - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(element))
            .and_then(|x| x.checked_add(accessor.offset())),
    };
    if needed.is_none_or(|needed| needed > view.length()) {
        return Err(refused(
            file,
            format!(
                "accessor {i} ({role}): {} elements of {element} bytes do not fit its view of {} bytes",
                accessor.count(),
                view.length()
            ),
        ));
    }
    Ok(())
}

/// The element types the specification allows for a sampler's accessors (the `gltf`
/// crate's reader assumes them), and strides no shorter than an element.
fn check_types(
    file: &str,
    at: &str,
    root: &::gltf::json::Root,
    sampler: &::gltf::json::animation::Sampler,
    path: &::gltf::json::validation::Checked<::gltf::json::animation::Property>,
) -> Result<(), FormatError> {
    use ::gltf::json::accessor::{ComponentType as C, Type as T};
    use ::gltf::json::animation::Property as P;
    use ::gltf::json::validation::Checked::Valid;
    let kind = |index: usize| {
        let a = &root.accessors[index];
        match (&a.component_type, &a.type_) {
            (Valid(c), Valid(t)) => Some((c.0, *t)),
            _ => None,
        }
    };
    let (input, output) = (sampler.input.value(), sampler.output.value());
    if kind(input) != Some((C::F32, T::Scalar)) {
        return Err(refused(
            file,
            format!("{at}: input accessor {input} must hold float SCALAR times"),
        ));
    }
    let integers = [C::I8, C::U8, C::I16, C::U16];
    let ok = match (path, kind(output)) {
        (Valid(P::Translation | P::Scale), Some((C::F32, T::Vec3))) => true,
        (Valid(P::Rotation), Some((c, T::Vec4))) => c == C::F32 || integers.contains(&c),
        (Valid(P::MorphTargetWeights), Some((c, T::Scalar))) => c == C::F32 || integers.contains(&c),
        _ => false,
    };
    if !ok {
        let wanted = match path {
            Valid(P::Translation | P::Scale) => "float VEC3",
            Valid(P::Rotation) => "VEC4 of floats or normalized (unsigned) bytes or shorts",
            _ => "SCALAR of floats or normalized (unsigned) bytes or shorts",
        };
        return Err(refused(
            file,
            format!("{at}: output accessor {output} must hold {wanted}"),
        ));
    }
    for index in [input, output] {
        let a = &root.accessors[index];
        let element = match (kind(index), a.buffer_view) {
            (Some((c, t)), Some(_)) => c.size() * t.multiplicity(),
            _ => continue,
        };
        let view = a.buffer_view.map(|v| &root.buffer_views[v.value()]);
        if let Some(stride) = view.and_then(|v| v.byte_stride) {
            if stride.0 < element {
                return Err(refused(
                    file,
                    format!(
                        "{at}: accessor {index}'s view strides {} bytes, less than its {element}-byte elements",
                        stride.0
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// What one glTF channel animates.
enum Output {
    Vectors(Vec<[f64; 3]>),
    Rotations(Vec<DQuat>),
    Weights(Vec<f64>),
}

fn animation_clip(
    file: &str,
    name: &str,
    animation: &::gltf::Animation,
    root: &::gltf::json::Root,
    nodes: &[GltfNode],
    buffers: &[Vec<u8>],
) -> Result<Clip, FormatError> {
    use ::gltf::animation::util::ReadOutputs;
    use ::gltf::animation::{Interpolation, Property};
    let mut range: Option<(f64, f64)> = None;
    let mut parts: Vec<(String, PartKind)> = Vec::new();
    for (c, channel) in animation.channels().enumerate() {
        let at = format!("animation '{name}', channel {c}");
        // The `gltf` crate's validation leaves these unchecked and its accessors unwrap
        // them: check the JSON first.
        use ::gltf::json::validation::Checked;
        let json = &root.animations[animation.index()];
        let target = &json.channels[c].target;
        if target.node.value() >= root.nodes.len() {
            return Err(refused(
                file,
                format!(
                    "{at}: target node {} is not in the file ({} nodes)",
                    target.node.value(),
                    root.nodes.len()
                ),
            ));
        }
        if !matches!(target.path, Checked::Valid(_)) {
            return Err(refused(
                file,
                format!("{at}: the target path is none of translation, rotation, scale, weights"),
            ));
        }
        let sampler_json = &json.samplers[json.channels[c].sampler.value()];
        if !matches!(sampler_json.interpolation, Checked::Valid(_)) {
            return Err(refused(
                file,
                format!(
                    "{at}: sampler {}: the interpolation is none of STEP, LINEAR, CUBICSPLINE",
                    json.channels[c].sampler.value()
                ),
            ));
        }
        for index in [sampler_json.input.value(), sampler_json.output.value()] {
            let Some(accessor) = root.accessors.get(index) else {
                return Err(refused(file, format!("{at}: accessor {index} is not in the file")));
            };
            if !matches!(accessor.component_type, Checked::Valid(_)) || !matches!(accessor.type_, Checked::Valid(_)) {
                return Err(refused(
                    file,
                    format!("{at}: accessor {index} has an unknown component or element type"),
                ));
            }
            if accessor
                .buffer_view
                .is_some_and(|v| v.value() >= root.buffer_views.len())
            {
                return Err(refused(
                    file,
                    format!("{at}: accessor {index}'s buffer view is not in the file"),
                ));
            }
        }
        check_types(file, &at, root, sampler_json, &target.path)?;
        let sampler = channel.sampler();
        let node = target.node.value();
        check_accessor(file, &sampler.input(), buffers, &format!("{at}: input times"))?;
        check_accessor(file, &sampler.output(), buffers, &format!("{at}: output values"))?;
        let reader = channel.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let times: Vec<f64> = reader
            .read_inputs()
            .ok_or_else(|| refused(file, format!("{at}: its input accessor cannot be read as times")))?
            .map(f64::from)
            .collect();
        if let Some(t) = times.iter().find(|t| !t.is_finite()) {
            return Err(refused(file, format!("{at}: a key time is {t}")));
        }
        if let Some(k) = (1..times.len()).find(|&k| times[k] <= times[k - 1]) {
            return Err(refused(
                file,
                format!(
                    "{at}: input accessor {}: times must increase, key {k} is {} after {}",
                    sampler.input().index(),
                    times[k],
                    times[k - 1]
                ),
            ));
        }
        let outputs = reader
            .read_outputs()
            .ok_or_else(|| refused(file, format!("{at}: its output accessor cannot be read")))?;
        let output = match outputs {
            ReadOutputs::Translations(v) => Output::Vectors(v.map(|x| x.map(f64::from)).collect()),
            ReadOutputs::Scales(v) => Output::Vectors(v.map(|x| x.map(f64::from)).collect()),
            ReadOutputs::Rotations(r) => Output::Rotations(
                r.into_f32()
                    .map(|q| DQuat::from_xyzw(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64))
                    .collect(),
            ),
            ReadOutputs::MorphTargetWeights(w) => Output::Weights(w.into_f32().map(f64::from).collect()),
        };
        let cubic = sampler.interpolation() == Interpolation::CubicSpline;
        let per_key = if cubic { 3 } else { 1 };
        let len = match &output {
            Output::Vectors(v) => v.len(),
            Output::Rotations(r) => r.len(),
            Output::Weights(w) => w.len(),
        };
        // Weights: N targets a key (three N for CUBICSPLINE).
        let width = match (&output, times.len()) {
            (Output::Weights(_), 0) => 0,
            (Output::Weights(_), n) => len / (n * per_key),
            _ => 1,
        };
        if times.is_empty() || len != times.len() * per_key * width.max(1) || width == 0 {
            return Err(refused(
                file,
                format!(
                    "{at}: output accessor {} has {len} elements for {} times ({} expected for {:?}{})",
                    sampler.output().index(),
                    times.len(),
                    if matches!(output, Output::Weights(_)) {
                        format!("a multiple of {}", times.len() * per_key)
                    } else {
                        (times.len() * per_key).to_string()
                    },
                    sampler.interpolation(),
                    if cubic {
                        ": in-tangent, value, out-tangent per key"
                    } else {
                        ""
                    }
                ),
            ));
        }
        let (a, b) = (times[0], times[times.len() - 1]);
        range = Some(range.map_or((a, b), |(x, y)| (x.min(a), y.max(b))));
        let how = sampler.interpolation();
        let node_name = &nodes[node].name;
        let property = match channel.target().property() {
            Property::Translation => "translation",
            Property::Rotation => "rotation",
            Property::Scale => "scale",
            Property::MorphTargetWeights => "weights",
        };
        let target = format!("{node_name}.{property}");
        match output {
            Output::Vectors(v) => {
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    let values: Vec<f64> = v.iter().map(|x| x[k]).collect();
                    parts.push((
                        format!("{target}.{axis}"),
                        PartKind::Scalar(scalar_channel(&times, &values, how, 1, 0)?),
                    ));
                }
            }
            Output::Weights(w) => {
                for target_index in 0..width {
                    let ch = scalar_channel(&times, &w, how, width, target_index)?;
                    parts.push((format!("{target}.{target_index}"), PartKind::Scalar(ch)));
                }
            }
            Output::Rotations(r) => {
                let track = rotation_track(&times, &r, how).map_err(|e| refused(file, format!("{at}: {e}")))?;
                parts.push((target, PartKind::Rotation(track)));
            }
        }
    }
    let mut clip = Clip::with_range(range.unwrap_or((0.0, 0.0))).map_err(|e| refused(file, e))?;
    for (part_name, part) in parts {
        let pushed = match part {
            PartKind::Scalar(ch) => clip.push(part_name.clone(), ch).map(|_| ()),
            PartKind::Rotation(t) => clip.push_rotation(part_name.clone(), t).map(|_| ()),
        };
        pushed.map_err(|_| refused(file, format!("animation '{name}': two channels animate {part_name}")))?;
    }
    Ok(clip)
}

enum PartKind {
    Scalar(Channel),
    Rotation(RotationChannel),
}

/// Component `c` of `width` per element as a keyframe channel of the sampler's kind.
fn scalar_channel(
    times: &[f64],
    values: &[f64],
    how: ::gltf::animation::Interpolation,
    width: usize,
    c: usize,
) -> Result<Channel, FormatError> {
    use ::gltf::animation::Interpolation;
    let value = |k: usize, part: usize, per_key: usize| values[(k * per_key + part) * width + c];
    let keys: Vec<Key> = match how {
        Interpolation::Step => times
            .iter()
            .enumerate()
            .map(|(k, &t)| Key::new(t, value(k, 0, 1)).rules(TangentRule::Flat, TangentRule::Step))
            .collect(),
        Interpolation::Linear => times
            .iter()
            .enumerate()
            .map(|(k, &t)| Key::new(t, value(k, 0, 1)).rules(TangentRule::Linear, TangentRule::Linear))
            .collect(),
        // In-tangent, value, out-tangent per key; slopes per second, as our keys take them.
        Interpolation::CubicSpline => times
            .iter()
            .enumerate()
            .map(|(k, &t)| Key::fixed(t, value(k, 1, 3), value(k, 0, 3), value(k, 2, 3)))
            .collect(),
    };
    Channel::from_keys(keys).map_err(|e| FormatError::Unsupported(e.to_string()))
}

fn rotation_track(
    times: &[f64],
    values: &[DQuat],
    how: ::gltf::animation::Interpolation,
) -> Result<RotationChannel, animcurve::rotation::RotationError> {
    use ::gltf::animation::Interpolation;
    match how {
        Interpolation::Step => {
            RotationChannel::with_interpolation(times.to_vec(), values.to_vec(), RotationInterpolation::Step)
        }
        Interpolation::Linear => RotationChannel::new(times.to_vec(), values.to_vec()),
        Interpolation::CubicSpline => {
            let keys: Vec<DQuat> = (0..times.len()).map(|k| values[3 * k + 1]).collect();
            let tangents = (0..times.len()).map(|k| (values[3 * k], values[3 * k + 2])).collect();
            RotationChannel::with_interpolation(times.to_vec(), keys, RotationInterpolation::CubicSpline)?
                .with_tangents(tangents)
        }
    }
}

impl GltfFile {
    /// The node hierarchy as a rig that `clip` (one of this file's animations, or any clip
    /// with the same channel names) drives: every node a joint, parents first, its rest
    /// translation, rotation and scale; `node.translation.*` replace the translation,
    /// `node.rotation` the rotation, `node.scale.*` the scale, as glTF's `T * R * S`.
    pub fn rig_for(&self, clip: &Clip) -> animcurve::rig::Rig {
        use animcurve::rig::{Association, Binding, Motion, PositionChannels, Rig, RigJoint};
        use animcurve::rotation::Axis;
        use animcurve::Track;
        // Parents first: depth first from each root, in file order; a node in a cycle (an
        // invalid file) is left out.
        let mut order = Vec::new();
        let mut placed = vec![None; self.nodes.len()];
        let children = |p: usize| (0..self.nodes.len()).filter(move |&c| self.nodes[c].parent == Some(p));
        for root in (0..self.nodes.len()).filter(|&i| self.nodes[i].parent.is_none()) {
            let mut stack = vec![root];
            while let Some(n) = stack.pop() {
                if placed[n].is_some() {
                    continue;
                }
                placed[n] = Some(order.len());
                order.push(n);
                let mut kids: Vec<usize> = children(n).collect();
                kids.reverse();
                stack.extend(kids);
            }
        }
        let axes = [("x", Axis::X), ("y", Axis::Y), ("z", Axis::Z)];
        let joints = order
            .iter()
            .map(|&n| {
                let node = &self.nodes[n];
                let mut channels = Vec::new();
                for (property, motion) in [
                    ("translation", Motion::Translate as fn(Axis) -> Motion),
                    ("scale", Motion::Scale),
                ] {
                    for (suffix, axis) in axes {
                        if let Some(Track::Scalar(dof)) = clip.track(&format!("{}.{property}.{suffix}", node.name)) {
                            channels.push(Binding {
                                motion: motion(axis),
                                dof,
                            });
                        }
                    }
                }
                if let Some(Track::Rotation(dof)) = clip.track(&format!("{}.rotation", node.name)) {
                    channels.push(Binding {
                        motion: Motion::Orient,
                        dof,
                    });
                }
                RigJoint {
                    name: node.name.clone(),
                    parent: node.parent.and_then(|p| placed[p]),
                    offset: node.translation,
                    channels,
                    rest_rotation: node.rotation,
                    rest_scale: node.scale,
                    ..RigJoint::default()
                }
            })
            .collect();
        Rig {
            joints,
            degrees: false,
            positions: PositionChannels::ReplaceOffset,
            association: Association::Chained,
        }
    }
}
