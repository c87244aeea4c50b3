//! The one place Python errors are made: `AnimcurveError` (a `ValueError`) for what the
//! library refuses, `FileNotFoundError` for a missing file, `TypeError` for a wrong kind of
//! argument, `MemoryError` for an output table larger than memory; and the words a Python
//! argument is parsed from.

use animcurve::fit::BadArgument;
use animcurve::{Extrapolation, Query, TangentRule};
use animcurve_io::FormatError;
use pyo3::exceptions::{PyFileNotFoundError, PyIndexError, PyKeyError, PyMemoryError, PyTypeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    _animcurve,
    AnimcurveError,
    PyValueError,
    "An animcurve error: a bad file, argument, time or edit. Derives from ValueError."
);

pub(crate) fn err(e: impl std::fmt::Display) -> PyErr {
    AnimcurveError::new_err(e.to_string())
}

pub(crate) fn format_err(e: FormatError) -> PyErr {
    match e {
        FormatError::NotFound { .. } => PyFileNotFoundError::new_err(e.to_string()),
        other => err(other),
    }
}

/// An argument of the wrong Python type.
pub(crate) fn type_err(text: impl Into<String>) -> PyErr {
    PyTypeError::new_err(text.into())
}

/// An index past the end.
pub(crate) fn index_err(text: impl Into<String>) -> PyErr {
    PyIndexError::new_err(text.into())
}

/// Room for an output of `rows` times x `columns` values a time, or a `MemoryError` saying
/// how much was asked (as numpy says it) instead of the process aborting.
pub(crate) fn table<T>(rows: usize, columns: usize) -> PyResult<Vec<T>> {
    animcurve::limits::reserve_table(rows, columns).map_err(|e| PyMemoryError::new_err(e.to_string()))
}

/// A [`table`] of `rows` x `columns` zeros, for calls that write whole rows in place.
pub(crate) fn zeroed_table(rows: usize, columns: usize) -> PyResult<Vec<f32>> {
    let mut out = table(rows, columns)?;
    out.resize(rows * columns, 0.0);
    Ok(out)
}

/// A name that is not there.
pub(crate) fn key_err(text: impl Into<String>) -> PyErr {
    PyKeyError::new_err(text.into())
}

/// A bad accuracy argument, named as the Python keyword (`rotation_tolerance: expected ...`).
pub(crate) fn argument_err(e: BadArgument) -> PyErr {
    err(format!("{}: {}", e.name, e.message()))
}

pub(crate) fn rule(name: &str) -> PyResult<TangentRule> {
    name.parse().map_err(err)
}

pub(crate) fn mode(name: &str) -> PyResult<Extrapolation> {
    name.parse().map_err(err)
}

pub(crate) fn query(left: bool, derivative: bool) -> Query {
    match (derivative, left) {
        (false, false) => Query::Value,
        (false, true) => Query::ValueLeft,
        (true, false) => Query::Derivative,
        (true, true) => Query::DerivativeLeft,
    }
}
