//! One glTF animation as a clip: samplers to keyframe channels and rotation tracks.

use animcurve::rotation::{RotationChannel, RotationInterpolation};
use animcurve::{Channel, Clip, Key, TangentRule};
use glam::DQuat;

use super::buffers::{check_accessor, check_types};
use super::pointer::{read_floats, target, PointerChannel, PointerTarget};
use super::{refused, GltfNode};
use crate::FormatError;

/// What one glTF channel animates.
enum Output {
    Vectors(Vec<[f64; 3]>),
    Rotations(Vec<DQuat>),
    Weights(Vec<f64>),
}

pub(super) fn animation_clip(
    file: &str,
    name: &str,
    animation: &::gltf::Animation,
    root: &::gltf::json::Root,
    nodes: &[GltfNode],
    buffers: &[Vec<u8>],
    pointers: &[&PointerChannel],
) -> Result<Clip, FormatError> {
    use ::gltf::animation::util::ReadOutputs;
    use ::gltf::animation::{Interpolation, Property};
    let mut range: Option<(f64, f64)> = None;
    let mut parts: Vec<Part> = Vec::new();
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
        check_times(file, &at, sampler.input().index(), &times)?;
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
    for p in pointers {
        let at = format!("animation '{name}', channel {} ({})", p.channel, p.pointer);
        let (times, part) = pointer_parts(file, &at, animation, p, nodes, buffers)?;
        let (a, b) = (times[0], times[times.len() - 1]);
        range = Some(range.map_or((a, b), |(x, y)| (x.min(a), y.max(b))));
        parts.extend(part);
    }
    // The range covers the keys and the markers: an exported range may go on past the
    // last key (a sampler stops where its curve holds), and a marker there is still one.
    let markers = extras_markers(animation.extras());
    for &(_, t) in &markers {
        range = Some(range.map_or((t, t), |(a, b)| (a.min(t), b.max(t))));
    }
    let mut clip = Clip::with_range(range.unwrap_or((0.0, 0.0))).map_err(|e| refused(file, e))?;
    for (part_name, part) in parts {
        let pushed = match part {
            PartKind::Scalar(ch) => clip.push(part_name.clone(), ch).map(|_| ()),
            PartKind::Rotation(t) => clip.push_rotation(part_name.clone(), t).map(|_| ()),
        };
        pushed.map_err(|_| refused(file, format!("animation '{name}': two channels animate {part_name}")))?;
    }
    clip.add_markers(markers)
        .map_err(|e| refused(file, format!("animation '{name}': {e}")))?;
    Ok(clip)
}

/// The markers of an animation's `extras` as the export writes them (`{"markers":
/// [{"name": "step", "time": 0.5}, ...]}`, times in seconds). Extras are any
/// application's: a `markers` of any other shape is not ours and is left alone.
fn extras_markers(extras: &::gltf::json::Extras) -> Vec<(String, f64)> {
    let Some(raw) = extras else { return Vec::new() };
    let Ok(serde_json::Value::Object(extras)) = serde_json::from_str(raw.get()) else {
        return Vec::new();
    };
    let Some(serde_json::Value::Array(entries)) = extras.get("markers") else {
        return Vec::new();
    };
    let ours: Option<Vec<(String, f64)>> = entries
        .iter()
        .map(|e| Some((e.get("name")?.as_str()?.to_string(), e.get("time")?.as_f64()?)))
        .collect();
    ours.unwrap_or_default()
}

enum PartKind {
    Scalar(Channel),
    Rotation(RotationChannel),
}

/// A named part of the clip being built.
type Part = (String, PartKind);

/// Key times that are finite and increase, or the refusal naming the accessor.
fn check_times(file: &str, at: &str, accessor: usize, times: &[f64]) -> Result<(), FormatError> {
    if let Some(t) = times.iter().find(|t| !t.is_finite()) {
        return Err(refused(file, format!("{at}: a key time is {t}")));
    }
    if let Some(k) = (1..times.len()).find(|&k| times[k] <= times[k - 1]) {
        return Err(refused(
            file,
            format!(
                "{at}: input accessor {accessor}: times must increase, key {k} is {} after {}",
                times[k],
                times[k - 1]
            ),
        ));
    }
    Ok(())
}

/// A `KHR_animation_pointer` channel's times and the clip parts it makes (see
/// [`super::pointer`]).
fn pointer_parts(
    file: &str,
    at: &str,
    animation: &::gltf::Animation,
    p: &PointerChannel,
    nodes: &[GltfNode],
    buffers: &[Vec<u8>],
) -> Result<(Vec<f64>, Vec<Part>), FormatError> {
    use ::gltf::animation::Interpolation;
    let sampler = animation
        .samplers()
        .nth(p.sampler)
        .ok_or_else(|| refused(file, format!("{at}: sampler {} is not in the animation", p.sampler)))?;
    let (times, width, integer) = read_floats(file, &sampler.input(), buffers, &format!("{at}: input times"))?;
    if width != 1 || integer {
        return Err(refused(
            file,
            format!(
                "{at}: input accessor {} must hold float SCALAR times",
                sampler.input().index()
            ),
        ));
    }
    check_times(file, at, sampler.input().index(), &times)?;
    let (values, width, integer) = read_floats(file, &sampler.output(), buffers, &format!("{at}: output values"))?;
    let how = sampler.interpolation();
    if integer && how != Interpolation::Step {
        return Err(refused(
            file,
            format!("{at}: integer (int or bool) outputs must be STEP, as KHR_animation_pointer requires"),
        ));
    }
    let per_key = if how == Interpolation::CubicSpline { 3 } else { 1 };
    let n = times.len();
    let (base, expected, node_property) = match target(&p.pointer) {
        PointerTarget::Node { node, property } => {
            let node_name = &nodes
                .get(node)
                .ok_or_else(|| {
                    refused(
                        file,
                        format!("{at}: node {node} is not in the file ({} nodes)", nodes.len()),
                    )
                })?
                .name;
            let expected = match property {
                "rotation" => 4,
                "weights" => 1,
                _ => 3,
            };
            (format!("{node_name}.{property}"), expected, Some(property))
        }
        PointerTarget::Other => (p.pointer.clone(), width, None),
    };
    let count = values.len() / width;
    let weights = node_property == Some("weights");
    let targets = if weights { count / (n * per_key).max(1) } else { 1 };
    if width != expected || count != n * per_key * targets || targets == 0 {
        return Err(refused(
            file,
            format!(
                "{at}: output accessor {} has {count} elements of {width} components for {n} times ({} of {expected} expected for {how:?})",
                sampler.output().index(),
                n * per_key * targets,
            ),
        ));
    }
    let mut parts = Vec::new();
    match node_property {
        Some("rotation") => {
            let quats: Vec<DQuat> = values
                .chunks(4)
                .map(|q| DQuat::from_xyzw(q[0], q[1], q[2], q[3]))
                .collect();
            let track = rotation_track(&times, &quats, how).map_err(|e| refused(file, format!("{at}: {e}")))?;
            parts.push((base, PartKind::Rotation(track)));
        }
        Some("weights") => {
            for t in 0..targets {
                let ch = scalar_channel(&times, &values, how, targets, t)?;
                parts.push((format!("{base}.{t}"), PartKind::Scalar(ch)));
            }
        }
        Some(_) => {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                let ch = scalar_channel(&times, &values, how, 3, k)?;
                parts.push((format!("{base}.{axis}"), PartKind::Scalar(ch)));
            }
        }
        None if width == 1 => parts.push((base, PartKind::Scalar(scalar_channel(&times, &values, how, 1, 0)?))),
        None => {
            for k in 0..width {
                let ch = scalar_channel(&times, &values, how, width, k)?;
                parts.push((format!("{base}.{k}"), PartKind::Scalar(ch)));
            }
        }
    }
    Ok((times, parts))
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
