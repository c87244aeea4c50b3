//! The viewer's mixer panel: the open clip and a second one (`view --blend FILE`, the
//! same rig's other motion) through the core's [`Mixer`]: the open clip at full weight,
//! the other on top at the panel's weight, playing at the open clip's phase (a walk and
//! a run of different lengths stay in step). Within the open clip's range: a time outside
//! it blends the range's end poses.

use std::sync::Arc;

use animcurve::clip::mixer::{Blend as LayerBlend, Mixer};
use animcurve::{Clip, PlayMode, Player, Pose};
use animcurve_io::gltf::ExternalBuffers;

use crate::document::{Refusal, Result};

/// The second clip and its weight.
pub struct Blend {
    name: String,
    clip: Arc<Clip>,
    weight: f64,
}

impl Blend {
    /// Read the second clip (a glTF's `animation`, by name or index, else its first;
    /// its external buffers from where `external` says); it must share channel names with
    /// `layout` (the open clip).
    pub fn open(
        name: &str,
        animation: Option<&str>,
        bytes: &[u8],
        external: ExternalBuffers<'_>,
        layout: &Clip,
    ) -> Result<Blend> {
        let refusal = |e: animcurve_io::FormatError| Refusal(e.to_string());
        let loaded = animcurve_io::registry::parse_with(name, bytes, external).map_err(refusal)?;
        let clip = loaded.clip_named(name, animation).map_err(refusal)?;
        let shared = layout.names().iter().filter(|n| clip.index_of(n).is_some()).count()
            + layout
                .rotation_names()
                .iter()
                .filter(|n| clip.track(n).is_some())
                .count();
        if shared == 0 {
            return Err(Refusal(format!(
                "{name} shares no channel names with the open clip: a blend needs the same rig's channels"
            )));
        }
        Ok(Blend {
            name: name.to_string(),
            clip: Arc::new(clip),
            weight: 0.5,
        })
    }

    /// The second clip's file name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its weight, 0 to 1.
    pub fn weight(&self) -> f64 {
        self.weight
    }

    /// Set its weight (0 to 1).
    pub fn set_weight(&mut self, w: f64) -> Result<()> {
        if !(0.0..=1.0).contains(&w) {
            return Err(Refusal(format!(
                "a blend weight must be a number from 0 to 1, found {w}"
            )));
        }
        self.weight = w;
        Ok(())
    }

    /// The blended pose at the open clip's time `t` (and the second clip's time there).
    pub fn pose(&self, base: &Clip, t: f64) -> Result<(Pose, f64)> {
        let base = Arc::new(base.clone());
        let mut mixer = Mixer::new(&base);
        let mut lead = Player::new(base).with_mode(PlayMode::Once);
        lead.seek(t);
        mixer.add_layer(lead, LayerBlend::Override);
        let other = mixer.add_layer(
            Player::new(self.clip.clone()).with_mode(PlayMode::Once),
            LayerBlend::Override,
        );
        let fail = |e: animcurve::clip::mixer::MixerError| Refusal(e.to_string());
        mixer.set_weight(other, self.weight).map_err(fail)?;
        mixer.sync(other, Some(0)).map_err(fail)?;
        mixer.advance(0.0);
        let mut pose = Pose::default();
        mixer.evaluate(&mut pose);
        let other_time = mixer.player(other).map_or(f64::NAN, Player::clip_time);
        Ok((pose, other_time))
    }
}
