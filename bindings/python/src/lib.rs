//! `animcurve._animcurve`: the compiled core behind the `animcurve` Python package.
//!
//! Thin by design: every class wraps the Rust type of the same name and meaning, every
//! number goes through the same evaluator as the CLI, and errors carry the CLI's messages
//! (`AnimcurveError`, a `ValueError`; `FileNotFoundError` for a missing file).

use std::sync::Arc;

use animcurve::baked::BakedClip as RsBaked;
use animcurve::compiled::{CompiledClip as RsCompiled, CompiledContext};
use animcurve::compress::{compress_clip_preferring, Prefer};
use animcurve::fit::fit_clip;
use animcurve::{
    AnyChannel, Channel as RsChannel, Clip as RsClip, Cursor, Extrapolation, Interpolation, Key as RsKey, PlayMode,
    Player as RsPlayer, Pose, Query, RawChannel, TangentRule,
};
use animcurve_io::FormatError;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyIndexError, PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt, PyTuple};

pyo3::create_exception!(
    _animcurve,
    AnimcurveError,
    PyValueError,
    "An animcurve error: a bad file, argument, time or edit. Derives from ValueError."
);

/// `(times, values)` arrays.
type TimesAndValues<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Arrays larger than this are evaluated with the GIL released.
const DETACH_ABOVE: usize = 4096;
/// Times per parallel task when an array is large enough to split across cores.
const PARALLEL_CHUNK: usize = 1 << 16;

fn err(e: impl std::fmt::Display) -> PyErr {
    AnimcurveError::new_err(e.to_string())
}

fn format_err(e: FormatError) -> PyErr {
    match e {
        FormatError::NotFound { .. } => PyFileNotFoundError::new_err(e.to_string()),
        other => err(other),
    }
}

fn rule(name: &str) -> PyResult<TangentRule> {
    TangentRule::from_name(name).ok_or_else(|| {
        err(format!(
            "expected a tangent rule (flat, linear, smooth, fixed, step, clamped, mean), found '{name}'"
        ))
    })
}

fn mode(name: &str) -> PyResult<Extrapolation> {
    name.parse().map_err(err)
}

fn query(left: bool, derivative: bool) -> Query {
    match (derivative, left) {
        (false, false) => Query::Value,
        (false, true) => Query::ValueLeft,
        (true, false) => Query::Derivative,
        (true, true) => Query::DerivativeLeft,
    }
}

/// One keyframe: time, value, tangents (value per second) and rules.
///
/// >>> from animcurve import Key
/// >>> Key(1.0, 2.0).rule_in
/// 'smooth'
/// >>> Key(0.0, 0.0, tangent_in=1.5, tangent_out=-1.0).rule_out
/// 'fixed'
#[pyclass(module = "animcurve._animcurve", frozen, from_py_object)]
#[derive(Clone)]
struct Key {
    inner: RsKey,
}

#[pymethods]
impl Key {
    #[new]
    #[pyo3(signature = (time, value, rule_in = "smooth", rule_out = "smooth", tangent_in = None, tangent_out = None))]
    fn new(
        time: f64,
        value: f64,
        rule_in: &str,
        rule_out: &str,
        tangent_in: Option<f64>,
        tangent_out: Option<f64>,
    ) -> PyResult<Key> {
        let (mut rin, mut rout) = (rule(rule_in)?, rule(rule_out)?);
        if tangent_in.is_some() {
            rin = TangentRule::Fixed;
        }
        if tangent_out.is_some() {
            rout = TangentRule::Fixed;
        }
        for (r, t, side) in [(rin, tangent_in, "tangent_in"), (rout, tangent_out, "tangent_out")] {
            if r == TangentRule::Fixed && t.is_none() {
                return Err(err(format!("a 'fixed' rule needs {side}")));
            }
        }
        let mut k = RsKey::with_rules(time, value, rin, rout);
        k.tangent_in = tangent_in.unwrap_or(0.0);
        k.tangent_out = tangent_out.unwrap_or(0.0);
        Ok(Key { inner: k })
    }
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time
    }
    #[getter]
    fn value(&self) -> f64 {
        self.inner.value
    }
    #[getter]
    fn tangent_in(&self) -> f64 {
        self.inner.tangent_in
    }
    #[getter]
    fn tangent_out(&self) -> f64 {
        self.inner.tangent_out
    }
    #[getter]
    fn rule_in(&self) -> &'static str {
        self.inner.rule_in.name()
    }
    #[getter]
    fn rule_out(&self) -> &'static str {
        self.inner.rule_out.name()
    }
    fn __repr__(&self) -> String {
        let k = &self.inner;
        format!(
            "Key(time={}, value={}, tangent_in={}, tangent_out={}, rule_in='{}', rule_out='{}')",
            k.time, k.value, k.tangent_in, k.tangent_out, k.rule_in, k.rule_out
        )
    }
    fn __eq__(&self, other: &Key) -> bool {
        self.inner == other.inner
    }
}

fn to_key(obj: &Bound<'_, PyAny>) -> PyResult<RsKey> {
    if let Ok(k) = obj.extract::<Key>() {
        return Ok(k.inner);
    }
    let t: Bound<'_, PyTuple> = obj
        .cast::<PyTuple>()
        .cloned()
        .map_err(|_| PyTypeError::new_err("a key is a Key or a tuple (time, value[, rule_in, rule_out])"))?;
    let time: f64 = t.get_item(0)?.extract()?;
    let value: f64 = t.get_item(1)?.extract()?;
    match t.len() {
        2 => Ok(RsKey::new(time, value)),
        4 => {
            let side = |i: usize| -> PyResult<(TangentRule, f64)> {
                let item = t.get_item(i)?;
                match item.extract::<f64>() {
                    Ok(slope) => Ok((TangentRule::Fixed, slope)),
                    Err(_) => Ok((rule(&item.extract::<String>()?)?, 0.0)),
                }
            };
            let ((rin, tin), (rout, tout)) = (side(2)?, side(3)?);
            Ok(RsKey {
                time,
                value,
                tangent_in: tin,
                tangent_out: tout,
                rule_in: rin,
                rule_out: rout,
            })
        }
        n => Err(PyTypeError::new_err(format!("a key tuple has 2 or 4 items, found {n}"))),
    }
}

/// Evaluate `f` over a float or an array of any shape, same shape back.
fn map_times<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    f: impl Fn(&[f64], &mut [f64]) + Send + Sync,
) -> PyResult<Bound<'py, PyAny>> {
    if t.is_instance_of::<PyFloat>() || t.is_instance_of::<PyInt>() {
        let x: f64 = t.extract()?;
        let mut out = [0.0];
        f(&[x], &mut out);
        return Ok(PyFloat::new(py, out[0]).into_any());
    }
    let np = py.import("numpy")?;
    let arr = np.call_method1("ascontiguousarray", (t, "float64"))?;
    let arr: PyReadonlyArrayDyn<'py, f64> = arr
        .extract()
        .map_err(|_| PyTypeError::new_err("expected a float or an array of floats"))?;
    let shape = arr.shape().to_vec();
    let input = arr
        .as_slice()
        .map_err(|_| PyTypeError::new_err("expected a contiguous array"))?;
    // numpy's `empty` reuses freed memory without zeroing it: no page faults, no memset.
    let result = np.call_method1("empty", (shape.clone(), "float64"))?;
    {
        let mut out: numpy::PyReadwriteArrayDyn<'py, f64> = result.extract()?;
        let out = out
            .as_slice_mut()
            .map_err(|_| PyTypeError::new_err("numpy.empty gave a non-contiguous array"))?;
        if input.len() > DETACH_ABOVE {
            py.detach(|| f(input, out));
        } else {
            f(input, out);
        }
    }
    Ok(result)
}

/// A channel: keyframes (editable), raw samples, a formula, or compressed samples.
///
/// >>> from animcurve import Channel, Key
/// >>> ch = Channel([Key(0.0, 0.0), Key(1.0, 2.0)], before="constant", after="linear")
/// >>> ch.evaluate(0.5)
/// 1.0
/// >>> ch.evaluate(3.0)
/// 6.0
/// >>> import numpy as np
/// >>> ch.evaluate(np.array([[0.0, 1.0], [2.0, 0.25]])).shape
/// (2, 2)
#[pyclass(module = "animcurve._animcurve", from_py_object)]
#[derive(Clone)]
struct Channel {
    inner: AnyChannel,
}

impl Channel {
    fn keyframe_mut(&mut self) -> PyResult<&mut RsChannel> {
        match &mut self.inner {
            AnyChannel::Keyframe(c) => Ok(c),
            other => Err(err(format!(
                "this channel is {}; only keyframe channels have keys to edit",
                other.kind()
            ))),
        }
    }
    /// Evaluate a query over many times: large arrays are split across cores, each part
    /// with its own cursor (every search gives the same bits, so the result cannot differ).
    fn sample_many(&self, q: Query) -> impl Fn(&[f64], &mut [f64]) + Send + Sync + '_ {
        move |ts: &[f64], out: &mut [f64]| {
            use rayon::prelude::*;
            let part = |(ts, out): (&[f64], &mut [f64])| {
                let mut cursor = Cursor::default();
                match (&self.inner, q) {
                    (AnyChannel::Keyframe(c), Query::Value) => c.evaluate_many_with(ts, out, &mut cursor),
                    (ch, q) => {
                        for (o, &t) in out.iter_mut().zip(ts) {
                            *o = ch.sample(t, q, &mut cursor);
                        }
                    }
                }
            };
            if ts.len() > 8 * PARALLEL_CHUNK {
                ts.par_chunks(PARALLEL_CHUNK)
                    .zip(out.par_chunks_mut(PARALLEL_CHUNK))
                    .for_each(part);
            } else {
                part((ts, out));
            }
        }
    }
}

#[pymethods]
impl Channel {
    #[new]
    #[pyo3(signature = (keys = Vec::new(), before = "constant", after = "constant"))]
    fn new(keys: Vec<Bound<'_, PyAny>>, before: &str, after: &str) -> PyResult<Channel> {
        let keys: Vec<RsKey> = keys.iter().map(to_key).collect::<PyResult<_>>()?;
        let ch = RsChannel::from_keys(keys)
            .map_err(err)?
            .with_extrapolation(mode(before)?, mode(after)?);
        Ok(Channel {
            inner: AnyChannel::Keyframe(ch),
        })
    }

    /// A raw channel from samples: one every `period` seconds (or `rate` per second) from `start`.
    #[staticmethod]
    #[pyo3(signature = (values, rate = None, period = None, start = 0.0, interpolation = "linear", before = "constant", after = "constant"))]
    fn from_numpy(
        values: &Bound<'_, PyAny>,
        rate: Option<f64>,
        period: Option<f64>,
        start: f64,
        interpolation: &str,
        before: &str,
        after: &str,
    ) -> PyResult<Channel> {
        let interp = match interpolation {
            "step" => Interpolation::Step,
            "linear" => Interpolation::Linear,
            "smooth" => Interpolation::Smooth,
            other => {
                return Err(err(format!(
                    "expected an interpolation (step, linear, smooth), found '{other}'"
                )))
            }
        };
        let period = match (rate, period) {
            (Some(r), None) => 1.0 / r,
            (None, Some(p)) => p,
            _ => return Err(PyTypeError::new_err("give exactly one of rate= or period=")),
        };
        let np = values.py().import("numpy")?;
        let arr: PyReadonlyArrayDyn<'_, f64> = np.call_method1("ascontiguousarray", (values, "float64"))?.extract()?;
        let v: Vec<f64> = arr.as_array().iter().copied().collect();
        let raw = RawChannel::with_period(start, period, v, interp)
            .map_err(err)?
            .with_extrapolation(mode(before)?, mode(after)?);
        Ok(Channel {
            inner: AnyChannel::Raw(raw),
        })
    }

    /// A channel whose value is a formula of t (e.g. "0.3*sin(2*pi*t) + 0.1*t").
    #[staticmethod]
    fn expression(formula: &str) -> PyResult<Channel> {
        let e = animcurve::ExpressionChannel::parse(formula).map_err(err)?;
        Ok(Channel {
            inner: AnyChannel::Expression(e),
        })
    }

    /// `(times, values)` of a raw or compressed channel as numpy arrays.
    fn to_numpy<'py>(&self, py: Python<'py>) -> PyResult<TimesAndValues<'py>> {
        let (start, period, values): (f64, f64, Vec<f64>) = match &self.inner {
            AnyChannel::Raw(r) => (r.start(), r.period(), r.values().to_vec()),
            AnyChannel::Compressed(c) => (
                c.timing().0,
                c.timing().1,
                (0..c.len()).map(|i| c.sample_value(i)).collect(),
            ),
            other => {
                return Err(err(format!(
                    "to_numpy is for sampled channels; this one is {}",
                    other.kind()
                )))
            }
        };
        let times: Vec<f64> = (0..values.len()).map(|i| start + i as f64 * period).collect();
        Ok((PyArray1::from_vec(py, times), PyArray1::from_vec(py, values)))
    }

    /// The value at t (a float, or an array of any shape: same shape back).
    fn evaluate<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        map_times(py, t, self.sample_many(Query::Value))
    }

    /// The limit from the left at t (at a jump, the earlier key).
    fn evaluate_left<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        map_times(py, t, self.sample_many(Query::ValueLeft))
    }

    /// The derivative at t (the right one; `left=True` for the left one).
    #[pyo3(signature = (t, left = false))]
    fn derivative<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>, left: bool) -> PyResult<Bound<'py, PyAny>> {
        map_times(py, t, self.sample_many(query(left, true)))
    }

    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }
    #[getter]
    fn before(&self) -> &'static str {
        self.inner.extrapolation().0.name()
    }
    #[getter]
    fn after(&self) -> &'static str {
        self.inner.extrapolation().1.name()
    }
    /// Set the extrapolation of both sides (keyframe channels).
    fn set_extrapolation(&mut self, before: &str, after: &str) -> PyResult<()> {
        let (b, a) = (mode(before)?, mode(after)?);
        self.keyframe_mut()?.set_extrapolation(b, a);
        Ok(())
    }
    /// `(first, last)` key or sample time, or None.
    #[getter]
    fn key_range(&self) -> Option<(f64, f64)> {
        self.inner.key_range()
    }
    /// The keys (keyframe channels; an empty list otherwise).
    #[getter]
    fn keys(&self) -> Vec<Key> {
        self.inner
            .as_keyframe()
            .map(|c| c.keys().iter().map(|k| Key { inner: *k }).collect())
            .unwrap_or_default()
    }
    fn __len__(&self) -> usize {
        match &self.inner {
            AnyChannel::Keyframe(c) => c.len(),
            AnyChannel::Raw(r) => r.len(),
            AnyChannel::Compressed(c) => c.len(),
            AnyChannel::Expression(_) => 0,
        }
    }
    fn __repr__(&self) -> String {
        let (b, a) = self.inner.extrapolation();
        format!(
            "Channel(kind='{}', len={}, before='{}', after='{}')",
            self.inner.kind(),
            self.__len__(),
            b,
            a
        )
    }
    /// Insert a key in time order; returns its index.
    fn insert_key(&mut self, key: &Bound<'_, PyAny>) -> PyResult<usize> {
        let k = to_key(key)?;
        self.keyframe_mut()?.insert_key(k).map_err(err)
    }
    /// Remove key i and return it.
    fn remove_key(&mut self, index: usize) -> PyResult<Key> {
        self.keyframe_mut()?
            .remove_key(index)
            .map(|k| Key { inner: k })
            .map_err(err)
    }
    /// Change key i's time; refused if it would pass a neighbour.
    fn set_time(&mut self, index: usize, time: f64) -> PyResult<()> {
        self.keyframe_mut()?.set_time(index, time).map_err(err)
    }
    /// Move key i to any time, re-sorting; returns its new index.
    fn move_key(&mut self, index: usize, time: f64) -> PyResult<usize> {
        self.keyframe_mut()?.move_key(index, time).map_err(err)
    }
    /// Change key i's value.
    fn set_value(&mut self, index: usize, value: f64) -> PyResult<()> {
        self.keyframe_mut()?.set_value(index, value).map_err(err)
    }
    /// Change key i's rules.
    fn set_rules(&mut self, index: usize, rule_in: &str, rule_out: &str) -> PyResult<()> {
        let (a, b) = (rule(rule_in)?, rule(rule_out)?);
        self.keyframe_mut()?.set_rules(index, a, b).map_err(err)
    }
    /// Set key i's tangents (its rules become fixed).
    fn set_tangents(&mut self, index: usize, tangent_in: f64, tangent_out: f64) -> PyResult<()> {
        self.keyframe_mut()?
            .set_tangents(index, tangent_in, tangent_out)
            .map_err(err)
    }
}

/// What a fit achieved on one channel.
#[pyclass(module = "animcurve._animcurve", frozen, get_all)]
struct FitReport {
    channel: String,
    samples: usize,
    keys: usize,
    jumps: usize,
    max_error: f64,
    worst_time: f64,
    tolerance: f64,
    key_percent: f64,
}

#[pymethods]
impl FitReport {
    fn __repr__(&self) -> String {
        format!(
            "FitReport(channel='{}', samples={}, keys={}, max_error={}, tolerance={})",
            self.channel, self.samples, self.keys, self.max_error, self.tolerance
        )
    }
}

/// What compression achieved on one channel.
#[pyclass(module = "animcurve._animcurve", frozen, get_all)]
struct CompressionReport {
    channel: String,
    method: String,
    bytes: usize,
    raw_f32_bytes: usize,
    ratio: f64,
    max_error: f64,
    worst_time: f64,
}

#[pymethods]
impl CompressionReport {
    fn __repr__(&self) -> String {
        format!(
            "CompressionReport(channel='{}', method='{}', bytes={}, ratio={:.2}, max_error={})",
            self.channel, self.method, self.bytes, self.ratio, self.max_error
        )
    }
}

/// Named channels and a play range.
///
/// >>> from animcurve import Channel, Clip, Key
/// >>> clip = Clip({"x": Channel([Key(0, 0), Key(1, 1)]), "y": Channel.expression("2*t")}, range=(0.0, 1.0))
/// >>> clip.evaluate([0.0, 0.5]).tolist()
/// [[0.0, 0.0], [0.5, 1.0]]
/// >>> clip["y"].evaluate(2.0)
/// 4.0
#[pyclass(module = "animcurve._animcurve")]
struct Clip {
    inner: Arc<RsClip>,
    /// The hierarchy of the BVH it was read from, so it can be written back as BVH.
    bvh: Option<animcurve_io::bvh::Bvh>,
}

fn clip_with(inner: RsClip) -> Clip {
    Clip {
        inner: Arc::new(inner),
        bvh: None,
    }
}

#[pymethods]
impl Clip {
    #[new]
    #[pyo3(signature = (channels = None, range = None))]
    fn new(channels: Option<&Bound<'_, PyAny>>, range: Option<(f64, f64)>) -> PyResult<Clip> {
        let mut pairs: Vec<(String, AnyChannel)> = Vec::new();
        if let Some(obj) = channels {
            let items = if obj.hasattr("items")? {
                obj.call_method0("items")?
            } else {
                obj.clone()
            };
            for item in items.try_iter()? {
                let (name, ch): (String, Channel) = item?.extract()?;
                pairs.push((name, ch.inner));
            }
        }
        let range = range.unwrap_or_else(|| {
            pairs
                .iter()
                .filter_map(|(_, c)| c.key_range())
                .fold(None, |acc: Option<(f64, f64)>, r| {
                    Some(acc.map_or(r, |a| (a.0.min(r.0), a.1.max(r.1))))
                })
                .unwrap_or((0.0, 0.0))
        });
        let mut clip = RsClip::with_range(range).map_err(err)?;
        for (name, ch) in pairs {
            clip.push(name, ch).map_err(err)?;
        }
        Ok(clip_with(clip))
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
    fn __getitem__(&self, key: &Bound<'_, PyAny>) -> PyResult<Channel> {
        let index = if let Ok(i) = key.extract::<isize>() {
            let n = self.inner.len() as isize;
            let j = if i < 0 { i + n } else { i };
            if j < 0 || j >= n {
                return Err(PyIndexError::new_err(format!(
                    "channel {i} out of range: the clip has {n} channels"
                )));
            }
            j as usize
        } else {
            let name: String = key.extract()?;
            self.inner
                .index_of(&name)
                .ok_or_else(|| PyKeyError::new_err(format!("no channel named '{name}'")))?
        };
        Ok(Channel {
            inner: self.inner.channels()[index].clone(),
        })
    }
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.names().to_vec()
    }
    #[getter]
    fn range(&self) -> (f64, f64) {
        self.inner.range()
    }
    fn __repr__(&self) -> String {
        format!("Clip({} channels, range={:?})", self.inner.len(), self.inner.range())
    }
    /// Values at `times` as an array of shape (len(times), len(clip)).
    fn evaluate<'py>(&self, py: Python<'py>, times: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let np = py.import("numpy")?;
        let arr: PyReadonlyArrayDyn<'py, f64> = np
            .call_method1("ascontiguousarray", (times, "float64"))?
            .call_method1("ravel", ())?
            .extract()?;
        let ts = arr
            .as_slice()
            .map_err(|_| PyTypeError::new_err("expected an array of times"))?;
        let n = self.inner.len();
        let clip = &self.inner;
        let run = || {
            let mut out = vec![0.0; ts.len() * n];
            let mut cursors = vec![Cursor::default(); n];
            for (row, &t) in out.chunks_mut(n.max(1)).zip(ts) {
                for ((o, ch), cur) in row.iter_mut().zip(clip.channels()).zip(cursors.iter_mut()) {
                    *o = ch.sample(t, Query::Value, cur);
                }
            }
            out
        };
        let out = if ts.len() * n > DETACH_ABOVE {
            py.detach(run)
        } else {
            run()
        };
        PyArray1::from_vec(py, out).reshape([ts.len(), n])
    }
    /// Write the clip: .anim (keyframe channels), .acz (compressed), .bvh (clips read from BVH).
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("anim") => {
                let channels = self
                    .inner
                    .names()
                    .iter()
                    .zip(self.inner.channels())
                    .map(|(n, c)| {
                        c.as_keyframe().cloned().ok_or_else(|| {
                            err(format!(
                                "channel '{n}' is {}; fit the clip first (Clip.fit) to save it as .anim",
                                c.kind()
                            ))
                        })
                    })
                    .collect::<PyResult<Vec<_>>>()?;
                animcurve_io::anim::save(
                    &path,
                    &animcurve_io::anim::AnimFile {
                        range: Some(self.inner.range()),
                        channels,
                    },
                )
                .map_err(format_err)
            }
            Some("acz") => animcurve_io::acz::save(&path, &self.inner).map_err(format_err),
            Some("bvh") => {
                let template = self.bvh.as_ref().ok_or_else(|| {
                    err("only a clip read from a BVH file can be written as BVH (it needs a hierarchy)")
                })?;
                let out = template
                    .with_motion_from(&self.inner, template.frame_time)
                    .map_err(format_err)?;
                animcurve_io::bvh::save(&path, &out).map_err(format_err)
            }
            _ => Err(err(format!(
                "{}: unknown file type (expected .anim, .acz or .bvh)",
                path.display()
            ))),
        }
    }
    /// Fit keyframes to every channel: returns (clip, reports).
    #[pyo3(signature = (tolerance, rotation_tolerance = None, rate = 60.0))]
    fn fit(
        &self,
        py: Python<'_>,
        tolerance: f64,
        rotation_tolerance: Option<f64>,
        rate: f64,
    ) -> PyResult<(Clip, Vec<FitReport>)> {
        let clip = self.inner.clone();
        let (fitted, reports) = py
            .detach(|| {
                fit_clip(
                    &clip,
                    animcurve::fit::tolerance_by_name(tolerance, rotation_tolerance),
                    1.0 / rate,
                    |_| {},
                )
            })
            .map_err(|(name, e)| err(format!("channel {name}: {e}")))?;
        let reports = self
            .inner
            .names()
            .iter()
            .zip(reports)
            .map(|(n, r)| FitReport {
                channel: n.clone(),
                samples: r.samples,
                keys: r.keys,
                jumps: r.jumps,
                max_error: r.max_error,
                worst_time: r.worst_time,
                tolerance: r.tolerance,
                key_percent: r.key_percent(),
            })
            .collect();
        Ok((
            Clip {
                inner: Arc::new(fitted),
                bvh: self.bvh.clone(),
            },
            reports,
        ))
    }
    /// Compress every channel: returns (clip, reports). `prefer="playback"` leaves out the
    /// resampled methods, so a player decodes each frame as one row (somewhat larger).
    #[pyo3(signature = (tolerance, rotation_tolerance = None, rate = 60.0, prefer = "size"))]
    fn compress(
        &self,
        py: Python<'_>,
        tolerance: f64,
        rotation_tolerance: Option<f64>,
        rate: f64,
        prefer: &str,
    ) -> PyResult<(Clip, Vec<CompressionReport>)> {
        let prefer = match prefer {
            "size" => Prefer::Size,
            "playback" => Prefer::Playback,
            other => return Err(err(format!("prefer: expected 'size' or 'playback', found '{other}'"))),
        };
        let clip = self.inner.clone();
        let packed = py
            .detach(|| {
                compress_clip_preferring(
                    &clip,
                    animcurve::fit::tolerance_by_name(tolerance, rotation_tolerance),
                    1.0 / rate,
                    prefer,
                    |_| {},
                )
            })
            .map_err(|(name, e)| err(format!("channel {name}: {e}")))?;
        let reports = packed
            .names()
            .iter()
            .zip(packed.channels())
            .filter_map(|(n, c)| match c {
                AnyChannel::Compressed(cc) => {
                    let r = cc.report();
                    Some(CompressionReport {
                        channel: n.clone(),
                        method: r.method.to_string(),
                        bytes: r.bytes,
                        raw_f32_bytes: r.raw_f32_bytes,
                        ratio: r.ratio(),
                        max_error: r.max_error,
                        worst_time: cc.timing().0 + r.worst_sample as f64 * cc.timing().1,
                    })
                }
                _ => None,
            })
            .collect();
        Ok((
            Clip {
                inner: Arc::new(packed),
                bvh: self.bvh.clone(),
            },
            reports,
        ))
    }
    /// The read-only playback form.
    fn compile(&self) -> CompiledClip {
        let compiled = RsCompiled::compile(&self.inner);
        let ctx = compiled.context();
        CompiledClip { inner: compiled, ctx }
    }
    /// Sample into poses at `rate` frames per second.
    fn bake(&self, rate: f64) -> PyResult<BakedClip> {
        Ok(BakedClip {
            inner: RsBaked::bake(&self.inner, rate).map_err(err)?,
        })
    }
    /// A player of this clip with its own time, speed and mode ("once", "loop", "pingpong").
    #[pyo3(signature = (speed = 1.0, mode = "once"))]
    fn player(&self, speed: f64, mode: &str) -> PyResult<Player> {
        let m = match mode {
            "once" => PlayMode::Once,
            "loop" => PlayMode::Loop,
            "pingpong" | "ping-pong" => PlayMode::PingPong,
            other => {
                return Err(err(format!(
                    "expected a play mode (once, loop, pingpong), found '{other}'"
                )))
            }
        };
        Ok(Player {
            inner: RsPlayer::new(self.inner.clone()).with_speed(speed).with_mode(m),
        })
    }
}

/// The compiled playback form (f32 values), with one instance's context inside.
#[pyclass(module = "animcurve._animcurve")]
struct CompiledClip {
    inner: RsCompiled,
    ctx: CompiledContext,
}

#[pymethods]
impl CompiledClip {
    /// Values at `times` as float32, shape (len(times), channels).
    fn sample<'py>(&mut self, py: Python<'py>, times: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.inner.len();
        let mut out = vec![0.0f32; times.len() * n];
        for (row, &t) in out.chunks_mut(n.max(1)).zip(&times) {
            self.inner.sample(&mut self.ctx, t, row);
        }
        PyArray1::from_vec(py, out).reshape([times.len(), n])
    }
    /// Bytes of the shared tables.
    #[getter]
    fn bytes(&self) -> usize {
        self.inner.bytes()
    }
}

/// A clip baked into poses (frames x channels, float32).
#[pyclass(module = "animcurve._animcurve")]
struct BakedClip {
    inner: RsBaked,
}

#[pymethods]
impl BakedClip {
    #[getter]
    fn frames(&self) -> usize {
        self.inner.frames()
    }
    #[getter]
    fn rate(&self) -> f64 {
        self.inner.rate()
    }
    /// The frames as a (frames, channels) float32 array.
    fn to_numpy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.inner.len();
        let data: Vec<f32> = (0..self.inner.frames())
            .flat_map(|f| self.inner.frame(f).unwrap_or(&[]).to_vec())
            .collect();
        PyArray1::from_vec(py, data).reshape([self.inner.frames(), n])
    }
    /// Values at `times` (the two nearest frames interpolated), shape (len(times), channels).
    fn sample<'py>(&self, py: Python<'py>, times: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.inner.len();
        let mut out = vec![0.0f32; times.len() * n];
        for (row, &t) in out.chunks_mut(n.max(1)).zip(&times) {
            self.inner.sample(t, row);
        }
        PyArray1::from_vec(py, out).reshape([times.len(), n])
    }
    /// Back to a clip of raw channels.
    fn to_clip(&self) -> PyResult<Clip> {
        Ok(clip_with(self.inner.to_clip().map_err(err)?))
    }
}

/// One instance playing a shared clip.
#[pyclass(module = "animcurve._animcurve")]
struct Player {
    inner: RsPlayer,
}

#[pymethods]
impl Player {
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
    /// The pose now, one value per channel.
    fn evaluate<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut pose = Pose::default();
        self.inner.evaluate(&mut pose);
        PyArray1::from_vec(py, pose.values)
    }
}

/// Read a clip: .anim, .bvh or .acz (by extension).
#[pyfunction]
fn load(path: std::path::PathBuf) -> PyResult<Clip> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("anim") => Ok(clip_with(animcurve_io::anim_to_clip(
            &animcurve_io::anim::load(&path).map_err(format_err)?,
        ))),
        Some("bvh") => {
            let b = animcurve_io::bvh::load(&path).map_err(format_err)?;
            let clip = b.to_clip().map_err(format_err)?;
            Ok(Clip {
                inner: Arc::new(clip),
                bvh: Some(b),
            })
        }
        Some("acz") => Ok(clip_with(animcurve_io::acz::load(&path).map_err(format_err)?)),
        _ => {
            if !path.exists() {
                return Err(PyFileNotFoundError::new_err(format!(
                    "{}: no such file",
                    path.display()
                )));
            }
            Err(err(format!(
                "{}: unknown file type (expected .anim, .bvh or .acz)",
                path.display()
            )))
        }
    }
}

/// The shortest round-trip text for a float, exactly as the CLI prints it.
#[pyfunction]
fn format_float(x: f64) -> String {
    animcurve::format_f64(x)
}

#[pymodule]
fn _animcurve(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("AnimcurveError", m.py().get_type::<AnimcurveError>())?;
    m.add_class::<Key>()?;
    m.add_class::<Channel>()?;
    m.add_class::<Clip>()?;
    m.add_class::<CompiledClip>()?;
    m.add_class::<BakedClip>()?;
    m.add_class::<Player>()?;
    m.add_class::<FitReport>()?;
    m.add_class::<CompressionReport>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(format_float, m)?)?;
    Ok(())
}
