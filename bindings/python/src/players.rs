//! Players, events, root motion and mixers: `Player` (one instance of a clip) and
//! `Mixer` (a stack of layers), each able to run many steps at once over a numpy array
//! of time steps.

use std::sync::Arc;

use animcurve::clip::mixer::{Blend, Mixer as RsMixer, RotationBlend};
use animcurve::{Clip as RsClip, PlayMode, Player as RsPlayer, Pose, RootMotion};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::clips::Clip;
use crate::errors::err;

/// `what: expected ..., found '...'`, as the CLI words a bad word.
fn word_err(what: &str, expected: &str, found: &str) -> PyErr {
    err(format!("{what}: expected {expected}, found '{found}'"))
}

/// A layer's blend from its word, for both mixers.
pub(crate) fn blend_word(word: &str) -> PyResult<Blend> {
    word.parse().map_err(|e| err(format!("blend: {e}")))
}

fn play_mode(mode: &str) -> PyResult<PlayMode> {
    mode.parse().map_err(err)
}

/// A pose's rotations as w x y z, appended to `out`.
fn push_rotations(pose: &Pose, out: &mut Vec<f64>) {
    out.extend(pose.rotations.iter().flat_map(|&q| animcurve::rotation::wxyz(q)));
}

/// A channel named in a clip, for root motion (None stays None).
fn channel_index(clip: &RsClip, name: Option<&str>, what: &str) -> PyResult<Option<usize>> {
    let Some(n) = name else { return Ok(None) };
    clip.scalar_named(n).map(Some).map_err(|e| err(format!("{what}: {e}")))
}

/// One instance playing a shared clip: its time, speed and mode.
///
/// >>> from animcurve import Channel, Clip, Key
/// >>> clip = Clip({"x": Channel([Key(0, 0), Key(1, 2)])}, range=(0.0, 1.0)).with_marker("step", 0.5)
/// >>> p = clip.player(mode="loop")
/// >>> p.advance_with_events(0.75)
/// [('step', 0.5, 0.5)]
#[pyclass(module = "animcurve._animcurve")]
#[derive(Clone)]
pub(crate) struct Player {
    pub(crate) inner: RsPlayer,
}

impl Player {
    pub(crate) fn of(clip: Arc<RsClip>, speed: f64, mode: &str) -> PyResult<Player> {
        Ok(Player {
            inner: RsPlayer::new(clip)
                .with_speed(animcurve::finite_speed(speed).map_err(|e| err(format!("speed: {e}")))?)
                .with_mode(play_mode(mode)?),
        })
    }

    fn root(&self, translation: Option<Vec<Option<String>>>, heading: Option<&str>) -> PyResult<RootMotion> {
        let clip = self.inner.clip();
        let mut root = RootMotion {
            heading: channel_index(clip, heading, "heading")?,
            ..RootMotion::default()
        };
        let names = translation.unwrap_or_default();
        if names.len() > 3 {
            return Err(word_err(
                "translation",
                "up to three channel names (x, y, z)",
                &format!("{} names", names.len()),
            ));
        }
        for (slot, name) in root.translation.iter_mut().zip(&names) {
            *slot = channel_index(clip, name.as_deref(), "translation")?;
        }
        Ok(root)
    }

    /// Events as (name, time, position).
    fn step_events(&mut self, dt: f64) -> PyResult<Vec<(String, f64, f64)>> {
        let clip = self.inner.clip().clone();
        let mut out = Vec::new();
        self.inner
            .advance_with_events(dt, animcurve::limits::MAX_EVENTS_PER_STEP, |e| {
                out.push((clip.markers()[e.marker].name.clone(), e.time, e.position))
            })
            .map_err(err)?;
        Ok(out)
    }
}

#[pymethods]
impl Player {
    /// A player of `clip` (the same as `clip.player(speed, mode)`).
    #[new]
    #[pyo3(signature = (clip, speed = 1.0, mode = "once"))]
    fn new(clip: &crate::clips::Clip, speed: f64, mode: &str) -> PyResult<Player> {
        Player::of(clip.inner.clone(), speed, mode)
    }
    /// Move forward by dt seconds of wall time (times the speed).
    fn advance(&mut self, dt: f64) {
        self.inner.advance(dt);
    }
    /// Jump to a position in clip seconds (before the play mode maps it).
    fn seek(&mut self, position: f64) {
        self.inner.seek(position);
    }
    /// The clip time shown now.
    #[getter]
    fn clip_time(&self) -> f64 {
        self.inner.clip_time()
    }
    /// The unmapped position (clip seconds before the play mode).
    #[getter]
    fn position(&self) -> f64 {
        self.inner.position()
    }
    /// The pose now, one value per channel.
    fn evaluate<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut pose = Pose::default();
        self.inner.evaluate(&mut pose);
        PyArray1::from_vec(py, pose.values)
    }
    /// Move by dt and return every marker crossed, in order, as (name, time, position):
    /// each once, across loop wraps, ping-pong turns and backwards play.
    fn advance_with_events(&mut self, dt: f64) -> PyResult<Vec<(String, f64, f64)>> {
        self.step_events(dt)
    }
    /// Move by dt and return the root's motion [dx, dy, dz, dheading]: the named
    /// translation channels' (up to three; None skips one) and heading channel's change,
    /// a loop adding the range's net change per wrap.
    #[pyo3(signature = (dt, translation = None, heading = None))]
    fn advance_with_root<'py>(
        &mut self,
        py: Python<'py>,
        dt: f64,
        translation: Option<Vec<Option<String>>>,
        heading: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let root = self.root(translation, heading)?;
        let d = self.inner.advance_with_root(dt, &root);
        Ok(PyArray1::from_vec(
            py,
            vec![d.translation[0], d.translation[1], d.translation[2], d.heading],
        ))
    }
    /// Run one step per entry of `dts`: returns a dict with "poses" (steps x channels,
    /// the pose after each step), "rotations" (steps x rotation tracks x 4, w x y z),
    /// "root" (steps x 4, as advance_with_root; only with translation or heading) and
    /// "events" (step index, name, time, position).
    #[pyo3(signature = (dts, translation = None, heading = None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        dts: PyReadonlyArray1<'py, f64>,
        translation: Option<Vec<Option<String>>>,
        heading: Option<&str>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let dts = dts.as_slice()?.to_vec();
        let with_root = translation.is_some() || heading.is_some();
        let root = self.root(translation, heading)?;
        let (n, tracks) = (self.inner.clip().len(), self.inner.clip().rotations().len());
        let (mut poses, mut roots, mut events) = (crate::errors::table(dts.len(), n)?, Vec::new(), Vec::new());
        let mut rotations = crate::errors::table(dts.len(), tracks * 4)?;
        let mut pose = Pose::default();
        for (i, &dt) in dts.iter().enumerate() {
            let from = self.inner.position();
            for (name, time, position) in self.step_events(dt)? {
                events.push((i, name, time, position));
            }
            if with_root {
                let d = self.inner.root_delta(&root, from, self.inner.position());
                roots.extend([d.translation[0], d.translation[1], d.translation[2], d.heading]);
            }
            self.inner.evaluate(&mut pose);
            poses.extend_from_slice(&pose.values);
            push_rotations(&pose, &mut rotations);
        }
        let out = PyDict::new(py);
        out.set_item("poses", PyArray1::from_vec(py, poses).reshape([dts.len(), n])?)?;
        out.set_item(
            "rotations",
            PyArray1::from_vec(py, rotations).reshape([dts.len(), tracks, 4])?,
        )?;
        if with_root {
            out.set_item("root", PyArray1::from_vec(py, roots).reshape([dts.len(), 4])?)?;
        }
        out.set_item("events", events)?;
        Ok(out)
    }
}

/// A stack of layers over one instance: override and additive layers with weights,
/// masks, fades, crossfades and phase sync (see the Rust `clip::mixer` notes).
///
/// >>> from animcurve import Channel, Clip, Key, Mixer
/// >>> a = Clip({"x": Channel([Key(0, 0), Key(1, 0)])}, range=(0.0, 1.0))
/// >>> b = Clip({"x": Channel([Key(0, 2), Key(1, 2)])}, range=(0.0, 1.0))
/// >>> m = Mixer(a)
/// >>> m.add_layer(a.player()), m.add_layer(b.player())
/// (0, 1)
/// >>> m.set_weight(1, 0.25)
/// >>> m.evaluate().tolist()
/// [0.5]
#[pyclass(module = "animcurve._animcurve")]
pub(crate) struct Mixer {
    inner: RsMixer,
}

#[pymethods]
impl Mixer {
    /// A mixer writing poses in `layout`'s channel order; rotations "slerp" or "nlerp".
    #[new]
    #[pyo3(signature = (layout, rotations = "slerp"))]
    fn new(layout: &Clip, rotations: &str) -> PyResult<Mixer> {
        let blend = match rotations {
            "slerp" => RotationBlend::Slerp,
            "nlerp" => RotationBlend::Nlerp,
            other => return Err(word_err("rotations", "slerp or nlerp", other)),
        };
        Ok(Mixer {
            inner: RsMixer::new(&layout.inner).with_rotation_blend(blend),
        })
    }
    /// Add a layer playing a copy of `player` ("override" or "additive"); its index.
    #[pyo3(signature = (player, blend = "override"))]
    fn add_layer(&mut self, player: &Player, blend: &str) -> PyResult<usize> {
        Ok(self.inner.add_layer(player.inner.clone(), blend_word(blend)?))
    }
    fn set_weight(&mut self, layer: usize, weight: f64) -> PyResult<()> {
        self.inner.set_weight(layer, weight).map_err(err)
    }
    fn weight(&self, layer: usize) -> Option<f64> {
        self.inner.weight(layer)
    }
    /// Factors (0 to 1) on the layer's weight by channel name; names not given get `default`.
    #[pyo3(signature = (layer, factors, default = 0.0))]
    fn set_mask(
        &mut self,
        layer: usize,
        factors: std::collections::HashMap<String, f64>,
        default: f64,
    ) -> PyResult<()> {
        self.inner
            .set_mask(layer, |name| factors.get(name).copied().unwrap_or(default))
            .map_err(err)
    }
    /// An additive layer's reference: its own clip at clip time `t`.
    fn set_reference_time(&mut self, layer: usize, t: f64) -> PyResult<()> {
        self.inner.set_reference_time(layer, t).map_err(err)
    }
    fn fade(&mut self, layer: usize, to: f64, duration: f64) -> PyResult<()> {
        self.inner.fade(layer, to, duration).map_err(err)
    }
    fn crossfade(&mut self, from_layer: usize, to_layer: usize, duration: f64) -> PyResult<()> {
        self.inner.crossfade(from_layer, to_layer, duration).map_err(err)
    }
    /// Play `follower` at `leader`'s normalized phase (None frees it).
    #[pyo3(signature = (follower, leader = None))]
    fn sync(&mut self, follower: usize, leader: Option<usize>) -> PyResult<()> {
        self.inner.sync(follower, leader).map_err(err)
    }
    /// A layer's clip time now.
    fn clip_time(&self, layer: usize) -> Option<f64> {
        self.inner.player(layer).map(|p| p.clip_time())
    }
    fn advance(&mut self, dt: f64) {
        self.inner.advance(dt);
    }
    /// The blended pose now, one value per layout channel.
    fn evaluate<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut pose = Pose::default();
        self.inner.evaluate(&mut pose);
        PyArray1::from_vec(py, pose.values)
    }
    /// The blended pose's rotations (tracks x 4, w x y z).
    fn evaluate_rotations<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut pose = Pose::default();
        self.inner.evaluate(&mut pose);
        let n = pose.rotations.len();
        let mut flat = Vec::with_capacity(n * 4);
        push_rotations(&pose, &mut flat);
        PyArray1::from_vec(py, flat).reshape([n, 4])
    }
    /// Advance by each of `dts` and return the pose after each step (steps x channels);
    /// with `rotations=True`, the pair (poses, rotations), rotations of shape
    /// (steps, rotation tracks, 4) as w x y z.
    #[pyo3(signature = (dts, rotations = false))]
    fn run<'py>(&mut self, py: Python<'py>, dts: PyReadonlyArray1<'py, f64>, rotations: bool) -> PyResult<Py<PyAny>> {
        let dts = dts.as_slice()?;
        let (n, tracks) = (self.inner.names().len(), self.inner.rotation_names().len());
        let mut pose = Pose::default();
        let mut out = crate::errors::table(dts.len(), n)?;
        let mut turns = crate::errors::table(dts.len(), if rotations { tracks * 4 } else { 0 })?;
        for &dt in dts {
            self.inner.advance(dt);
            self.inner.evaluate(&mut pose);
            out.extend_from_slice(&pose.values);
            if rotations {
                push_rotations(&pose, &mut turns);
            }
        }
        let poses = PyArray1::from_vec(py, out).reshape([dts.len(), n])?;
        if !rotations {
            return Ok(poses.into_any().unbind());
        }
        let turns = PyArray1::from_vec(py, turns).reshape([dts.len(), tracks, 4])?;
        Ok((poses, turns).into_pyobject(py)?.into_any().unbind())
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
}
