//! Time control from Python: exact frame times (NTSC included), shutter sub-frames, and
//! retiming by a warp channel, as the CLI's `eval --frames/--shutter/--retime` do.

use animcurve::time::{shutter_times as core_shutter, Retime};
use animcurve_io::rate::Rate;
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::errors::err;

/// A rate as Python gives it: a number, or a string as the command line takes it.
fn rate_of(fps: &Bound<'_, PyAny>) -> PyResult<Rate> {
    if let Ok(word) = fps.extract::<String>() {
        return word.parse::<Rate>().map_err(err);
    }
    let x: f64 = fps.extract()?;
    Rate::from_fps(x).map_err(|e| err(format!("fps: {}", e.message())))
}

/// The times of frames `first..=last` after `start` at `fps`: a number (frame f at
/// f / fps), or an exact ratio or word ("30000/1001", "ntsc", "ntsc24", "ntsc60",
/// "film", "pal"; frame f at f den / num), as `animcurve eval --frames` gives them.
#[pyfunction]
#[pyo3(signature = (first, last, fps, start = 0.0))]
pub(crate) fn frame_times<'py>(
    py: Python<'py>,
    first: i64,
    last: i64,
    fps: &Bound<'py, PyAny>,
    start: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let rate = rate_of(fps)?;
    if first > last || last.saturating_sub(first) >= 10_000_000 {
        return Err(err(format!(
            "frames: expected first <= last and at most 10000000 frames, found {first}..{last}"
        )));
    }
    Ok(PyArray1::from_vec(
        py,
        (first..=last).map(|f| rate.frame_time(start, f)).collect(),
    ))
}

/// Motion-blur sample times: for each time, `subframes` centres of equal slices of
/// `[t + open, t + close]`, `open` and `close` in frames of `fps` (a flat array).
#[pyfunction]
#[pyo3(signature = (times, open, close, fps, subframes = 4))]
pub(crate) fn shutter_times<'py>(
    py: Python<'py>,
    times: Vec<f64>,
    open: f64,
    close: f64,
    fps: &Bound<'py, PyAny>,
    subframes: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let frame = 1.0 / rate_of(fps)?.fps();
    if !(open.is_finite() && close.is_finite() && open <= close) || subframes == 0 {
        return Err(err(format!(
            "shutter: expected open <= close (frames) and subframes >= 1, found {open}, {close}, {subframes}"
        )));
    }
    let out: Vec<f64> = times
        .iter()
        .flat_map(|&t| core_shutter(t, open * frame, close * frame, subframes))
        .collect();
    Ok(PyArray1::from_vec(py, out))
}

/// Two arrays of the same length.
type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Retime `times` through `warp` (a keyframe Channel): the clip times `warp(t)` and the
/// factor on rates there (the warp's slope), as `eval --retime` evaluates.
#[pyfunction]
pub(crate) fn retime<'py>(py: Python<'py>, times: Vec<f64>, warp: &crate::channels::Channel) -> PyResult<Pair<'py>> {
    let retime = Retime::by(match &warp.inner {
        animcurve::AnyChannel::Keyframe(c) => c.clone(),
        other => {
            return Err(err(format!(
                "a warp is a keyframe channel; this one is {}",
                other.kind()
            )))
        }
    });
    let clip_times: Vec<f64> = times.iter().map(|&t| retime.apply(t)).collect();
    let rates: Vec<f64> = times.iter().map(|&t| retime.rate(t)).collect();
    Ok((PyArray1::from_vec(py, clip_times), PyArray1::from_vec(py, rates)))
}
