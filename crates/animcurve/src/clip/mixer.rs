//! Mixers: several clips on one instance, blended in a stack of layers.
//!
//! A [`Mixer`] owns one [`Player`] per layer and writes a pose in the layout of the
//! clip it was made for (its channel and rotation track names; a layer's clip is mapped
//! by name, and a name it lacks leaves that channel to the layers below). Layers are
//! applied in order to a pose that starts at rest (every value 0, every rotation the
//! identity); a layer's weight `w` (times its mask's factor for the channel, 0 to 1):
//!
//! - **override**: a value becomes `(1 - w) a + w b` (`a` the pose so far, `b` the
//!   layer's); a rotation the slerp from `a` toward `b` by `w` on the shorter arc, or, with
//!   [`RotationBlend::Nlerp`], the normalized weighted sum `(1 - w) a + w b'` (`b'` in
//!   `a`'s hemisphere); at `w = 1` the layer's own value and rotation exactly, at `w = 0`
//!   the pose so far exactly.
//! - **additive**: a value becomes `a + w (b - r)` and a rotation `a (r^-1 b)^w` (the
//!   layer's rotation relative to its reference `r`, scaled on the shorter arc, composed on
//!   the right, in the joint's frame), `r` the layer's reference pose (by default its
//!   clip at the range start; [`Mixer::set_reference_time`] picks another frame).
//!
//! A fade moves a layer's weight to a target over a duration along an ease curve (a
//! channel over `0..1`, smooth-step by default); a crossfade fades one layer out and
//! another in. A synced layer plays at its leader's normalized phase (`(t - start) /
//! length` of the leader's clip time), so a walk and a run of different lengths blend
//! in step.

use glam::DQuat;

use super::{Clip, Player, Pose, Track};
use crate::channel::Channel;
use crate::key::{Key, TangentRule};
use crate::rotation::{exp_map, log_map};

/// How an override layer mixes rotations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RotationBlend {
    /// Spherical: constant angular rate in the weight.
    #[default]
    Slerp,
    /// The normalized weighted sum: cheaper, the angle within 0.033 degrees of slerp's
    /// for 30 degrees apart (`docs/semantics.md`).
    Nlerp,
}

/// How a layer combines with the layers below it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blend {
    /// Replace by the weight.
    Override,
    /// Add the difference from the layer's reference pose, scaled by the weight.
    Additive,
}

/// The error for a word that names no blend.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected a blend (override, additive), found '{0}'")]
pub struct UnknownBlend(pub String);

impl std::str::FromStr for Blend {
    type Err = UnknownBlend;
    /// `override` or `additive`, as every front end spells them.
    fn from_str(word: &str) -> Result<Self, Self::Err> {
        match word {
            "override" => Ok(Blend::Override),
            "additive" => Ok(Blend::Additive),
            other => Err(UnknownBlend(other.to_string())),
        }
    }
}

/// A fade of a layer's weight in progress.
#[derive(Clone, Debug)]
struct Fade {
    from: f64,
    to: f64,
    duration: f64,
    elapsed: f64,
}

/// One layer: a player, how it blends, its weight, mask, reference and sync.
#[derive(Clone, Debug)]
struct Layer {
    player: Player,
    blend: Blend,
    weight: f64,
    /// Per output scalar channel, then per output rotation track: the factor on the
    /// weight (1 without a mask).
    mask: Vec<f64>,
    rotation_mask: Vec<f64>,
    /// Output scalar channel -> the layer clip's channel.
    map: Vec<Option<usize>>,
    rotation_map: Vec<Option<usize>>,
    reference: Pose,
    /// The layer's clip has exactly the layout's channels and tracks, in order, and no
    /// mask: its values blend slice against slice.
    aligned: bool,
    fade: Option<Fade>,
    sync: Option<usize>,
    /// The layer's pose this frame (reused).
    scratch: Pose,
}

/// Why a mixer refused a call.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MixerError {
    /// A layer index past the stack.
    #[error("no layer {0}: the mixer has {layers}", layers = crate::format::counted(*.1, "layer"))]
    NoLayer(usize, usize),
    /// A weight, duration or time that is not a finite number in range.
    #[error("{what} must be {expected}, found {found}")]
    Bad {
        /// What was given.
        what: &'static str,
        /// What was expected.
        expected: &'static str,
        /// The number given.
        found: f64,
    },
    /// A compiled layer (or mask) whose pose layout is not the mixer's.
    #[error("the layer has {}; the mixer's poses have {}", crate::rig::channels_and_tracks(found.0, found.1), crate::rig::channels_and_tracks(expected.0, expected.1))]
    Layout {
        /// The mixer's scalar channels and rotation tracks.
        expected: (usize, usize),
        /// The layer's (or the mask's).
        found: (usize, usize),
    },
    /// A layer synced to itself or to a layer that follows another (a chain or loop).
    #[error("layer {0} cannot follow layer {1}: a leader must lead its own time")]
    BadSync(usize, usize),
}

/// A stack of layers over one instance (see the module notes).
#[derive(Clone, Debug)]
pub struct Mixer {
    names: Vec<String>,
    rotation_names: Vec<String>,
    layers: Vec<Layer>,
    ease: Channel,
    rotation_blend: RotationBlend,
}

/// Smooth-step from (0, 0) to (1, 1) with flat ends: the default fade curve.
fn smooth_step() -> Channel {
    Channel::from_keys([
        Key::with_rules(0.0, 0.0, TangentRule::Flat, TangentRule::Flat),
        Key::with_rules(1.0, 1.0, TangentRule::Flat, TangentRule::Flat),
    ])
    .expect("two ordered keys")
}

pub(crate) fn finite(what: &'static str, expected: &'static str, x: f64, ok: bool) -> Result<f64, MixerError> {
    if x.is_finite() && ok {
        Ok(x)
    } else {
        Err(MixerError::Bad {
            what,
            expected,
            found: x,
        })
    }
}

/// `x` as a weight: a finite number from 0 to 1 (both mixers' weights, targets and masks).
pub(crate) fn unit_weight(what: &'static str, x: f64) -> Result<f64, MixerError> {
    finite(what, "a number from 0 to 1", x, (0.0..=1.0).contains(&x))
}

/// `a` turned toward `b` by `w` on the shorter arc.
fn slerp(a: DQuat, b: DQuat, w: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    a * exp_map(log_map(a.conjugate() * b) * w)
}

impl Mixer {
    /// A mixer writing poses in `layout`'s channel and rotation order, with no layers.
    pub fn new(layout: &Clip) -> Mixer {
        Mixer {
            names: layout.names().to_vec(),
            rotation_names: layout.rotation_names().to_vec(),
            layers: Vec::new(),
            ease: smooth_step(),
            rotation_blend: RotationBlend::default(),
        }
    }

    /// The same mixer mixing override rotations this way.
    pub fn with_rotation_blend(mut self, blend: RotationBlend) -> Mixer {
        self.rotation_blend = blend;
        self
    }

    /// Fades follow `ease` (evaluated on `0..1`; its value is the share of the way).
    pub fn set_ease(&mut self, ease: Channel) {
        self.ease = ease;
    }

    /// Add a layer playing `player` on top of the stack, at weight 1; returns its index.
    /// Channels are matched by name; an additive layer's reference is its clip at the
    /// range start.
    pub fn add_layer(&mut self, player: Player, blend: Blend) -> usize {
        let clip = player.clip().clone();
        let map = self.names.iter().map(|n| clip.index_of(n)).collect();
        let rotation_map = self
            .rotation_names
            .iter()
            .map(|n| match clip.track(n) {
                Some(Track::Rotation(i)) => Some(i),
                _ => None,
            })
            .collect();
        let mut reference = Pose::for_clip(&clip);
        clip.evaluate(clip.range().0, &mut reference);
        self.layers.push(Layer {
            player,
            blend,
            weight: 1.0,
            mask: vec![1.0; self.names.len()],
            rotation_mask: vec![1.0; self.rotation_names.len()],
            map,
            rotation_map,
            reference,
            aligned: false,
            fade: None,
            sync: None,
            scratch: Pose::for_clip(&clip),
        });
        let layer = self.layers.last_mut().expect("just pushed");
        layer.aligned = aligned(layer, &self.names, &self.rotation_names);
        self.layers.len() - 1
    }

    fn layer(&mut self, i: usize) -> Result<&mut Layer, MixerError> {
        let n = self.layers.len();
        self.layers.get_mut(i).ok_or(MixerError::NoLayer(i, n))
    }

    /// Layer `i`'s player (to seek it, change its speed or mode).
    pub fn player_mut(&mut self, i: usize) -> Result<&mut Player, MixerError> {
        Ok(&mut self.layer(i)?.player)
    }

    /// Layer `i`'s player.
    pub fn player(&self, i: usize) -> Option<&Player> {
        self.layers.get(i).map(|l| &l.player)
    }

    /// Layer `i`'s weight now.
    pub fn weight(&self, i: usize) -> Option<f64> {
        self.layers.get(i).map(|l| l.weight)
    }

    /// Set layer `i`'s weight (0 to 1), ending any fade on it.
    pub fn set_weight(&mut self, i: usize, weight: f64) -> Result<(), MixerError> {
        let w = unit_weight("a layer weight", weight)?;
        let layer = self.layer(i)?;
        layer.weight = w;
        layer.fade = None;
        Ok(())
    }

    /// Mask layer `i`: `factor(name)` (0 to 1, clamped) scales its weight on each output
    /// channel and rotation track, by name (a joint's channels share its name's prefix, so
    /// `|n| if n.starts_with("arm") { 1.0 } else { 0.0 }` masks by joint).
    pub fn set_mask(&mut self, i: usize, factor: impl Fn(&str) -> f64) -> Result<(), MixerError> {
        self.layer(i)?;
        let clamp = |x: f64| if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        let layer = &mut self.layers[i];
        layer.mask = self.names.iter().map(|n| clamp(factor(n))).collect();
        layer.rotation_mask = self.rotation_names.iter().map(|n| clamp(factor(n))).collect();
        layer.aligned = aligned(layer, &self.names, &self.rotation_names);
        Ok(())
    }

    /// An additive layer's reference: its own clip at clip time `t`.
    pub fn set_reference_time(&mut self, i: usize, t: f64) -> Result<(), MixerError> {
        let t = finite("a reference time", "a finite number of seconds", t, true)?;
        let layer = self.layer(i)?;
        let clip = layer.player.clip().clone();
        clip.evaluate(t, &mut layer.reference);
        Ok(())
    }

    /// Fade layer `i`'s weight to `to` over `duration` seconds of mixer time along the ease
    /// curve (a zero duration sets it at once).
    pub fn fade(&mut self, i: usize, to: f64, duration: f64) -> Result<(), MixerError> {
        let to = unit_weight("a fade's target weight", to)?;
        let duration = finite(
            "a fade's duration",
            "a finite number of seconds >= 0",
            duration,
            duration >= 0.0,
        )?;
        let layer = self.layer(i)?;
        if duration == 0.0 {
            layer.weight = to;
            layer.fade = None;
        } else {
            layer.fade = Some(Fade {
                from: layer.weight,
                to,
                duration,
                elapsed: 0.0,
            });
        }
        Ok(())
    }

    /// Fade layer `from` out and layer `to` in over `duration` seconds.
    pub fn crossfade(&mut self, from: usize, to: usize, duration: f64) -> Result<(), MixerError> {
        self.layer(from)?;
        self.fade(to, 1.0, duration)?;
        self.fade(from, 0.0, duration)
    }

    /// Play layer `follower` at layer `leader`'s normalized phase (`None` to free it).
    pub fn sync(&mut self, follower: usize, leader: Option<usize>) -> Result<(), MixerError> {
        self.layer(follower)?;
        if let Some(l) = leader {
            let n = self.layers.len();
            let lead = self.layers.get(l).ok_or(MixerError::NoLayer(l, n))?;
            if l == follower || lead.sync.is_some() {
                return Err(MixerError::BadSync(follower, l));
            }
            if self.layers.iter().any(|x| x.sync == Some(follower)) {
                return Err(MixerError::BadSync(follower, l));
            }
        }
        self.layer(follower)?.sync = leader;
        Ok(())
    }

    /// The number of layers.
    pub fn len(&self) -> usize {
        self.layers.len()
    }

    /// True without layers.
    pub fn is_empty(&self) -> bool {
        self.layers.is_empty()
    }

    /// The pose layout's channel names (a pose's `values`, in order).
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The pose layout's rotation-track names (a pose's `rotations`, in order).
    pub fn rotation_names(&self) -> &[String] {
        &self.rotation_names
    }

    /// Move every free layer's player and every fade forward by `dt`; synced layers then
    /// take their leader's phase.
    pub fn advance(&mut self, dt: f64) {
        for layer in &mut self.layers {
            if layer.sync.is_none() {
                layer.player.advance(dt);
            }
            if let Some(f) = &mut layer.fade {
                f.elapsed += dt.abs();
                let share = (f.elapsed / f.duration).min(1.0);
                let eased = self.ease.evaluate(share);
                layer.weight = (f.from + (f.to - f.from) * eased).clamp(0.0, 1.0);
                if share >= 1.0 {
                    layer.weight = f.to;
                    layer.fade = None;
                }
            }
        }
        for i in 0..self.layers.len() {
            if let Some(l) = self.layers[i].sync {
                let phase = phase_of(&self.layers[l].player);
                let (start, end) = self.layers[i].player.clip().range();
                self.layers[i].player.seek(start + phase * (end - start));
            }
        }
    }

    /// Write the blended pose (see the module notes) into `pose`, sized to the layout.
    pub fn evaluate(&mut self, pose: &mut Pose) {
        pose.values.clear();
        pose.values.resize(self.names.len(), 0.0);
        pose.rotations.clear();
        pose.rotations.resize(self.rotation_names.len(), DQuat::IDENTITY);
        let rotation_blend = self.rotation_blend;
        let mut first = true;
        for layer in &mut self.layers {
            if layer.weight <= 0.0 {
                continue;
            }
            let w = layer.weight;
            if layer.aligned && first && w >= 1.0 && layer.blend == Blend::Override {
                // The bottom layer in full: straight into the pose.
                layer.player.evaluate(pose);
                first = false;
                continue;
            }
            first = false;
            layer.player.evaluate(&mut layer.scratch);
            let (blend, reference) = (layer.blend, &layer.reference);
            if layer.aligned {
                // The layout's channels in order, no mask: slice against slice.
                let values = pose.values.iter_mut().zip(&layer.scratch.values).zip(&reference.values);
                for ((out, &b), &r) in values {
                    *out = mixed(blend, *out, b, r, w);
                }
            } else {
                for (i, (out, c)) in pose.values.iter_mut().zip(&layer.map).enumerate() {
                    let wi = w * layer.mask[i];
                    if let (Some(c), true) = (*c, wi > 0.0) {
                        *out = mixed(blend, *out, layer.scratch.values[c], reference.values[c], wi);
                    }
                }
            }
            for (i, (out, c)) in pose.rotations.iter_mut().zip(&layer.rotation_map).enumerate() {
                let wi = w * layer.rotation_mask[i];
                if let (Some(c), true) = (*c, wi > 0.0) {
                    let (b, r) = (layer.scratch.rotations[c], reference.rotations[c]);
                    *out = mixed_rotation(blend, rotation_blend, *out, b, r, wi);
                }
            }
        }
    }
}

/// Whether a layer's clip has exactly the layout's channels and tracks, in order, and no
/// mask, so its values blend slice against slice.
fn aligned(layer: &Layer, names: &[String], rotation_names: &[String]) -> bool {
    let clip = layer.player.clip();
    let full = layer.mask.iter().chain(&layer.rotation_mask).all(|&f| f == 1.0);
    full && clip.names() == names && clip.rotation_names() == rotation_names
}

/// One value through a layer (see the module notes): `a` the pose so far, `b` the
/// layer's, `r` its reference, `w` its weight there.
#[inline(always)]
fn mixed(blend: Blend, a: f64, b: f64, r: f64, w: f64) -> f64 {
    match blend {
        Blend::Override if w >= 1.0 => b,
        Blend::Override => (1.0 - w) * a + w * b,
        Blend::Additive => a + w * (b - r),
    }
}

/// One rotation through a layer, as [`mixed`] for values.
fn mixed_rotation(blend: Blend, how: RotationBlend, a: DQuat, b: DQuat, r: DQuat, w: f64) -> DQuat {
    match (blend, how) {
        (Blend::Override, _) if w >= 1.0 => b,
        (Blend::Override, RotationBlend::Slerp) => slerp(a, b, w),
        (Blend::Override, RotationBlend::Nlerp) => {
            let b = if a.dot(b) < 0.0 { -b } else { b };
            (a * (1.0 - w) + b * w).normalize()
        }
        (Blend::Additive, _) => (a * slerp(DQuat::IDENTITY, r.conjugate() * b, w)).normalize(),
    }
}

/// A player's normalized phase: its clip time's place in the clip's range, 0 to 1.
fn phase_of(player: &Player) -> f64 {
    let (start, end) = player.clip().range();
    if end > start {
        (player.clip_time() - start) / (end - start)
    } else {
        0.0
    }
}
