//! `CompiledMixer`: layers of compiled clips over one instance (override and additive,
//! weights, masks, reference poses), one `Float32Array` pose, as the C ABI's
//! `ac_compiled_mixer` and Python's `CompiledMixer` write it.

use std::sync::Arc;

use animcurve::clip::mixer::Blend;
use animcurve::compiled::CompiledInstance;
use animcurve::compiled_mixer::CompiledMixer as RsMixer;
use wasm_bindgen::prelude::*;

use crate::{argument, js, word, CompiledClip};

/// Layers of compiled clips with `layout`'s pose layout (its channels, then `w x y z` per
/// rotation track); the caller gives each layer its clip time (its own players, its own
/// sync).
#[wasm_bindgen]
pub struct CompiledMixer {
    inner: RsMixer,
    instances: Vec<CompiledInstance>,
}

#[wasm_bindgen]
impl CompiledMixer {
    /// A mixer writing poses laid out as `layout`'s, with no layers yet.
    #[wasm_bindgen(constructor)]
    pub fn new(layout: &CompiledClip) -> CompiledMixer {
        CompiledMixer {
            inner: RsMixer::new(&layout.tables),
            instances: Vec::new(),
        }
    }

    /// Put `clip` on top at weight 1, blending by `blend` (`'override'`, the default, or
    /// `'additive'`); its layer index. A clip of another layout is refused.
    #[wasm_bindgen(js_name = addLayer)]
    pub fn add_layer(&mut self, clip: &CompiledClip, blend: Option<String>) -> Result<usize, JsError> {
        let blend: Blend = word("blend", blend.as_deref().unwrap_or("override"))?;
        let i = self
            .inner
            .add_layer(Arc::clone(&clip.tables), blend)
            .map_err(|e| argument("clip", e))?;
        self.instances = self.inner.instances();
        Ok(i)
    }

    /// How many layers.
    #[wasm_bindgen(getter, js_name = layerCount)]
    pub fn layer_count(&self) -> usize {
        self.inner.len()
    }

    /// Values in a pose (the layout's columns).
    #[wasm_bindgen(getter)]
    pub fn columns(&self) -> usize {
        self.inner.columns()
    }

    /// Layer `layer`'s weight, 0 to 1.
    #[wasm_bindgen(js_name = setWeight)]
    pub fn set_weight(&mut self, layer: usize, weight: f64) -> Result<(), JsError> {
        self.inner.set_weight(layer, weight).map_err(|e| argument("weight", e))
    }

    /// Layer `layer`'s mask: a factor (0 to 1) on its weight per channel and per rotation
    /// track (the layout's counts).
    #[wasm_bindgen(js_name = setMask)]
    pub fn set_mask(&mut self, layer: usize, channels: &[f64], rotations: &[f64]) -> Result<(), JsError> {
        self.inner
            .set_mask(layer, channels, rotations)
            .map_err(|e| argument("mask", e))
    }

    /// An additive layer's reference pose: its own clip at clip time `t` (the range start
    /// until set).
    #[wasm_bindgen(js_name = setReferenceTime)]
    pub fn set_reference_time(&mut self, layer: usize, t: f64) -> Result<(), JsError> {
        self.inner.set_reference_time(layer, t).map_err(|e| argument("t", e))
    }

    /// The blended pose, a `Float32Array`, with layer `k` at clip time `times[k]` (one
    /// time per layer).
    pub fn pose(&mut self, times: &[f64]) -> Result<Vec<f32>, JsError> {
        let mut out = vec![0.0; self.inner.columns()];
        self.inner.pose_at(times, &mut self.instances, &mut out).map_err(js)?;
        Ok(out)
    }
}
