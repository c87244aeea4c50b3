//! glTF 2.0 export: a clip and the rig it drives as one glTF animation over the rig's
//! nodes, written as `.glb` or as `.gltf` with its buffer inside (a data URI).
//!
//! - Every joint is a node (its offset, rest rotation and rest scale; a BVH `End Site` a
//!   child node `joint_end`), parents before children, roots in the scene.
//! - A joint's translation, rotation and scale, as the rig's forward kinematics makes
//!   them (`T * R * S`), become samplers: translation and scale from the joint's
//!   channels (the offset added where the rig adds it), rotation as a quaternion track
//!   from its Euler channels, rotation track or rotation vector. `crate::curve_keys` chooses STEP,
//!   LINEAR or CUBICSPLINE for each and where its keys go: a cubic Hermite channel is
//!   written exactly (its tangents are the in- and out-tangents), a curve that no
//!   glTF sampler holds exactly is halved until within float32's precision, sampled
//!   Euler angles are slerped between their samples (noted).
//! - glTF has no extrapolation: the animation covers a stated range (the clip's range
//!   unless given), every cycled, offset or mirrored copy inside it written out as keys,
//!   and the export says so.
//! - Channels no joint uses are left out, and the export says so; so are morph-target
//!   weights (no mesh is written to carry them).
//! - Markers go into the animation's `extras` (`{"markers": [{"name", "time"}]}`), which
//!   three.js gives as `AnimationClip.userData` and `super::animation` reads back.
//!
//! Numbers are float32, as glTF's are: keys and tangents round to about 6e-8 relative.

use std::path::Path;

use animcurve::rig::{Motion, PositionChannels, Rig};
use animcurve::rotation::Axis;
use animcurve::Clip;
use base64::Engine as _;
use serde_json::{json, Value};

use crate::FormatError;

mod curves;

pub use crate::curve_keys::Interpolation;
use crate::curve_keys::Sampler;
use curves::{Component, JointRotation, Vector3};

/// What to export.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// The animation's name.
    pub name: String,
    /// The times the animation covers; `None`: the clip's range.
    pub range: Option<(f64, f64)>,
    /// Frames per second to sample the clip at into LINEAR samplers
    /// ([`animcurve::baked::sampled`], over the range) instead of writing its keys with
    /// tangents: for importers that drop CUBICSPLINE tangents, as Blender's does.
    pub sample_rate: Option<f64>,
}

/// One sampler as written, for reports and tests.
#[derive(Clone, Debug, PartialEq)]
pub struct WrittenSampler {
    /// The node it moves (index into the rig's joints).
    pub joint: usize,
    /// `translation`, `rotation` or `scale`.
    pub path: &'static str,
    /// How it interpolates.
    pub interpolation: Interpolation,
    /// How many keys it has.
    pub keys: usize,
}

/// A glTF document ready to write: its JSON and its one binary buffer.
#[derive(Clone, Debug)]
pub struct Exported {
    json: Value,
    bin: Vec<u8>,
    /// What the file does not hold as the clip has it (one line each).
    pub notes: Vec<String>,
    /// Every sampler written.
    pub samplers: Vec<WrittenSampler>,
}

const AXES: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

/// The float32 bytes of an accessor and how glTF describes it.
struct Accessor {
    kind: &'static str,
    count: usize,
    data: Vec<f32>,
    min_max: Option<(f32, f32)>,
}

/// What one key costs in a glTF file, per interpolation: a float32 time and a quaternion
/// (LINEAR), or a time and a quaternion with its two tangents (CUBICSPLINE).
const LINEAR_KEY_BYTES: usize = 4 + 16;
const CUBIC_KEY_BYTES: usize = 4 + 3 * 16;

/// `clip`'s rotation tracks fitted for a glTF within `tolerance` radians: per track, the
/// smaller file of a slerp fit (LINEAR) and a CUBICSPLINE fit (tangents from the samples'
/// angular velocity). A smooth motion takes cubics, a noisy one lines (measured in
/// docs/benchmarks.md). `progress` counts fits done (two per track).
pub fn fit_rotations_for_gltf(
    clip: &Clip,
    tolerance: f64,
    progress: impl Fn(usize) + Sync,
) -> Result<(Clip, Vec<animcurve::rotation::RotationFitReport>), String> {
    use animcurve::rotation::RotationInterpolation as How;
    let fit =
        |how: How| animcurve::fit::fit_rotation_tracks(clip, tolerance, how, &progress).map_err(|e| e.to_string());
    let (mut lines, mut reports) = fit(How::Linear)?;
    let (cubics, cubic_reports) = fit(How::CubicSpline)?;
    for (i, cubic) in cubic_reports.into_iter().enumerate() {
        if CUBIC_KEY_BYTES * cubic.keys < LINEAR_KEY_BYTES * reports[i].keys {
            lines.replace_rotation(i, cubics.rotations()[i].clone());
            reports[i] = cubic;
        }
    }
    Ok((lines, reports))
}

/// `clip` playing `rig` as a glTF animation (see the module notes).
pub fn export(rig: &Rig, clip: &Clip, options: &ExportOptions) -> Result<Exported, FormatError> {
    let samples;
    let clip = match options.sample_rate {
        None => clip,
        Some(rate) => {
            let range = options.range.unwrap_or_else(|| clip.range());
            samples =
                animcurve::baked::sampled(clip, range, rate).map_err(|e| FormatError::Unsupported(e.to_string()))?;
            &samples
        }
    };
    let (start, end) = options.range.unwrap_or_else(|| clip.range());
    if !(start.is_finite() && end.is_finite() && start <= end) {
        return Err(FormatError::Unsupported(format!(
            "the export range must be two finite times, start <= end; found {start} to {end}"
        )));
    }
    check_bindings(rig, clip)?;
    let mut out = Animation::default();
    let mut approximated: Vec<&str> = Vec::new();
    for (j, joint) in rig.joints.iter().enumerate() {
        let bound = |motion: Motion| joint.channels.iter().find(|b| b.motion == motion);
        let adds = rig.positions == PositionChannels::AddToOffset;
        let translated = joint.channels.iter().any(|b| matches!(b.motion, Motion::Translate(_)));
        let translation = Vector3(std::array::from_fn(|k| match bound(Motion::Translate(AXES[k])) {
            Some(b) => Component::Channel {
                channel: &clip.channels()[b.dof],
                plus: if adds { joint.offset[k] } else { 0.0 },
            },
            None => Component::Constant(if translated && !adds { 0.0 } else { joint.offset[k] }),
        }));
        let scale = Vector3(std::array::from_fn(|k| match bound(Motion::Scale(AXES[k])) {
            Some(b) => Component::Channel {
                channel: &clip.channels()[b.dof],
                plus: 0.0,
            },
            None => Component::Constant(joint.rest_scale[k]),
        }));
        let what = |path: &str| format!("joint '{}' {path}", joint.name);
        if let Some(s) = translation.sampler(start, end, &what("translation"))? {
            out.add(j, "translation", &s);
        }
        if let Some(s) = scale.sampler(start, end, &what("scale"))? {
            out.add(j, "scale", &s);
        }
        if let Some(rotation) = JointRotation::new(rig, joint, clip) {
            let (s, note) = rotation.sampler(start, end, &what("rotation"))?;
            if let Some(note) = note {
                if !approximated.contains(&note) {
                    approximated.push(note);
                }
            }
            out.add(j, "rotation", &s);
        }
    }
    let mut notes: Vec<String> = approximated.iter().map(|n| n.to_string()).collect();
    notes.extend(unused_channels(rig, clip));
    notes.extend(copies_written(clip, start, end));
    out.reach(start as f32, end as f32);
    let (markers, note) = markers_within(clip, start, end, out.channels.is_empty());
    notes.extend(note);
    let (mut json, bin) = document(rig, &options.name, out.accessors, out.samplers, out.channels);
    if !markers.is_empty() {
        json["animations"][0]["extras"] = json!({ "markers": markers });
    }
    Ok(Exported {
        json,
        bin,
        notes,
        samplers: out.written,
    })
}

/// Refused: a binding past the clip's channels or tracks, or two channels for one axis.
fn check_bindings(rig: &Rig, clip: &Clip) -> Result<(), FormatError> {
    for joint in &rig.joints {
        for (i, b) in joint.channels.iter().enumerate() {
            let (have, kind) = if b.motion == Motion::Orient {
                (clip.rotation_count(), "rotation track")
            } else {
                (clip.len(), "channel")
            };
            if b.dof >= have {
                return Err(FormatError::Unsupported(format!(
                    "joint '{}' is driven by value {} of the pose, but the clip has {}; is it the rig's clip?",
                    joint.name,
                    b.dof,
                    animcurve::format::counted(have, kind)
                )));
            }
            let same_axis = matches!(b.motion, Motion::Translate(_) | Motion::Scale(_))
                && joint.channels[..i].iter().any(|o| o.motion == b.motion);
            if same_axis {
                return Err(FormatError::Unsupported(format!(
                    "joint '{}' has two {:?} channels; glTF moves a node by one value per axis",
                    joint.name, b.motion
                )));
            }
        }
    }
    Ok(())
}

/// The note for channels and tracks that no joint uses.
fn unused_channels(rig: &Rig, clip: &Clip) -> Option<String> {
    let mut used = vec![false; clip.len()];
    let mut used_tracks = vec![false; clip.rotation_count()];
    for b in rig.joints.iter().flat_map(|j| &j.channels) {
        let slot = if b.motion == Motion::Orient {
            used_tracks.get_mut(b.dof)
        } else {
            used.get_mut(b.dof)
        };
        if let Some(u) = slot {
            *u = true;
        }
    }
    let unused: Vec<&String> = clip
        .names()
        .iter()
        .zip(&used)
        .chain(clip.rotation_names().iter().zip(&used_tracks))
        .filter(|(_, u)| !**u)
        .map(|(n, _)| n)
        .collect();
    let first: Vec<String> = unused.iter().take(3).map(|n| format!("'{n}'")).collect();
    (!unused.is_empty()).then(|| {
        format!(
            "{} moving no node, not written ({}{})",
            animcurve::format::counted(unused.len(), "channel"),
            first.join(", "),
            if unused.len() > 3 { ", ..." } else { "" }
        )
    })
}

/// The note for channels whose extrapolation reaches into `[start, end]`.
fn copies_written(clip: &Clip, start: f64, end: f64) -> Option<String> {
    use animcurve::Extrapolation::Constant;
    let beyond = |range: Option<(f64, f64)>, (before, after): (animcurve::Extrapolation, animcurve::Extrapolation)| {
        range.is_some_and(|(t0, t1)| (start < t0 && before != Constant) || (end > t1 && after != Constant))
    };
    let count = clip
        .channels()
        .iter()
        .filter(|c| beyond(c.key_range(), c.extrapolation()))
        .count()
        + clip
            .rotations()
            .iter()
            .filter(|r| {
                let range = (!r.is_empty()).then(|| (r.times()[0], r.times()[r.len() - 1]));
                beyond(range, r.extrapolation())
            })
            .count();
    (count > 0).then(|| {
        format!(
            "{} extrapolating past the keys (glTF holds the end values): the copies from {start} to {end} written out as keys",
            animcurve::format::counted(count, "channel")
        )
    })
}

/// The clip's markers as the animation's `extras` holds them (`[{"name", "time"}]`, the
/// times in seconds at full precision: `super::animation` reads them back, and three.js
/// gives them as `AnimationClip.userData.markers`), and the note for those not written:
/// outside `[start, end]`, or all of them when the animation moves nothing (glTF then
/// has no animation to hold them).
fn markers_within(clip: &Clip, start: f64, end: f64, empty: bool) -> (Vec<Value>, Option<String>) {
    let (inside, outside): (Vec<_>, Vec<_>) = clip
        .markers()
        .iter()
        .partition(|m| !empty && m.time >= start && m.time <= end);
    let written = inside
        .iter()
        .map(|m| json!({ "name": m.name, "time": m.time }))
        .collect();
    let names: Vec<&str> = outside.iter().map(|m| m.name.as_str()).collect();
    let note = (!names.is_empty()).then(|| {
        let why = if empty {
            "the animation moves no node".to_string()
        } else {
            format!("outside the exported times {start} to {end}")
        };
        crate::registry::markers_not_written(&names, &why)
    });
    (written, note)
}

/// The animation as it is written: accessors, samplers, channels, and a record of each.
#[derive(Default)]
struct Animation {
    accessors: Vec<Accessor>,
    samplers: Vec<Value>,
    channels: Vec<Value>,
    written: Vec<WrittenSampler>,
}

impl Animation {
    /// Add one sampler's accessors, sampler and channel moving `node`'s `path`.
    fn add<const N: usize>(&mut self, node: usize, path: &'static str, sampler: &Sampler<N>) {
        self.written.push(WrittenSampler {
            joint: node,
            path,
            interpolation: sampler.interpolation,
            keys: sampler.keys.len(),
        });
        let times: Vec<f32> = sampler.keys.iter().map(|k| k.t as f32).collect();
        let min_max = (times[0], times[times.len() - 1]);
        let cubic = sampler.interpolation == Interpolation::CubicSpline;
        let mut data = Vec::with_capacity(sampler.keys.len() * N * if cubic { 3 } else { 1 });
        for k in &sampler.keys {
            // glTF's tangents are per second; the span's length multiplies them when played.
            if cubic {
                data.extend(k.tin.iter().map(|&x| x as f32));
            }
            data.extend(k.v.iter().map(|&x| x as f32));
            if cubic {
                data.extend(k.tout.iter().map(|&x| x as f32));
            }
        }
        let input = self.accessors.len();
        self.accessors.push(Accessor {
            kind: "SCALAR",
            count: times.len(),
            data: times,
            min_max: Some(min_max),
        });
        self.accessors.push(Accessor {
            kind: if N == 4 { "VEC4" } else { "VEC3" },
            count: data.len() / N,
            data,
            min_max: None,
        });
        self.samplers.push(json!({
            "input": input,
            "output": input + 1,
            "interpolation": sampler.interpolation.word(),
        }));
        self.channels.push(json!({
            "sampler": self.samplers.len() - 1,
            "target": { "node": node, "path": path },
        }));
    }

    /// Keys over the whole `[start, end]`: a sampler's keys stop where its curve holds,
    /// and a reader takes the animation's length from the keys (three.js's duration, our
    /// range), so when no sampler reaches an end the first gets a key there holding its
    /// end value (what glTF's clamp shows there anyway; a CUBICSPLINE key's tangents on
    /// the held side, unused before, become 0).
    fn reach(&mut self, start: f32, end: f32) {
        let Some(input) = self
            .samplers
            .first()
            .and_then(|s| s["input"].as_u64())
            .map(|i| i as usize)
        else {
            return;
        };
        let ends = self
            .samplers
            .iter()
            .filter_map(|s| s["input"].as_u64())
            .filter_map(|i| {
                let times = &self.accessors[i as usize].data;
                Some((*times.first()?, *times.last()?))
            });
        let (lo, hi) = ends.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), (x, y)| {
            (a.min(x), b.max(y))
        });
        let cubic = self.samplers[0]["interpolation"] == Interpolation::CubicSpline.word();
        let [times, values] = &mut self.accessors[input..input + 2] else {
            return;
        };
        let n = if values.kind == "VEC4" { 4 } else { 3 };
        let key = if cubic { 3 * n } else { n };
        if hi < end {
            let last = values.data.len() - key;
            let held: Vec<f32> = values.data[last..last + key].to_vec();
            let mut added = held.clone();
            if cubic {
                values.data[last + 2 * n..].fill(0.0);
                added[..n].fill(0.0);
                added[2 * n..].fill(0.0);
            }
            values.data.extend(added);
            times.data.push(end);
        }
        if lo > start {
            let mut added: Vec<f32> = values.data[..key].to_vec();
            if cubic {
                values.data[..n].fill(0.0);
                added[..n].fill(0.0);
                added[2 * n..].fill(0.0);
            }
            values.data.splice(0..0, added);
            times.data.insert(0, start);
        }
        let keys = times.data.len();
        (times.count, values.count) = (keys, values.data.len() / n);
        times.min_max = Some((times.data[0], times.data[keys - 1]));
        self.written[0].keys = keys;
    }
}

/// A float32 as JSON, so that a reader's float32 is the same bits.
fn number(x: f32) -> Value {
    json!(x as f64)
}

/// The document: nodes, scene, the animation, accessors over one buffer.
fn document(
    rig: &Rig,
    name: &str,
    accessors: Vec<Accessor>,
    samplers: Vec<Value>,
    channels: Vec<Value>,
) -> (Value, Vec<u8>) {
    let mut nodes: Vec<Value> = Vec::new();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); rig.joints.len()];
    let mut ends = Vec::new();
    for (j, joint) in rig.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p].push(j);
        }
        if let Some(e) = joint.end {
            ends.push((j, e));
        }
    }
    for (k, (j, _)) in ends.iter().enumerate() {
        children[*j].push(rig.joints.len() + k);
    }
    for (j, joint) in rig.joints.iter().enumerate() {
        let mut node = json!({ "name": joint.name });
        if joint.offset != [0.0; 3] {
            node["translation"] = Value::Array(joint.offset.iter().map(|&x| number(x as f32)).collect());
        }
        let q = joint.rest_rotation.normalize();
        if q != glam::DQuat::IDENTITY {
            node["rotation"] = Value::Array(q.to_array().iter().map(|&x| number(x as f32)).collect());
        }
        if joint.rest_scale != [1.0; 3] {
            node["scale"] = Value::Array(joint.rest_scale.iter().map(|&x| number(x as f32)).collect());
        }
        if !children[j].is_empty() {
            node["children"] = json!(children[j]);
        }
        nodes.push(node);
    }
    for (j, e) in &ends {
        nodes.push(json!({
            "name": format!("{}_end", rig.joints[*j].name),
            "translation": e.iter().map(|&x| number(x as f32)).collect::<Vec<_>>(),
        }));
    }
    let roots: Vec<usize> = (0..rig.joints.len())
        .filter(|&j| rig.joints[j].parent.is_none())
        .collect();
    let mut bin = Vec::new();
    let mut views = Vec::new();
    let mut accessors_json = Vec::new();
    for (i, a) in accessors.iter().enumerate() {
        let offset = bin.len();
        bin.extend(a.data.iter().flat_map(|x| x.to_le_bytes()));
        views.push(json!({ "buffer": 0, "byteOffset": offset, "byteLength": a.data.len() * 4 }));
        let mut accessor = json!({
            "bufferView": i,
            "componentType": 5126,
            "count": a.count,
            "type": a.kind,
        });
        if let Some((lo, hi)) = a.min_max {
            accessor["min"] = json!([number(lo)]);
            accessor["max"] = json!([number(hi)]);
        }
        accessors_json.push(accessor);
    }
    let mut json = json!({
        "asset": { "version": "2.0", "generator": concat!("animcurve ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": roots }],
        "nodes": nodes,
    });
    if !channels.is_empty() {
        json["animations"] = json!([{ "name": name, "channels": channels, "samplers": samplers }]);
        json["accessors"] = Value::Array(accessors_json);
        json["bufferViews"] = Value::Array(views);
        json["buffers"] = json!([{ "byteLength": bin.len() }]);
    }
    (json, bin)
}

impl Exported {
    /// The document as `.glb` bytes: the JSON chunk, then the binary chunk.
    pub fn to_glb(&self) -> Vec<u8> {
        let mut text = serde_json::to_vec(&self.json).expect("JSON values serialize");
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let has_bin = !self.bin.is_empty();
        let total = 12 + 8 + text.len() + if has_bin { 8 + bin.len() } else { 0 };
        let mut out = Vec::with_capacity(total);
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((text.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(text);
        if has_bin {
            out.extend((bin.len() as u32).to_le_bytes());
            out.extend(b"BIN\0");
            out.extend(bin);
        }
        out
    }

    /// The document as `.gltf` JSON text, its buffer inside as a base64 data URI.
    pub fn to_gltf(&self) -> String {
        let mut json = self.json.clone();
        if let Some(buffer) = json.get_mut("buffers").and_then(|b| b.get_mut(0)) {
            buffer["uri"] = json!(format!(
                "data:application/octet-stream;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(&self.bin)
            ));
        }
        serde_json::to_string_pretty(&json).expect("JSON values serialize")
    }

    /// Write `.glb` or `.gltf` (by `path`'s extension), replacing the file in one rename.
    pub fn save(&self, path: &Path) -> Result<(), FormatError> {
        let glb = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
        let bytes = if glb {
            self.to_glb()
        } else {
            self.to_gltf().into_bytes()
        };
        crate::write_atomic(path, &bytes)
    }
}
