//! `animcurve._animcurve`: the compiled core behind the `animcurve` Python package.
//!
//! Thin by design: every class wraps the Rust type of the same name and meaning, every
//! number goes through the same evaluator as the CLI, and errors carry the CLI's messages
//! (`AnimcurveError`, a `ValueError`; `FileNotFoundError` for a missing file).
//!
//! One module per concept: `channels` (Key, Channel), `clips` (Clip and its playback
//! forms), `players` (Player, Mixer: events, root motion, blending), `formats` (load and save), `rotations` (Euler angles and quaternions), `errors`
//! (every error made, and argument words).

mod batch;
mod channels;
mod clips;
mod compiled_mixer;
mod errors;
mod formats;
mod players;
mod rigs;
mod rotations;
mod timing;

use pyo3::prelude::*;

/// The shortest round-trip text for a float, exactly as the CLI prints it.
#[pyfunction]
fn format_float(x: f64) -> String {
    animcurve::format_f64(x)
}

#[pymodule]
fn _animcurve(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("AnimcurveError", m.py().get_type::<errors::AnimcurveError>())?;
    m.add_class::<channels::Key>()?;
    m.add_class::<channels::Channel>()?;
    m.add_class::<clips::Clip>()?;
    m.add_class::<clips::CompiledClip>()?;
    m.add_class::<clips::BakedClip>()?;
    m.add_class::<players::Player>()?;
    m.add_class::<players::Mixer>()?;
    m.add_class::<compiled_mixer::CompiledMixer>()?;
    m.add_class::<clips::FitReport>()?;
    m.add_class::<clips::CompressionReport>()?;
    m.add_function(wrap_pyfunction!(formats::load, m)?)?;
    m.add_function(wrap_pyfunction!(formats::animation_names, m)?)?;
    m.add_function(wrap_pyfunction!(rigs::load_rig, m)?)?;
    m.add_class::<rigs::Rig>()?;
    m.add_class::<rotations::RotationChannel>()?;
    m.add_function(wrap_pyfunction!(rotations::euler_to_quat, m)?)?;
    m.add_function(wrap_pyfunction!(rotations::quat_to_euler, m)?)?;
    m.add_function(wrap_pyfunction!(rotations::euler_filter, m)?)?;
    m.add_function(wrap_pyfunction!(format_float, m)?)?;
    m.add_function(wrap_pyfunction!(batch::fit_file, m)?)?;
    m.add_function(wrap_pyfunction!(timing::frame_times, m)?)?;
    m.add_function(wrap_pyfunction!(timing::shutter_times, m)?)?;
    m.add_function(wrap_pyfunction!(timing::retime, m)?)?;
    Ok(())
}
