//! Layers of compiled clips on one instance: the runtime twin of [`crate::clip::mixer::Mixer`]
//! for engines that play [`CompiledClip`]s. Every layer's clip has the same pose layout
//! (scalar channels, then `w x y z` per rotation track); the engine gives each layer its
//! own clip time (its players, its sync) and the mixer writes one pose, in `f32`.
//!
//! Layers apply in order to a pose that starts as the bottom layer's own (at its weight
//! over the rest pose: values 0, rotations the identity). A layer's weight `w` (times its
//! mask's factor for the column, 0 to 1), with `a` the pose so far and `b` the layer's:
//!
//! - **override**: a value becomes `a + w (b - a)`; a rotation the normalized
//!   `a + w (b' - a)`, `b'` in `a`'s hemisphere (nlerp: the `f64` mixer's
//!   [`RotationBlend::Nlerp`](crate::clip::mixer::RotationBlend::Nlerp)); at `w = 1` the
//!   layer's own pose exactly, at `w = 0` the pose so far exactly.
//! - **additive**: a value becomes `a + w (b - r)`, a rotation the normalized `a e`, `e`
//!   the nlerp from the identity toward `r^-1 b` (shorter arc) by `w`; `r` the layer's
//!   reference pose (its clip at the range start unless set).
//!
//! Each of those is a few `f32` operations a column, done in the pass that computes the
//! layer's values (and, for the usual stack of a full bottom layer and one layer over it,
//! in one pass over both rows), so two layers cost less than two poses
//! (`docs/benchmarks.md`).

use std::sync::Arc;

use glam::Quat;

use crate::clip::mixer::{finite, unit_weight, Blend, MixerError};
use crate::runtime::compiled::{hermite_weights, rotation_blocks, CompiledClip, CompiledInstance};
use crate::runtime::scalar_rows::{blend_values, scalar_part_len};
use crate::runtime::{Playback, PlaybackError};

/// One layer: its clip, how it blends, its weight, mask and reference pose.
#[derive(Clone, Debug)]
struct CompiledLayer {
    clip: Arc<CompiledClip>,
    blend: Blend,
    weight: f32,
    /// Per pose column the factor on the weight (a rotation track's four share one).
    mask: Option<Vec<f32>>,
    reference: Vec<f32>,
}

impl CompiledLayer {
    /// An unmasked override at weight 1: it replaces everything below it.
    fn is_full(&self) -> bool {
        self.weight >= 1.0 && self.mask.is_none() && self.blend == Blend::Override
    }
}

/// A stack of compiled layers over one instance (see the module notes). Cloning one per
/// instance shares the clips.
#[derive(Clone, Debug)]
pub struct CompiledMixer {
    scalars: usize,
    rotations: usize,
    layers: Vec<CompiledLayer>,
    /// The layer's own pose, reused each call.
    scratch: Vec<f32>,
}

impl CompiledMixer {
    /// An empty stack for poses laid out as `layout`'s (its channels, then its rotation
    /// tracks); every layer's clip must have that layout.
    pub fn new(layout: &CompiledClip) -> CompiledMixer {
        let (scalars, rotations) = (layout.len(), layout.rotation_count());
        CompiledMixer {
            scalars,
            rotations,
            layers: Vec::new(),
            scratch: vec![0.0; layout.columns()],
        }
    }

    /// Values in a pose: one per channel, then four per rotation track.
    pub fn columns(&self) -> usize {
        self.scalars + 4 * self.rotations
    }

    /// The number of layers.
    pub fn len(&self) -> usize {
        self.layers.len()
    }

    /// True without layers.
    pub fn is_empty(&self) -> bool {
        self.layers.is_empty()
    }

    /// Put a layer on top at weight 1; its index. Refused when the clip's pose layout is
    /// not the mixer's.
    pub fn add_layer(&mut self, clip: Arc<CompiledClip>, blend: Blend) -> Result<usize, MixerError> {
        if clip.len() != self.scalars || clip.rotation_count() != self.rotations {
            return Err(MixerError::Layout {
                expected: (self.scalars, self.rotations),
                found: (clip.len(), clip.rotation_count()),
            });
        }
        let mut reference = vec![0.0; self.columns()];
        clip.pose_at(clip.range().0, &mut clip.instance(), &mut reference)
            .expect("the layout was checked");
        self.layers.push(CompiledLayer {
            clip,
            blend,
            weight: 1.0,
            mask: None,
            reference,
        });
        Ok(self.layers.len() - 1)
    }

    fn layer(&mut self, i: usize) -> Result<&mut CompiledLayer, MixerError> {
        let n = self.layers.len();
        self.layers.get_mut(i).ok_or(MixerError::NoLayer(i, n))
    }

    /// Layer `i`'s weight, 0 to 1.
    pub fn set_weight(&mut self, i: usize, weight: f64) -> Result<(), MixerError> {
        let weight = unit_weight("a layer weight", weight)? as f32;
        self.layer(i)?.weight = weight;
        Ok(())
    }

    /// Layer `i`'s weight.
    pub fn weight(&self, i: usize) -> Option<f64> {
        self.layers.get(i).map(|l| l.weight as f64)
    }

    /// Layer `i`'s mask: a factor from 0 to 1 per scalar channel, then per rotation track.
    pub fn set_mask(&mut self, i: usize, scalars: &[f64], rotations: &[f64]) -> Result<(), MixerError> {
        let (n, r) = (self.scalars, self.rotations);
        if scalars.len() != n || rotations.len() != r {
            return Err(MixerError::Layout {
                expected: (n, r),
                found: (scalars.len(), rotations.len()),
            });
        }
        let mut mask = Vec::with_capacity(n + 4 * r);
        for &f in scalars {
            mask.push(unit_weight("a mask factor", f)? as f32);
        }
        for &f in rotations {
            mask.extend([unit_weight("a mask factor", f)? as f32; 4]);
        }
        self.layer(i)?.mask = Some(mask);
        Ok(())
    }

    /// Layer `i`'s reference pose for additive blending: its clip at time `t`.
    pub fn set_reference_time(&mut self, i: usize, t: f64) -> Result<(), MixerError> {
        let t = finite("a reference time", "a finite number of seconds", t, true)?;
        let layer = self.layer(i)?;
        let clip = layer.clip.clone();
        clip.pose_at(t, &mut clip.instance(), &mut layer.reference)
            .expect("the layout was checked");
        Ok(())
    }

    /// One compiled instance per layer, for [`pose_at`](Self::pose_at).
    pub fn instances(&self) -> Vec<CompiledInstance> {
        self.layers.iter().map(|l| l.clip.instance()).collect()
    }

    /// The blended pose with layer `k` at clip time `times[k]`, moving `instances[k]`.
    pub fn pose_at(
        &mut self,
        times: &[f64],
        instances: &mut [CompiledInstance],
        pose: &mut [f32],
    ) -> Result<(), PlaybackError> {
        PlaybackError::check("the layer times", self.layers.len(), times.len())?;
        PlaybackError::check("the layer instances", self.layers.len(), instances.len())?;
        PlaybackError::check("the pose", self.columns(), pose.len())?;
        if let Some(()) = self.two_layers_at(times, instances, pose) {
            return Ok(());
        }
        let scalars = self.scalars;
        let mut rest = true;
        for ((layer, &t), instance) in self.layers.iter().zip(times).zip(instances.iter_mut()) {
            if layer.weight <= 0.0 {
                continue;
            }
            if layer.is_full() {
                // Everything below is replaced: the layer's pose straight into the output.
                layer.clip.pose_at(t, instance, pose)?;
                rest = false;
                continue;
            }
            if rest {
                rest_pose(scalars, pose);
                rest = false;
            }
            let fused = match (&layer.mask, layer.blend) {
                (None, Blend::Override) => Some(None),
                (None, Blend::Additive) => Some(Some(&layer.reference[..scalars])),
                (Some(_), _) => None,
            };
            let own = &mut self.scratch;
            // Unmasked, the values blend as the table gives them; the rotations after.
            if let Some(reference) = fused {
                if let Some(()) = layer
                    .clip
                    .blend_scalars_at(t, instance, layer.weight, reference, pose, own)
                {
                    blend_rotations(layer, own, scalars, pose);
                    continue;
                }
            }
            layer.clip.pose_at(t, instance, own)?;
            blend_layer(layer, own, scalars, pose);
        }
        if rest {
            rest_pose(scalars, pose);
        }
        Ok(())
    }
}

/// The pose layers start from: every value 0, every rotation the identity.
fn rest_pose(scalars: usize, pose: &mut [f32]) {
    pose[..scalars].fill(0.0);
    for q in pose[scalars..].chunks_exact_mut(4) {
        q.copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
    }
}

/// One layer's pose `own` into `pose` (see the module notes): the path of masked layers
/// and of layers with exactly evaluated channels (the others blend in the pass that
/// computes them).
fn blend_layer(layer: &CompiledLayer, own: &[f32], scalars: usize, pose: &mut [f32]) {
    let (own_values, ref_values) = (&own[..scalars], &layer.reference[..scalars]);
    for (c, a) in pose[..scalars].iter_mut().enumerate() {
        let wc = layer.mask.as_ref().map_or(layer.weight, |m| layer.weight * m[c]);
        *a = value_blend(layer.blend, *a, own_values[c], ref_values[c], wc);
    }
    blend_rotations(layer, own, scalars, pose);
}

/// One layer's rotation tracks (after `scalars` in `own`) into `pose`.
fn blend_rotations(layer: &CompiledLayer, own: &[f32], scalars: usize, pose: &mut [f32]) {
    let w = layer.weight;
    let rotations = &mut pose[scalars..];
    let (own_rotations, ref_rotations) = (&own[scalars..], &layer.reference[scalars..]);
    let mask = layer.mask.as_deref().map(|m| &m[scalars..]);
    for (k, ((a, b), r)) in rotations
        .chunks_exact_mut(4)
        .zip(own_rotations.chunks_exact(4))
        .zip(ref_rotations.chunks_exact(4))
        .enumerate()
    {
        let wk = mask.map_or(w, |m| w * m[4 * k]);
        if wk > 0.0 {
            let out = rotation_blend(layer.blend, quat(a), quat(b), quat(r), wk);
            a.copy_from_slice(&wxyz(out));
        }
    }
}

/// One value through a layer at weight `w` (the formulas of the module notes).
#[inline(always)]
fn value_blend(blend: Blend, a: f32, b: f32, r: f32, w: f32) -> f32 {
    match blend {
        Blend::Override if w >= 1.0 => b,
        Blend::Override => a + w * (b - a),
        Blend::Additive => a + w * (b - r),
    }
}

/// A pose's `w x y z` as a quaternion, and back.
fn quat(q: &[f32]) -> Quat {
    Quat::from_xyzw(q[1], q[2], q[3], q[0])
}

fn wxyz(q: Quat) -> [f32; 4] {
    [q.w, q.x, q.y, q.z]
}

/// The nlerp from `a` toward `b` (taken in `a`'s hemisphere) by `w`.
fn nlerp(a: Quat, b: Quat, w: f32) -> Quat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    (a + (b - a) * w).normalize()
}

/// One rotation through a layer at weight `w`.
fn rotation_blend(blend: Blend, a: Quat, b: Quat, r: Quat, w: f32) -> Quat {
    match blend {
        Blend::Override if w >= 1.0 => b,
        Blend::Override => nlerp(a, b, w),
        Blend::Additive => (a * nlerp(Quat::IDENTITY, r.conjugate() * b, w)).normalize(),
    }
}

/// The compiled clip's side of a layer: its values blended as the table gives them.
impl CompiledClip {
    /// For a mixer layer: this clip's scalar values at `t` blended into `pose` by `weight`
    /// (over `reference` for an additive layer) in the pass that computes them, and its
    /// rotation tracks into `own` (after the scalars). `None`, with nothing written, when
    /// the time or a channel needs exact evaluation: the caller then takes a whole pose.
    pub(crate) fn blend_scalars_at(
        &self,
        t: f64,
        ctx: &mut CompiledInstance,
        weight: f32,
        reference: Option<&[f32]>,
        pose: &mut [f32],
        own: &mut [f32],
    ) -> Option<()> {
        let (row, u) = self.table_row_at(t, ctx)?;
        let n = self.channels.len();
        blend_over(row, u, weight, reference, &mut pose[..n]);
        rotation_blocks(
            &row[scalar_part_len(n)..],
            hermite_weights(u),
            self.rotation_rows,
            &mut own[n..],
        );
        Some(())
    }

    /// The table row and the fraction of its segment that play `t` whole (every channel
    /// and track from the table), moving `ctx` there; `None` when anything needs exact
    /// evaluation.
    fn table_row_at(&self, t: f64, ctx: &mut CompiledInstance) -> Option<(&[f32], f64)> {
        if self.has_exact() {
            return None;
        }
        let (found, place) = self.locate(ctx, t);
        let (k, local) = found?;
        if self.folds.exact_at(place) {
            return None;
        }
        Some((self.row(k), self.fraction_in(k, local)))
    }
}

impl CompiledMixer {
    /// The stack most blends are (a bottom layer in full, one unmasked layer over it) in
    /// one pass over both rows: the values as the two passes give them, to the bit,
    /// without the bottom layer's pose being written and read back. `None` when it is not
    /// that stack or a layer needs exact evaluation (nothing written to `pose` then).
    fn two_layers_at(&mut self, times: &[f64], instances: &mut [CompiledInstance], pose: &mut [f32]) -> Option<()> {
        let [bottom, top] = &self.layers[..] else {
            return None;
        };
        if !bottom.is_full() || top.is_full() || top.mask.is_some() || top.weight <= 0.0 {
            return None;
        }
        let (first, second) = instances.split_at_mut(1);
        let (row_a, u_a) = bottom.clip.table_row_at(times[0], &mut first[0])?;
        let (row_b, u_b) = top.clip.table_row_at(times[1], &mut second[0])?;
        let n = self.scalars;
        let reference = (top.blend == Blend::Additive).then(|| &top.reference[..n]);
        blend_two(row_a, u_a, row_b, u_b, top.weight, reference, &mut pose[..n]);
        if self.rotations > 0 {
            let (w_a, w_b) = (hermite_weights(u_a), hermite_weights(u_b));
            let start = scalar_part_len(n);
            rotation_blocks(&row_a[start..], w_a, bottom.clip.rotation_rows, &mut pose[n..]);
            rotation_blocks(&row_b[start..], w_b, top.clip.rotation_rows, &mut self.scratch[n..]);
            blend_rotations(top, &self.scratch, n, pose);
        }
        Some(())
    }
}

/// [`blend_over`] with the pose below being another row's values (`a + weight (b - a)`,
/// or `a + weight (b - r)`): the same operations, one pass.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
fn blend_two(a: &[f32], u_a: f64, b: &[f32], u_b: f64, weight: f32, reference: Option<&[f32]>, pose: &mut [f32]) {
    let vector = multiversion::target::target_cfg_f!(all(target_feature = "avx2", target_feature = "fma"));
    blend_values(a, u_a, Some((b, u_b)), (weight, reference), pose, vector);
}

/// A layer's scalar values blended into `pose` as they are computed (no pose of their
/// own): `a + weight (h - a)`, or `a + weight (h - r)` with a reference `r`; `h` has the
/// bits [`hermite_value`](crate::runtime::table::hermite_value) gives, so the result is
/// the two-step blend's to the bit.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
fn blend_over(row: &[f32], u: f64, weight: f32, reference: Option<&[f32]>, pose: &mut [f32]) {
    let vector = multiversion::target::target_cfg_f!(all(target_feature = "avx2", target_feature = "fma"));
    blend_values(row, u, None, (weight, reference), pose, vector);
}
