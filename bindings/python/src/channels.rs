//! Keys and channels: `Key`, `Channel`, and evaluation over floats or arrays of any shape.

use animcurve::{
    AnyChannel, Channel as RsChannel, Cursor, Interpolation, Key as RsKey, Query, RawChannel, TangentRule,
};
use numpy::{PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt, PyTuple};

use crate::errors::{err, mode, query, rule, type_err};

/// `(times, values)` arrays.
type TimesAndValues<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Arrays larger than this are evaluated with the GIL released.
pub(crate) const DETACH_ABOVE: usize = 4096;
/// Times per parallel task when an array is large enough to split across cores.
const PARALLEL_CHUNK: usize = 1 << 16;

/// One keyframe: time, value, tangents (value per second) and rules.
///
/// >>> from animcurve import Key
/// >>> Key(1.0, 2.0).rule_in
/// 'smooth'
/// >>> Key(0.0, 0.0, tangent_in=1.5, tangent_out=-1.0).rule_out
/// 'fixed'
#[pyclass(module = "animcurve._animcurve", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct Key {
    pub(crate) inner: RsKey,
}

#[pymethods]
impl Key {
    #[new]
    #[pyo3(signature = (time, value, rule_in = "smooth", rule_out = "smooth", tangent_in = None, tangent_out = None, weight_in = None, weight_out = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        time: f64,
        value: f64,
        rule_in: &str,
        rule_out: &str,
        tangent_in: Option<f64>,
        tangent_out: Option<f64>,
        weight_in: Option<f64>,
        weight_out: Option<f64>,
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
        let mut k = RsKey::with_rules(time, value, rin, rout).weights(weight_in, weight_out);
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
    /// The incoming handle's length in seconds (a weighted tangent), or None: a third of
    /// the span (the Hermite's).
    #[getter]
    fn weight_in(&self) -> Option<f64> {
        self.inner.weight_in
    }
    /// The outgoing handle's length in seconds, or None.
    #[getter]
    fn weight_out(&self) -> Option<f64> {
        self.inner.weight_out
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

fn anti_regression_mode(word: &str) -> PyResult<animcurve::channel::AntiRegression> {
    word.parse().map_err(err)
}

fn to_key(obj: &Bound<'_, PyAny>) -> PyResult<RsKey> {
    if let Ok(k) = obj.extract::<Key>() {
        return Ok(k.inner);
    }
    let t: Bound<'_, PyTuple> = obj
        .cast::<PyTuple>()
        .cloned()
        .map_err(|_| type_err("a key is a Key or a tuple (time, value[, rule_in, rule_out])"))?;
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
            let mut k = RsKey::with_rules(time, value, rin, rout);
            k.tangent_in = tin;
            k.tangent_out = tout;
            Ok(k)
        }
        n => Err(type_err(format!("a key tuple has 2 or 4 items, found {n}"))),
    }
}

/// Evaluate `f` over a float or an array of any shape, same shape back.
fn map_times<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    f: impl Fn(&[f64], &mut [f64]) + Send + Sync,
) -> PyResult<Bound<'py, PyAny>> {
    if t.is_none() {
        // numpy would make None a NaN time without a word.
        return Err(type_err("expected a time (a float) or an array of times, found None"));
    }
    if t.is_instance_of::<PyFloat>() || t.is_instance_of::<PyInt>() {
        let x: f64 = t.extract()?;
        let mut out = [0.0];
        f(&[x], &mut out);
        return Ok(PyFloat::new(py, out[0]).into_any());
    }
    let np = py.import("numpy")?;
    // The shape comes from `asarray`: `ascontiguousarray` makes a 0-d array 1-d, and a
    // 0-d array in must give a 0-d array back.
    let as_array = np.call_method1("asarray", (t, "float64"))?;
    let shape: Vec<usize> = as_array.getattr("shape")?.extract()?;
    let arr = np.call_method1("ascontiguousarray", (as_array,))?;
    let arr: PyReadonlyArrayDyn<'py, f64> = arr
        .extract()
        .map_err(|_| type_err("expected a float or an array of floats"))?;
    let input = arr.as_slice().map_err(|_| type_err("expected a contiguous array"))?;
    // numpy's `empty` reuses freed memory without zeroing it: no page faults, no memset.
    let result = np.call_method1("empty", (shape.clone(), "float64"))?;
    {
        let mut out: numpy::PyReadwriteArrayDyn<'py, f64> = result.extract()?;
        let out = out
            .as_slice_mut()
            .map_err(|_| type_err("numpy.empty gave a non-contiguous array"))?;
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
pub(crate) struct Channel {
    pub(crate) inner: AnyChannel,
}

impl Channel {
    fn keyframe_mut(&mut self) -> PyResult<&mut RsChannel> {
        self.inner.keyframe_mut().map_err(err)
    }
    /// Evaluate a query over many times: large arrays are split across cores, each part
    /// with its own cursor (every search gives the same bits, so the result cannot differ).
    fn sample_many(&self, q: Query) -> impl Fn(&[f64], &mut [f64]) + Send + Sync + '_ {
        move |ts: &[f64], out: &mut [f64]| {
            use rayon::prelude::*;
            let part = |(ts, out): (&[f64], &mut [f64])| {
                self.inner.sample_many(ts, q, out, &mut Cursor::default());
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
    #[pyo3(signature = (keys = Vec::new(), before = "constant", after = "constant", loop_tangents = false, anti_regression = "keep_ratio"))]
    fn new(
        keys: Vec<Bound<'_, PyAny>>,
        before: &str,
        after: &str,
        loop_tangents: bool,
        anti_regression: &str,
    ) -> PyResult<Channel> {
        let keys: Vec<RsKey> = keys.iter().map(to_key).collect::<PyResult<_>>()?;
        let ch = RsChannel::from_keys_with(keys, anti_regression_mode(anti_regression)?)
            .map_err(err)?
            .with_extrapolation(mode(before)?, mode(after)?)
            .with_loop_tangents(loop_tangents);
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
            (Some(r), None) => {
                animcurve::fit::check_rate(r).map_err(crate::errors::argument_err)?;
                1.0 / r
            }
            (None, Some(p)) => {
                if !(p.is_finite() && p > 0.0 && (1.0 / p).is_finite()) {
                    return Err(err(format!(
                        "period: expected seconds per sample, a finite number > 0 whose rate 1 / period is finite, found {}",
                        animcurve::format_f64(p)
                    )));
                }
                p
            }
            _ => return Err(type_err("give exactly one of rate= or period=")),
        };
        let np = values.py().import("numpy")?;
        let arr: PyReadonlyArrayDyn<'_, f64> = np.call_method1("ascontiguousarray", (values, "float64"))?.extract()?;
        if arr.ndim() != 1 {
            return Err(err(format!(
                "values: expected a 1-D array of samples, found {} dimensions (shape {:?})",
                arr.ndim(),
                arr.shape()
            )));
        }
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
    /// Loop tangents (keyframe channels): on a cycling side, the end key's neighbour rules
    /// look across the seam, so a loop has no kink there.
    #[getter]
    fn loop_tangents(&self) -> bool {
        self.inner.as_keyframe().is_some_and(RsChannel::loop_tangents)
    }
    #[setter]
    fn set_loop_tangents(&mut self, on: bool) -> PyResult<()> {
        self.keyframe_mut()?.set_loop_tangents(on);
        Ok(())
    }
    /// How weighted handles are kept from folding a span back in time: "none", "contain",
    /// "keep_ratio" (the default, OpenUSD's) or "keep_start".
    #[getter]
    fn anti_regression(&self) -> &'static str {
        self.inner
            .as_keyframe()
            .map_or("keep_ratio", |c| c.anti_regression().name())
    }
    #[setter]
    fn set_anti_regression(&mut self, mode: &str) -> PyResult<()> {
        let mode = anti_regression_mode(mode)?;
        self.keyframe_mut()?.set_anti_regression(mode);
        Ok(())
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
