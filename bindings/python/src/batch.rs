//! One clip of a batch fit, for `animcurve.batch` (a Dask task calls this with a path).

use std::time::Instant;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What a fit of one file achieved: channels, frames, keys, samples, and the largest
/// error with its channel and time.
struct Fitted {
    channels: usize,
    frames: usize,
    keys: usize,
    samples: usize,
    worst: Option<(f64, String, f64)>,
}

/// Fit the clip file `input` and write the course's `.anim` at `output`, as
/// `animcurve fit INPUT -o OUTPUT --tolerance T` does (the same bytes); returns the
/// report line `animcurve batch` writes for it (status "failed" with the error for a
/// file that cannot be read or fitted, rather than raising).
#[pyfunction]
#[pyo3(signature = (input, output, tolerance, rotation_tolerance = None, rate = 60.0))]
pub(crate) fn fit_file<'py>(
    py: Python<'py>,
    input: std::path::PathBuf,
    output: std::path::PathBuf,
    tolerance: f64,
    rotation_tolerance: Option<f64>,
    rate: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let started = Instant::now();
    let result = py.detach(|| -> Result<Fitted, String> {
        animcurve::fit::check_accuracy(tolerance, rotation_tolerance, rate)
            .map_err(|e| format!("{}: {}", e.name, e.message()))?;
        let clip = animcurve_io::registry::load_clip(&input).map_err(|e| e.to_string())?;
        let tolerance_for = animcurve::fit::tolerance_by_name(tolerance, rotation_tolerance);
        let (fitted, reports) = animcurve::fit::fit_clip(&clip, tolerance_for, 1.0 / rate, |_| {})
            .map_err(|e| format!("{}: {e}", input.display()))?;
        if let Some(dir) = output.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot make the folder: {e}", dir.display()))?;
        }
        animcurve_io::anim::save_clip(&output, &fitted).map_err(|e| e.to_string())?;
        let totals = animcurve::fit::FitReport::totals(&reports);
        Ok(Fitted {
            channels: reports.len(),
            frames: totals.frames,
            keys: totals.keys,
            samples: totals.samples,
            worst: totals
                .worst
                .map(|i| (reports[i].max_error, clip.names()[i].clone(), reports[i].worst_time)),
        })
    });
    let record = PyDict::new(py);
    record.set_item("clip", input.display().to_string())?;
    record.set_item("output", output.display().to_string())?;
    record.set_item("unit", "keys")?;
    let none = py.None();
    match result {
        Ok(Fitted {
            channels,
            frames,
            keys,
            samples,
            worst,
        }) => {
            record.set_item("status", "done")?;
            record.set_item("channels", channels)?;
            record.set_item("frames", frames)?;
            record.set_item("size", keys)?;
            record.set_item("ratio", keys as f64 / samples.max(1) as f64)?;
            match worst {
                Some((e, channel, t)) => {
                    record.set_item("max_error", e)?;
                    record.set_item("worst_channel", channel)?;
                    record.set_item("worst_time", t)?;
                }
                None => {
                    for k in ["max_error", "worst_channel", "worst_time"] {
                        record.set_item(k, &none)?;
                    }
                }
            }
            record.set_item("error", &none)?;
        }
        Err(e) => {
            record.set_item("status", "failed")?;
            for k in ["channels", "frames", "size"] {
                record.set_item(k, 0)?;
            }
            for k in ["ratio", "max_error", "worst_channel", "worst_time"] {
                record.set_item(k, &none)?;
            }
            record.set_item("error", e)?;
        }
    }
    record.set_item("seconds", started.elapsed().as_secs_f64())?;
    Ok(record)
}
