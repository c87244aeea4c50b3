//! `CompiledMixer`: layers of compiled clips blended in float32, each layer at its own
//! clip time (the engine's side of blending; `Mixer` is the f64 one with players).

use std::sync::Arc;

use animcurve::compiled::CompiledInstance;
use animcurve::compiled_mixer::CompiledMixer as RsCompiledMixer;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::clips::CompiledClip;
use crate::errors::err;
use crate::players::blend_word;

/// Layers of compiled clips over one instance (override and additive, weights, masks,
/// reference poses; rotations by nlerp), blended in float32.
#[pyclass(module = "animcurve._animcurve")]
pub(crate) struct CompiledMixer {
    inner: RsCompiledMixer,
    instances: Vec<CompiledInstance>,
}

#[pymethods]
impl CompiledMixer {
    /// A mixer for poses laid out as `layout`'s (its channels, then its rotation tracks);
    /// no layers yet.
    #[new]
    fn new(layout: &CompiledClip) -> CompiledMixer {
        CompiledMixer {
            inner: RsCompiledMixer::new(&layout.inner),
            instances: Vec::new(),
        }
    }
    /// Put `clip` on top ("override" or "additive") at weight 1; its index.
    #[pyo3(signature = (clip, blend = "override"))]
    fn add_layer(&mut self, clip: &CompiledClip, blend: &str) -> PyResult<usize> {
        let i = self
            .inner
            .add_layer(Arc::clone(&clip.inner), blend_word(blend)?)
            .map_err(err)?;
        self.instances = self.inner.instances();
        Ok(i)
    }
    fn set_weight(&mut self, layer: usize, weight: f64) -> PyResult<()> {
        self.inner.set_weight(layer, weight).map_err(err)
    }
    fn weight(&self, layer: usize) -> Option<f64> {
        self.inner.weight(layer)
    }
    /// Factors (0 to 1) on the layer's weight: one per channel, one per rotation track.
    #[pyo3(signature = (layer, channels, rotations = Vec::new()))]
    fn set_mask(&mut self, layer: usize, channels: Vec<f64>, rotations: Vec<f64>) -> PyResult<()> {
        self.inner.set_mask(layer, &channels, &rotations).map_err(err)
    }
    /// An additive layer's reference: its own clip at clip time `t`.
    fn set_reference_time(&mut self, layer: usize, t: f64) -> PyResult<()> {
        self.inner.set_reference_time(layer, t).map_err(err)
    }
    /// Blended poses, float32 of shape (N, values): row `i` with layer `k` at clip time
    /// `times[i, k]` (`times` of shape (N, layers)).
    fn sample<'py>(
        &mut self,
        py: Python<'py>,
        times: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let shape = times.shape().to_vec();
        let layers = self.inner.len();
        if shape[1] != layers {
            return Err(err(format!(
                "times has {}; the mixer has {} (one clip time each)",
                animcurve::format::counted(shape[1], "column"),
                animcurve::format::counted(layers, "layer")
            )));
        }
        let n = self.inner.columns();
        let times = times.as_array();
        let mut out = crate::errors::zeroed_table(shape[0], n)?;
        for (row, pose) in times.rows().into_iter().zip(out.chunks_mut(n.max(1))) {
            let row: Vec<f64> = row.to_vec();
            self.inner.pose_at(&row, &mut self.instances, pose).map_err(err)?;
        }
        PyArray1::from_vec(py, out).reshape([shape[0], n])
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
}
