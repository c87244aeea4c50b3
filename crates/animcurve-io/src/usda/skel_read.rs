//! Reading a UsdSkel character: a `Skeleton` prim's joints (paths, parents first) and rest
//! transforms, and the `SkelAnimation` it names (`skel:animationSource`, else the layer's
//! only one) as channels of a clip: per animated joint `name.translation.x/y/z` and
//! `name.scale.x/y/z` (keys joined by lines) and `name.rotation` (slerped), the clip a
//! [`crate::nodes`] rig of the joints plays, as a glTF's nodes do.
//!
//! - A joint is named by its path's last element (the whole path where two share one).
//! - Rest transforms are `restTransforms` (local), else made local from `bindTransforms`
//!   (world), else identity; an animation's value without time samples is its joint's rest.
//! - The layer's `upAxis = "Z"` is turned to Y up (the roots' rest and motion turned
//!   -90 degrees about x: a point `(x, y, z)` is `(x, z, -y)`), and `metersPerUnit` scales
//!   every translation to meters, as glTF's rigs are and as this project writes a layer.
//! - What holds the skeleton (Xform prims above it) is not read: joints are in the
//!   skeleton's space. Blend shapes are skipped.

use std::collections::HashMap;

use glam::{DAffine3, DMat4, DQuat, DVec3};

use super::lexer::{Kind, Lexer, Tok};
use super::values::{array, matrices, time_samples, tuples, Precision};
use crate::nodes::TrsNode;
use crate::text::{ParseError, Position};
use crate::FormatError;

/// A prim of a type this module reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum SkelPrim {
    Skeleton,
    Animation,
}

impl SkelPrim {
    pub(super) fn of_type(name: &str) -> Option<SkelPrim> {
        match name {
            "Skeleton" => Some(SkelPrim::Skeleton),
            "SkelAnimation" => Some(SkelPrim::Animation),
            _ => None,
        }
    }
}

/// An attribute's value without time samples, and its time samples (time code, value).
#[derive(Default)]
pub(super) struct Samples<const N: usize> {
    at: Option<Position>,
    default: Option<Vec<[f64; N]>>,
    timed: Vec<(f64, Vec<[f64; N]>)>,
}

impl<const N: usize> Samples<N> {
    /// How many values the default and each time sample hold.
    fn lengths(&self) -> Vec<usize> {
        self.default
            .iter()
            .map(Vec::len)
            .chain(self.timed.iter().map(|(_, v)| v.len()))
            .collect()
    }
}

/// A `Skeleton` prim as read.
pub(super) struct Skeleton {
    /// The prim's place, then its `joints`' and transforms' (for refusals).
    at: Position,
    joints_at: Option<Position>,
    transforms_at: Option<Position>,
    joints: Option<Vec<String>>,
    rest: Option<Vec<[f64; 16]>>,
    bind: Option<Vec<[f64; 16]>>,
    source: Option<String>,
}

/// A `SkelAnimation` prim as read.
pub(super) struct Animation {
    path: String,
    at: Position,
    joints_at: Option<Position>,
    joints: Option<Vec<String>>,
    translations: Samples<3>,
    rotations: Samples<4>,
    scales: Samples<3>,
}

/// The skeletons and animations of a layer, in file order.
#[derive(Default)]
pub(super) struct SkelPrims {
    skeletons: Vec<Skeleton>,
    animations: Vec<Animation>,
}

impl SkelPrims {
    /// A prim of `kind` at `path` begins: its attributes come next.
    pub(super) fn begin(&mut self, kind: SkelPrim, path: &str, at: Position) {
        match kind {
            SkelPrim::Skeleton => self.skeletons.push(Skeleton {
                at,
                joints_at: None,
                transforms_at: None,
                joints: None,
                rest: None,
                bind: None,
                source: None,
            }),
            SkelPrim::Animation => self.animations.push(Animation {
                path: path.to_string(),
                at,
                joints_at: None,
                joints: None,
                translations: Samples::default(),
                rotations: Samples::default(),
                scales: Samples::default(),
            }),
        }
    }

    /// Read the value of attribute `name` (after its `=`) into the prim of `kind` begun
    /// last, when it is one this module reads; `false` (nothing read) otherwise.
    pub(super) fn attribute(
        &mut self,
        lex: &mut Lexer<'_>,
        kind: SkelPrim,
        value_type: &str,
        name: Tok<'_>,
    ) -> Result<bool, ParseError> {
        let precision = Precision::of(value_type);
        let (base, timed) = match name.text.strip_suffix(".timeSamples") {
            Some(base) => (base, true),
            None => (name.text, false),
        };
        match (kind, base, timed) {
            (SkelPrim::Skeleton, "joints", false) | (SkelPrim::Animation, "joints", false) => {
                let joints = array(lex, "a joint's path (a string)", |t| {
                    (t.kind == Kind::Str).then(|| t.text.to_string())
                })?;
                match kind {
                    SkelPrim::Skeleton => self.skeletons.last_mut().map(|s| {
                        s.joints = Some(joints);
                        s.joints_at = Some(name.at);
                    }),
                    SkelPrim::Animation => self.animations.last_mut().map(|a| {
                        a.joints = Some(joints);
                        a.joints_at = Some(name.at);
                    }),
                };
            }
            (SkelPrim::Skeleton, "restTransforms" | "bindTransforms", false) => {
                let matrices = matrices(lex)?;
                if let Some(s) = self.skeletons.last_mut() {
                    if base == "restTransforms" {
                        s.rest = Some(matrices);
                        s.transforms_at = Some(name.at);
                    } else {
                        s.bind = Some(matrices);
                        s.transforms_at = s.transforms_at.or(Some(name.at));
                    }
                }
            }
            (SkelPrim::Skeleton, "skel:animationSource", false) => {
                // One target, or a list of them (the first is the one USD binds).
                let what = "a path ('</Root/Animation>')";
                let path = |t: &Tok<'_>| {
                    (t.kind == Kind::Str).then(|| t.text.trim_matches(['<', '>']).trim_start_matches('/').to_string())
                };
                let targets = if lex.peek()?.is_some_and(|t| t.is("[")) {
                    array(lex, what, path)?
                } else {
                    let t = lex.expect_any(what)?;
                    vec![path(&t).ok_or_else(|| lex.error_at(Some(t), what))?]
                };
                if let Some(s) = self.skeletons.last_mut() {
                    s.source = targets.into_iter().next();
                }
            }
            (SkelPrim::Animation, "translations" | "scales" | "rotations", _) => {
                // (Not read without the prim `begin` opened: the caller skips the value.)
                let Some(a) = self.animations.last_mut() else {
                    return Ok(false);
                };
                match base {
                    "translations" => read_samples(lex, name.at, timed, precision, &mut a.translations)?,
                    "scales" => read_samples(lex, name.at, timed, precision, &mut a.scales)?,
                    _ => read_samples(lex, name.at, timed, precision, &mut a.rotations)?,
                }
            }
            _ => return Ok(false),
        }
        Ok(true)
    }
}

fn read_samples<const N: usize>(
    lex: &mut Lexer<'_>,
    at: Position,
    timed: bool,
    precision: Precision,
    into: &mut Samples<N>,
) -> Result<(), ParseError> {
    into.at.get_or_insert(at);
    let rounded = |lex: &mut Lexer<'_>| -> Result<Vec<[f64; N]>, ParseError> {
        Ok(tuples::<N>(lex)?
            .into_iter()
            .map(|v| v.map(|c| precision.round(c)))
            .collect())
    };
    if timed {
        into.timed = time_samples(lex, rounded)?;
    } else {
        into.default = Some(rounded(lex)?);
    }
    Ok(())
}

/// The skeleton of a layer as nodes, and the channels and rotation tracks its animation
/// plays them by (times in seconds).
pub(super) struct Character {
    pub nodes: Vec<TrsNode>,
    pub channels: Vec<(String, animcurve::Channel)>,
    pub rotations: Vec<(String, animcurve::rotation::RotationChannel)>,
}

/// How the layer's axes and units become ours.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frame {
    /// The layer says `upAxis = "Z"`.
    pub z_up: bool,
    /// The layer's `metersPerUnit` (USD's fallback 0.01 where it says none).
    pub meters_per_unit: f64,
    /// Time codes per second.
    pub rate: f64,
}

impl Frame {
    /// Z up to Y up: -90 degrees about x.
    fn turn(&self) -> DQuat {
        if self.z_up {
            DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2)
        } else {
            DQuat::IDENTITY
        }
    }
}

/// The layer's first skeleton with joints, and its animation (see the module notes);
/// `None` without one.
pub(super) fn character(file: &str, prims: SkelPrims, frame: Frame) -> Result<Option<Character>, FormatError> {
    let refused = |at: Position, why: String| FormatError::Unsupported(format!("{file}:{at}: {why}"));
    let SkelPrims {
        skeletons,
        mut animations,
    } = prims;
    let Some(skeleton) = skeletons.into_iter().find(|s| s.joints.is_some()) else {
        return Ok(None);
    };
    let paths = skeleton.joints.clone().unwrap_or_default();
    let (mut nodes, index) =
        joint_nodes(&paths).map_err(|why| refused(skeleton.joints_at.unwrap_or(skeleton.at), why))?;
    let rest = rest_transforms(&skeleton, &nodes)
        .map_err(|why| refused(skeleton.transforms_at.unwrap_or(skeleton.at), why))?;
    let turn = frame.turn();
    for (i, (node, m)) in nodes.iter_mut().zip(rest).enumerate() {
        if !(m.matrix3.determinant().abs() > 0.0 && m.is_finite()) {
            return Err(refused(
                skeleton.transforms_at.unwrap_or(skeleton.at),
                format!("joint '{}' ({i}): its rest transform scales to nothing", paths[i]),
            ));
        }
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        node.scale = scale.to_array();
        node.rotation = rotation.normalize();
        node.translation = (translation * frame.meters_per_unit).to_array();
    }
    // The animation the skeleton names, else the layer's only one.
    let only = (animations.len() == 1).then_some(0);
    let animation = match &skeleton.source {
        Some(path) => match animations.iter().position(|a| &a.path == path) {
            Some(i) => Some(i),
            None if only.is_some() => only,
            None => {
                return Err(refused(
                    skeleton.at,
                    format!("skel:animationSource </{path}> names no SkelAnimation of this layer"),
                ))
            }
        },
        None => only,
    };
    let mut out = Character {
        nodes,
        channels: Vec::new(),
        rotations: Vec::new(),
    };
    if let Some(a) = animation.map(|i| animations.swap_remove(i)) {
        animate(&mut out, &index, a, frame, &refused)?;
    }
    // The roots' rest turned to Y up (their motion was turned as it was read).
    for node in out.nodes.iter_mut().filter(|n| n.parent.is_none()) {
        node.translation = (turn * DVec3::from(node.translation)).to_array();
        node.rotation = turn * node.rotation;
    }
    Ok(Some(out))
}

/// Nodes named and parented by the joints' paths (`a`, `a/b`, ...), rest transforms to come,
/// and each path's joint.
fn joint_nodes(paths: &[String]) -> Result<(Vec<TrsNode>, HashMap<&str, usize>), String> {
    let leaf = |p: &str| p.rsplit('/').next().unwrap_or(p).to_string();
    let mut leaves: HashMap<String, usize> = HashMap::new();
    for p in paths {
        *leaves.entry(leaf(p)).or_default() += 1;
    }
    let mut seen: HashMap<&str, usize> = HashMap::with_capacity(paths.len());
    let mut nodes = Vec::with_capacity(paths.len());
    for (i, path) in paths.iter().enumerate() {
        let parent = match path.rsplit_once('/') {
            None => None,
            Some((up, _)) => Some(
                *seen
                    .get(up)
                    .ok_or_else(|| format!("joint '{path}' comes before its parent '{up}' (or it has none)"))?,
            ),
        };
        if seen.insert(path, i).is_some() {
            return Err(format!("joint '{path}' is listed twice"));
        }
        let name = leaf(path);
        nodes.push(TrsNode {
            name: if leaves[&name] > 1 { path.clone() } else { name },
            parent,
            translation: [0.0; 3],
            rotation: DQuat::IDENTITY,
            scale: [1.0; 3],
        });
    }
    Ok((nodes, seen))
}

/// USD's row-vector matrix (rows as written) as an affine transform.
fn affine(m: &[f64; 16]) -> DAffine3 {
    // USD's rows are glam's columns.
    DAffine3::from_mat4(DMat4::from_cols_array(m))
}

/// Each joint's local rest transform (see the module notes).
fn rest_transforms(skeleton: &Skeleton, nodes: &[TrsNode]) -> Result<Vec<DAffine3>, String> {
    let n = nodes.len();
    let check = |what: &str, m: &Vec<[f64; 16]>| {
        if m.len() == n {
            Ok(())
        } else {
            Err(format!(
                "{what} has {} where the skeleton has {}",
                if m.len() == 1 {
                    "1 matrix".to_string()
                } else {
                    format!("{} matrices", m.len())
                },
                animcurve::format::counted(n, "joint")
            ))
        }
    };
    if let Some(rest) = &skeleton.rest {
        check("restTransforms", rest)?;
        return Ok(rest.iter().map(affine).collect());
    }
    if let Some(bind) = &skeleton.bind {
        check("bindTransforms", bind)?;
        let world: Vec<DAffine3> = bind.iter().map(affine).collect();
        return Ok(nodes
            .iter()
            .zip(&world)
            .map(|(node, w)| node.parent.map_or(*w, |p| world[p].inverse() * *w))
            .collect());
    }
    Ok(vec![DAffine3::IDENTITY; n])
}

/// The animation's values: constant ones into the joints' rest (a root's turned with its
/// rest by the caller), time-sampled ones as channels and rotation tracks, a root's turned
/// here.
fn animate(
    out: &mut Character,
    index: &HashMap<&str, usize>,
    a: Animation,
    frame: Frame,
    refused: &dyn Fn(Position, String) -> FormatError,
) -> Result<(), FormatError> {
    let joints = a.joints.clone().unwrap_or_default();
    let targets: Vec<usize> = joints
        .iter()
        .map(|j| {
            index.get(j.as_str()).copied().ok_or_else(|| {
                refused(
                    a.joints_at.unwrap_or(a.at),
                    format!("animation joint '{j}' is not one of the skeleton's"),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    for (attribute, at, lengths) in [
        ("translations", a.translations.at, a.translations.lengths()),
        ("scales", a.scales.at, a.scales.lengths()),
        ("rotations", a.rotations.at, a.rotations.lengths()),
    ] {
        if let Some(found) = lengths.into_iter().find(|&found| found != targets.len()) {
            return Err(refused(
                at.unwrap_or(a.at),
                format!(
                    "{attribute}: a sample has {} where the animation has {}",
                    animcurve::format::counted(found, "value"),
                    animcurve::format::counted(targets.len(), "joint")
                ),
            ));
        }
    }
    let r = &a.rotations;

    let turn = frame.turn();
    let is_root: Vec<bool> = targets.iter().map(|&j| out.nodes[j].parent.is_none()).collect();
    // (Normalized by the rotation track, which refuses a zero one with its index.)
    let quat = |q: &[f64; 4]| DQuat::from_xyzw(q[1], q[2], q[3], q[0]);
    for (what, attribute, samples) in [
        ("translation", "translations", &a.translations),
        ("scale", "scales", &a.scales),
    ] {
        let unit = if what == "translation" {
            frame.meters_per_unit
        } else {
            1.0
        };
        if samples.timed.is_empty() {
            for (&j, v) in targets.iter().zip(samples.default.iter().flatten()) {
                let v = v.map(|c| c * unit);
                if what == "translation" {
                    out.nodes[j].translation = v;
                } else {
                    out.nodes[j].scale = v;
                }
            }
            continue;
        }
        let times: Vec<f64> = samples.timed.iter().map(|(t, _)| t / frame.rate).collect();
        for (k, &j) in targets.iter().enumerate() {
            // In meters, a root's translation turned to Y up; scales as they are.
            let turned = |v: &[f64; 3]| {
                let v = DVec3::from(*v) * unit;
                if is_root[k] && what == "translation" {
                    turn * v
                } else {
                    v
                }
            };
            let values: Vec<DVec3> = samples.timed.iter().map(|(_, v)| turned(&v[k])).collect();
            for (c, axis) in ["x", "y", "z"].iter().enumerate() {
                let keys = times.iter().zip(&values).map(|(&t, v)| {
                    animcurve::Key::new(t, v[c]).rules(animcurve::TangentRule::Linear, animcurve::TangentRule::Linear)
                });
                let channel = animcurve::Channel::from_keys(keys)
                    .map_err(|e| refused(samples.at.unwrap_or(a.at), format!("{attribute}: {e}")))?;
                out.channels
                    .push((format!("{}.{what}.{axis}", out.nodes[j].name), channel));
            }
        }
    }
    if r.timed.is_empty() {
        for (&j, q) in targets.iter().zip(r.default.iter().flatten()) {
            let q = quat(q);
            if !(q.length().is_finite() && q.length() > 0.0) {
                return Err(refused(
                    r.at.unwrap_or(a.at),
                    "rotations: a quaternion of length 0".into(),
                ));
            }
            out.nodes[j].rotation = q.normalize();
        }
        return Ok(());
    }
    let times: Vec<f64> = r.timed.iter().map(|(t, _)| t / frame.rate).collect();
    for (k, &j) in targets.iter().enumerate() {
        let values = r
            .timed
            .iter()
            .map(|(_, v)| if is_root[k] { turn * quat(&v[k]) } else { quat(&v[k]) })
            .collect();
        let track = animcurve::rotation::RotationChannel::new(times.clone(), values)
            .map_err(|e| refused(r.at.unwrap_or(a.at), format!("rotations: {e}")))?;
        out.rotations.push((format!("{}.rotation", out.nodes[j].name), track));
    }
    Ok(())
}
