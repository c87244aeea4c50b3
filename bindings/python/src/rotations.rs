//! Rotations from Python: Euler angles and quaternions as numpy arrays ((N, 3) angles,
//! (N, 4) quaternions `w x y z`), and the Euler filter.

use animcurve::rotation::{self, EulerOrder};
use glam::DQuat;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::errors::{err, type_err};

/// `values` as rows of `width` numbers: a (N, width) array or one row of `width`.
fn rows<'py>(values: &Bound<'py, PyAny>, width: usize, what: &str) -> PyResult<Vec<Vec<f64>>> {
    let np = values.py().import("numpy")?;
    let arr = np.call_method1("asarray", (values, "float64"))?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    let arr = if ndim == 1 {
        arr.call_method1("reshape", (1, -1))?
    } else {
        arr
    };
    let arr: PyReadonlyArray2<'py, f64> = arr
        .extract()
        .map_err(|_| type_err(format!("{what}: expected an array of shape (N, {width}) or ({width},)")))?;
    let view = arr.as_array();
    if view.ncols() != width {
        return Err(err(format!(
            "{what}: expected {width} numbers a row, found shape {:?}",
            view.shape()
        )));
    }
    Ok(view.rows().into_iter().map(|r| r.to_vec()).collect())
}

fn order(text: &str) -> PyResult<EulerOrder> {
    text.parse().map_err(err)
}

fn to_array<'py>(py: Python<'py>, rows: Vec<Vec<f64>>, width: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = rows.len();
    numpy::PyArray1::from_vec(py, rows.into_iter().flatten().collect()).reshape([n, width])
}

/// Quaternions (N, 4) `w x y z` of Euler angles (N, 3) in `order` ("ZXY": intrinsic, as BVH
/// lists its channels; "zxy": extrinsic).
#[pyfunction]
#[pyo3(signature = (angles, order, degrees = false))]
pub(crate) fn euler_to_quat<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
    order: &str,
    degrees: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let order = self::order(order)?;
    let out = rows(angles, 3, "angles")?
        .into_iter()
        .map(|r| {
            let a = if degrees {
                [r[0].to_radians(), r[1].to_radians(), r[2].to_radians()]
            } else {
                [r[0], r[1], r[2]]
            };
            let q = rotation::euler_to_quat(a, order);
            vec![q.w, q.x, q.y, q.z]
        })
        .collect();
    to_array(py, out, 4)
}

/// Euler angles (N, 3) in `order` of quaternions (N, 4) `w x y z` (any length but zero;
/// q and -q give the same angles). In gimbal lock the last angle applied is 0.
#[pyfunction]
#[pyo3(signature = (quats, order, degrees = false))]
pub(crate) fn quat_to_euler<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    order: &str,
    degrees: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let order = self::order(order)?;
    let out = rows(quats, 4, "quats")?
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            let q = DQuat::from_xyzw(r[1], r[2], r[3], r[0]);
            let n = q.length();
            if !(n.is_finite() && n > 0.0) {
                return Err(err(format!("quats: row {i} is not a rotation (length {n})")));
            }
            let e = rotation::quat_to_euler(q, order);
            Ok(if degrees {
                e.iter().map(|x| x.to_degrees()).collect()
            } else {
                e.to_vec()
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    to_array(py, out, 3)
}

/// Euler angles (N, 3), frame after frame, with each triple replaced by the equivalent one
/// nearest the frame before (no 360-degree wraps, no 180-degree flips; every rotation kept).
#[pyfunction]
#[pyo3(signature = (angles, degrees = false))]
pub(crate) fn euler_filter<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
    degrees: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut frames: Vec<[f64; 3]> = rows(angles, 3, "angles")?
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect();
    rotation::euler_filter_in(&mut frames, if degrees { 180.0 } else { std::f64::consts::PI });
    let out = frames.into_iter().map(|f| f.to_vec()).collect();
    to_array(py, out, 3)
}

/// A rotation channel: unit quaternion keys (N, 4) `w x y z` at times (N,), played through
/// the same time mapping as every channel. `interpolation`: "linear" (slerp on the shorter
/// arc), "step", "nlerp", "cubic" (glTF CUBICSPLINE; `tangents` (N, 2, 4): in and out per
/// key, per second), "spline" (the C1 spline of Kim, Kim and Shin; `rules`: per key an
/// (in, out) pair of "flat", "linear", "smooth" or an angular velocity [x, y, z] in rad/s;
/// all "smooth" when absent).
#[pyclass(module = "animcurve._animcurve", from_py_object)]
#[derive(Clone)]
pub(crate) struct RotationChannel {
    pub(crate) inner: rotation::RotationChannel,
}

fn quat_rows(rows: Vec<Vec<f64>>) -> Vec<DQuat> {
    rows.into_iter()
        .map(|r| DQuat::from_xyzw(r[1], r[2], r[3], r[0]))
        .collect()
}

/// `(N, 4)` `w x y z` of `at(t)` for each time.
fn quats_at<'py>(py: Python<'py>, times: &[f64], at: impl Fn(f64) -> DQuat) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let out = times
        .iter()
        .map(|&t| {
            let q = at(t);
            vec![q.w, q.x, q.y, q.z]
        })
        .collect();
    to_array(py, out, 4)
}

/// A side's rule: a word, or an angular velocity of three numbers.
fn angular_tangent(obj: &Bound<'_, PyAny>, key: usize) -> PyResult<rotation::AngularTangent> {
    use rotation::AngularTangent as A;
    if let Ok(word) = obj.extract::<String>() {
        return match word.as_str() {
            "flat" => Ok(A::Flat),
            "linear" => Ok(A::Linear),
            "smooth" => Ok(A::Smooth),
            other => Err(err(format!(
                "rules: key {key}: expected flat, linear, smooth or an angular velocity [x, y, z], found '{other}'"
            ))),
        };
    }
    let w: [f64; 3] = obj
        .extract()
        .map_err(|_| type_err(format!("rules: key {key}: expected a word or three numbers")))?;
    Ok(A::Fixed(glam::DVec3::from_array(w)))
}

#[pymethods]
impl RotationChannel {
    #[new]
    #[pyo3(signature = (times, quats, interpolation = "linear", tangents = None, rules = None, before = "constant", after = "constant"))]
    fn new(
        times: Vec<f64>,
        quats: &Bound<'_, PyAny>,
        interpolation: &str,
        tangents: Option<&Bound<'_, PyAny>>,
        rules: Option<Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>)>>,
        before: &str,
        after: &str,
    ) -> PyResult<RotationChannel> {
        use rotation::RotationInterpolation as I;
        let how = match interpolation {
            // "cubicspline" as well: the word of .anim files, glTF and the command line.
            "cubic" | "cubicspline" => I::CubicSpline,
            word => I::from_name(word).ok_or_else(|| {
                err(format!(
                    "interpolation: expected linear, step, nlerp, cubic or spline, found '{word}'"
                ))
            })?,
        };
        let values = quat_rows(rows(quats, 4, "quats")?);
        let mut ch = rotation::RotationChannel::with_interpolation(times, values, how).map_err(err)?;
        if let Some(t) = tangents {
            let np = t.py().import("numpy")?;
            let flat = np
                .call_method1("asarray", (t, "float64"))?
                .call_method1("reshape", (-1, 4))?;
            let q = quat_rows(rows(&flat, 4, "tangents")?);
            let pairs = q.chunks_exact(2).map(|p| (p[0], p[1])).collect();
            ch = ch.with_tangents(pairs).map_err(err)?;
        } else if how == I::CubicSpline {
            return Err(err("tangents: interpolation='cubic' needs tangents (N, 2, 4)"));
        }
        if how == I::Spline {
            let n = ch.times().len();
            let rules = match rules {
                Some(r) => r
                    .iter()
                    .enumerate()
                    .map(|(k, (a, b))| Ok((angular_tangent(a, k)?, angular_tangent(b, k)?)))
                    .collect::<PyResult<Vec<_>>>()?,
                None => vec![(rotation::AngularTangent::Smooth, rotation::AngularTangent::Smooth); n],
            };
            ch = ch.with_angular_tangents(rules).map_err(err)?;
        }
        Ok(RotationChannel {
            inner: ch.with_extrapolation(crate::errors::mode(before)?, crate::errors::mode(after)?),
        })
    }

    /// Rotations (N, 4) `w x y z` at times (N,).
    fn evaluate<'py>(&self, py: Python<'py>, times: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        quats_at(py, &times, |t| self.inner.evaluate(t))
    }

    /// Limits from the left (N, 4) at times (N,): the earlier key of a jump.
    fn evaluate_left<'py>(&self, py: Python<'py>, times: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        quats_at(py, &times, |t| self.inner.evaluate_left(t))
    }

    /// Angular velocities (N, 3) in rad/s in the rotating (local) frame at times (N,).
    fn angular_velocity<'py>(&self, py: Python<'py>, times: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let out = times
            .iter()
            .map(|&t| self.inner.angular_velocity(t).to_array().to_vec())
            .collect();
        to_array(py, out, 3)
    }

    fn __len__(&self) -> usize {
        self.inner.times().len()
    }

    /// The key times (N,).
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.times())
    }

    /// The key rotations (N, 4), unit `w x y z`.
    #[getter]
    fn quats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        to_array(
            py,
            self.inner
                .values()
                .iter()
                .map(|&q| rotation::wxyz(q).to_vec())
                .collect(),
            4,
        )
    }

    /// The in and out tangents (N, 2, 4) of a "cubic" channel, per second; None otherwise.
    #[getter]
    fn tangents<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<f64>>>> {
        if self.inner.interpolation() != rotation::RotationInterpolation::CubicSpline {
            return Ok(None);
        }
        let flat: Vec<f64> = self
            .inner
            .tangents()
            .iter()
            .flat_map(|(a, b)| [a.w, a.x, a.y, a.z, b.w, b.x, b.y, b.z])
            .collect();
        Ok(Some(PyArray1::from_vec(py, flat).reshape([self.inner.len(), 2, 4])?))
    }

    /// The interpolation, as the constructor takes it: "linear", "step", "nlerp", "cubic"
    /// or "spline".
    #[getter]
    fn interpolation(&self) -> &'static str {
        match self.inner.interpolation() {
            rotation::RotationInterpolation::CubicSpline => "cubic",
            other => other.name(),
        }
    }

    #[getter]
    fn before(&self) -> &'static str {
        self.inner.extrapolation().0.name()
    }

    #[getter]
    fn after(&self) -> &'static str {
        self.inner.extrapolation().1.name()
    }

    /// `(first, last)` key time, or None without keys.
    #[getter]
    fn key_range(&self) -> Option<(f64, f64)> {
        self.inner.key_range()
    }

    fn __repr__(&self) -> String {
        let (b, a) = self.inner.extrapolation();
        format!(
            "RotationChannel(interpolation='{}', len={}, before='{}', after='{}')",
            self.interpolation(),
            self.inner.len(),
            b.name(),
            a.name()
        )
    }
}
