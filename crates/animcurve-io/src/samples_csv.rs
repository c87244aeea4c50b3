//! Reading a table of samples: the `.csv` that `bake` and `convert` write, or any like
//! it (a spreadsheet's, pandas' `to_csv(index=False)`): a header `time,name,...`, then one
//! row per sample time, a number per channel (RFC 4180; names may be quoted).
//!
//! Times at a fixed rate (each within a millionth of a period of `t0 + i * period`) make
//! raw channels at that rate, linear between samples, as a BVH's frames do: what `fit` and
//! `compress` take as samples. Other increasing times make keyframe channels with linear
//! tangents through every row. The clip's range is the first time to the last. A table
//! holds no rotation tracks and no markers.
//!
//! ```
//! let clip = animcurve_io::samples_csv::parse("t.csv", "time,up\n0,0\n0.5,1\n1,4\n").unwrap();
//! assert_eq!(clip.names(), ["up"]);
//! assert_eq!(clip.channels()[0].evaluate(0.75), 2.5);
//! ```

use animcurve::raw::{Interpolation, RawChannel};
use animcurve::{AnyChannel, Channel, Clip, Key, TangentRule};

use crate::text::{ParseError, Position};
use crate::FormatError;

/// Whether `text` starts as such a table: its first field (after white space) is `time`,
/// followed by a comma.
pub fn looks_like(text: &[u8]) -> bool {
    let start = text.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(text.len());
    let head = &text[start..];
    head.len() > 4 && head[..4].eq_ignore_ascii_case(b"time") && head[4] == b','
}

/// Parse a table of samples; `file` names it in errors.
pub fn parse(file: &str, text: &str) -> Result<Clip, FormatError> {
    let refuse = |line: u64, column: usize, expected: &str, found: String| {
        FormatError::Parse(ParseError {
            file: file.to_string(),
            at: Position {
                line: line as usize,
                column,
            },
            expected: expected.to_string(),
            found,
        })
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(false)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| refuse(1, 1, "a header of column names", e.to_string()))?
        .clone();
    let names: Vec<String> = header.iter().skip(1).map(|n| n.trim().to_string()).collect();
    if names.is_empty() {
        return Err(refuse(
            1,
            1,
            "a header 'time,' then a name a channel",
            format!("'{}'", header.as_slice()),
        ));
    }
    if let Some(k) = names.iter().position(String::is_empty) {
        return Err(refuse(
            1,
            column_of(&header, k + 1),
            "a channel name",
            "an empty name".to_string(),
        ));
    }
    let mut times: Vec<f64> = Vec::new();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for row in reader.records() {
        let row = row.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            match e.kind() {
                csv::ErrorKind::UnequalLengths { len, .. } => refuse(
                    line,
                    1,
                    &format!("{} fields, as the header has", header.len()),
                    format!("{len}"),
                ),
                _ => refuse(line, 1, "a row of numbers", e.to_string()),
            }
        })?;
        let line = row.position().map_or(0, |p| p.line());
        let mut numbers = row.iter().enumerate().map(|(k, field)| {
            let what = if k == 0 {
                "a time".to_string()
            } else {
                format!("a number for '{}'", names[k - 1])
            };
            match field.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(refuse(line, column_of(&row, k), &what, format!("'{field}'"))),
            }
        });
        let t = numbers.next().expect("a row has the header's fields, at least one")?;
        if let Some(&before) = times.last() {
            if t <= before {
                return Err(refuse(line, 1, &format!("a time after {before}"), format!("'{t}'")));
            }
        }
        times.push(t);
        for (column, x) in columns.iter_mut().zip(numbers) {
            column.push(x?);
        }
    }
    let (Some(&first), Some(&last)) = (times.first(), times.last()) else {
        return Err(refuse(
            2,
            1,
            "a row of samples after the header",
            "the end of the file".to_string(),
        ));
    };
    let period = fixed_period(&times);
    let mut clip = Clip::with_range((first, last)).map_err(|e| FormatError::Unsupported(format!("{file}: {e}")))?;
    for (name, values) in names.into_iter().zip(columns) {
        let channel = match period {
            Some(period) => RawChannel::with_period(first, period, values, Interpolation::Linear)
                .map(AnyChannel::Raw)
                .map_err(|e| e.to_string()),
            None => Channel::from_keys(
                times
                    .iter()
                    .zip(values)
                    .map(|(&t, v)| Key::with_rules(t, v, TangentRule::Linear, TangentRule::Linear)),
            )
            .map(AnyChannel::Keyframe)
            .map_err(|e| e.to_string()),
        }
        .map_err(|e| FormatError::Unsupported(format!("{file}: channel '{name}': {e}")))?;
        clip.push(name, channel)
            .map_err(|e| FormatError::Unsupported(format!("{file}: {e}")))?;
    }
    Ok(clip)
}

/// The period of times at a fixed rate (each within a millionth of it of where the rate
/// puts it: the rounding of a printed `start + i / rate`), else `None` (one row included).
fn fixed_period(times: &[f64]) -> Option<f64> {
    let (&first, &last) = (times.first()?, times.last()?);
    let steps = times.len().checked_sub(1).filter(|&n| n > 0)?;
    let period = (last - first) / steps as f64;
    let on_grid = times
        .iter()
        .enumerate()
        .all(|(i, &t)| (t - (first + i as f64 * period)).abs() <= 1e-6 * period);
    (period > 0.0 && on_grid).then_some(period)
}

/// The 1-based column where field `k` of `record` starts (as written unquoted).
fn column_of(record: &csv::StringRecord, k: usize) -> usize {
    1 + record.iter().take(k).map(|f| f.chars().count() + 1).sum::<usize>()
}
