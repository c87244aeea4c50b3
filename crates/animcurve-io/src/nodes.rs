//! Hierarchies of nodes with a rest translation, rotation and scale (glTF's nodes, a
//! UsdSkel skeleton's joints), and the rig a clip of their channels drives.

use animcurve::Clip;
use glam::DQuat;

/// A node's rest transform and place in the hierarchy.
#[derive(Clone, Debug, PartialEq)]
pub struct TrsNode {
    /// Its name as channels call it (`name.translation.x`): unique within its hierarchy.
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

/// The hierarchy `nodes` as a rig that `clip` drives by its channels' names: every node a
/// joint, parents first (depth first from each root, in the nodes' order; a node in a
/// cycle is left out), its rest translation, rotation and scale;
/// `node.translation.x/y/z` replace the translation, `node.rotation` the rotation (or,
/// without one, the rotation vector `node.rotvec.x/y/z`, radians, as a compressed clip has
/// it), `node.scale.x/y/z` the scale, as glTF's and UsdSkel's `T * R * S`.
pub fn rig_for(nodes: &[TrsNode], clip: &Clip) -> animcurve::rig::Rig {
    use animcurve::rig::{Association, Binding, Motion, PositionChannels, Rig, RigJoint};
    use animcurve::rotation::Axis;
    use animcurve::Track;
    // Parents first: depth first from each root, in file order; a node in a cycle (an
    // invalid file) is left out.
    let mut order = Vec::new();
    let mut placed = vec![None; nodes.len()];
    // Each node's children in order, gathered once (a scan per node is quadratic, and a
    // file may hold very many nodes).
    let mut kids_of = vec![Vec::new(); nodes.len()];
    for (c, node) in nodes.iter().enumerate() {
        if let Some(p) = node.parent.filter(|&p| p < nodes.len()) {
            kids_of[p].push(c);
        }
    }
    for root in (0..nodes.len()).filter(|&i| nodes[i].parent.is_none()) {
        let mut stack = vec![root];
        while let Some(n) = stack.pop() {
            if placed[n].is_some() {
                continue;
            }
            placed[n] = Some(order.len());
            order.push(n);
            stack.extend(kids_of[n].iter().rev());
        }
    }
    let axes = [("x", Axis::X), ("y", Axis::Y), ("z", Axis::Z)];
    let joints = order
        .iter()
        .map(|&n| {
            let node = &nodes[n];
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
            } else {
                // Or its rotation vector (a compressed clip's: rotation_tracks_as_vectors).
                for (suffix, axis) in animcurve::rig::ROTATION_VECTOR_SUFFIXES
                    .iter()
                    .zip([Axis::X, Axis::Y, Axis::Z])
                {
                    if let Some(Track::Scalar(dof)) = clip.track(&format!("{}.{suffix}", node.name)) {
                        channels.push(Binding {
                            motion: Motion::RotationVector(axis),
                            dof,
                        });
                    }
                }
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
