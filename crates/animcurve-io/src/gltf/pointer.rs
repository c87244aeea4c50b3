//! `KHR_animation_pointer`: channels whose target is a JSON pointer into the document
//! (`/nodes/0/translation`, `/materials/1/pbrMetallicRoughness/baseColorFactor`, ...).
//!
//! The `gltf` crate's schema requires a target node, so these channels are taken out of
//! the JSON before it is handed over and read here from their samplers:
//! - `/nodes/N/translation|scale|rotation|weights` become the node's own channels and
//!   rotation track (`node.translation.x`, `node.rotation`, ...), so the rig plays them;
//! - any other pointer is its own channel (a scalar property) or one per component
//!   (`/materials/0/emissiveFactor.0` ...);
//! - float outputs interpolate as the sampler says; integer outputs that are not
//!   normalized (int and bool properties) must be STEP, as the extension requires;
//!   normalized ones decode as the core specification's.

use serde_json::Value;

use super::refused;
use crate::FormatError;

const EXTENSION: &str = "KHR_animation_pointer";

/// A pointer channel taken out of the JSON.
pub(super) struct PointerChannel {
    /// Its animation's index.
    pub animation: usize,
    /// The channel's index in the file (for messages).
    pub channel: usize,
    /// Its sampler's index in the animation.
    pub sampler: usize,
    /// The JSON pointer it animates.
    pub pointer: String,
}

/// Take every pointer channel out of `json` (the document), returning them.
pub(super) fn take_pointer_channels(file: &str, json: &mut Value) -> Result<Vec<PointerChannel>, FormatError> {
    let mut out = Vec::new();
    let Some(animations) = json.get_mut("animations").and_then(Value::as_array_mut) else {
        return Ok(out);
    };
    for (a, animation) in animations.iter_mut().enumerate() {
        let Some(channels) = animation.get_mut("channels").and_then(Value::as_array_mut) else {
            continue;
        };
        let mut kept = Vec::with_capacity(channels.len());
        for (c, channel) in std::mem::take(channels).into_iter().enumerate() {
            let target = &channel["target"];
            let is_pointer = target.get("path").and_then(Value::as_str) == Some("pointer");
            if !is_pointer {
                kept.push(channel);
                continue;
            }
            let at = format!("animation {a}, channel {c}");
            let pointer = target["extensions"][EXTENSION]["pointer"].as_str().ok_or_else(|| {
                refused(
                    file,
                    format!("{at}: path 'pointer' without a {EXTENSION} pointer string"),
                )
            })?;
            let sampler = channel["sampler"]
                .as_u64()
                .ok_or_else(|| refused(file, format!("{at}: no sampler index")))?;
            out.push(PointerChannel {
                animation: a,
                channel: c,
                sampler: sampler as usize,
                pointer: pointer.to_string(),
            });
        }
        *channels = kept;
    }
    Ok(out)
}

/// What a pointer animates, as our names see it.
pub(super) enum PointerTarget {
    /// A node's translation, rotation, scale or weights.
    Node { node: usize, property: &'static str },
    /// Anything else, named by the pointer.
    Other,
}

/// The target of `pointer`.
pub(super) fn target(pointer: &str) -> PointerTarget {
    let parts: Vec<&str> = pointer.trim_start_matches('/').split('/').collect();
    match parts.as_slice() {
        ["nodes", n, property] => match (n.parse::<usize>(), *property) {
            (Ok(node), "translation") => PointerTarget::Node {
                node,
                property: "translation",
            },
            (Ok(node), "rotation") => PointerTarget::Node {
                node,
                property: "rotation",
            },
            (Ok(node), "scale") => PointerTarget::Node {
                node,
                property: "scale",
            },
            (Ok(node), "weights") => PointerTarget::Node {
                node,
                property: "weights",
            },
            _ => PointerTarget::Other,
        },
        _ => PointerTarget::Other,
    }
}

/// An output accessor's numbers: `count` elements of `width` components, as f64 (normalized
/// integers decoded as the specification says), and whether they are integers that are
/// not normalized (int and bool properties).
pub(super) fn read_floats(
    file: &str,
    accessor: &::gltf::Accessor,
    buffers: &[Vec<u8>],
    role: &str,
) -> Result<(Vec<f64>, usize, bool), FormatError> {
    use ::gltf::accessor::{DataType, Dimensions};
    super::buffers::check_accessor(file, accessor, buffers, role)?;
    let width = match accessor.dimensions() {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 => 4,
        other => {
            return Err(refused(
                file,
                format!(
                    "accessor {} ({role}) holds {other:?}, which pointer animations are not read for",
                    accessor.index()
                ),
            ))
        }
    };
    let size = accessor.data_type().size();
    let normalized = accessor.normalized();
    let integer = accessor.data_type() != DataType::F32;
    let decode = |b: &[u8]| match accessor.data_type() {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        DataType::I8 if normalized => (b[0] as i8 as f64 / 127.0).max(-1.0),
        DataType::U8 if normalized => b[0] as f64 / 255.0,
        DataType::I16 if normalized => (i16::from_le_bytes([b[0], b[1]]) as f64 / 32767.0).max(-1.0),
        DataType::U16 if normalized => u16::from_le_bytes([b[0], b[1]]) as f64 / 65535.0,
        DataType::I8 => b[0] as i8 as f64,
        DataType::U8 => b[0] as f64,
        DataType::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
    };
    // `count` elements from `offset` in `view` (checked to fit by check_accessor).
    let run = |view: ::gltf::buffer::View, offset: usize, count: usize| {
        let bytes = &buffers[view.buffer().index()];
        let stride = view.stride().unwrap_or(size * width);
        let base = view.offset() + offset;
        let mut out = Vec::with_capacity(count * width);
        for i in 0..count {
            for c in 0..width {
                let at = base + i * stride + c * size;
                out.push(decode(&bytes[at..at + size]));
            }
        }
        out
    };
    let count = accessor.count();
    // A sparse accessor without a view starts from zeros.
    let mut out = match accessor.view() {
        Some(view) => run(view, accessor.offset(), count),
        None => vec![0.0; count * width],
    };
    if let Some(sparse) = accessor.sparse() {
        let values = run(sparse.values().view(), sparse.values().offset(), sparse.count());
        for (index, value) in super::buffers::sparse_indices(&sparse, buffers)
            .into_iter()
            .zip(values.chunks(width))
        {
            let at = index as usize * width;
            out[at..at + width].copy_from_slice(value);
        }
    }
    Ok((out, width, integer && !normalized))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_pointers_are_the_nodes_own_properties() {
        assert!(matches!(
            target("/nodes/3/rotation"),
            PointerTarget::Node {
                node: 3,
                property: "rotation"
            }
        ));
        assert!(matches!(target("/nodes/x/rotation"), PointerTarget::Other));
        assert!(matches!(target("/materials/0/emissiveFactor"), PointerTarget::Other));
    }

    #[test]
    fn pointer_channels_leave_the_json_and_are_listed() {
        let mut json: Value = serde_json::from_str(
            r#"{"animations":[{"channels":[
                {"sampler":0,"target":{"node":0,"path":"translation"}},
                {"sampler":1,"target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":"/materials/0/alphaCutoff"}}}}
            ],"samplers":[]}]}"#,
        )
        .unwrap();
        let taken = take_pointer_channels("f", &mut json).unwrap();
        assert_eq!(taken.len(), 1);
        assert_eq!((taken[0].channel, taken[0].sampler), (1, 1));
        assert_eq!(taken[0].pointer, "/materials/0/alphaCutoff");
        assert_eq!(json["animations"][0]["channels"].as_array().unwrap().len(), 1);
        let mut bad: Value =
            serde_json::from_str(r#"{"animations":[{"channels":[{"sampler":0,"target":{"path":"pointer"}}]}]}"#)
                .unwrap();
        let e = take_pointer_channels("f.gltf", &mut bad).err().unwrap().to_string();
        assert!(
            e.contains("f.gltf: animation 0, channel 0: path 'pointer' without a KHR_animation_pointer pointer"),
            "{e}"
        );
    }
}
