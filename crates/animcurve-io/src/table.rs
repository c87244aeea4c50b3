//! The text and JSON tables `animcurve eval` prints. They live here, not in the binary,
//! so every front end (the CLI, the browser build) writes the very same bytes.
//!
//! ```
//! use animcurve::{Channel, Clip, Key, Query};
//! let mut clip = Clip::new((0.0, 1.0));
//! clip.push("up", Channel::from_keys([Key::new(0.0, 0.0), Key::new(1.0, 2.0)]).unwrap()).unwrap();
//! let text = animcurve_io::table::eval_text(&clip, &[0], &[0.5, -0.0], Query::Value);
//! assert_eq!(text, "0.5 1\n-0 0\n");
//! ```

use animcurve::format::write_f64;
use animcurve::rotation::{quat_to_euler, EulerOrder, RotationChannel};
use animcurve::{Clip, Cursor, Query};

/// What `eval` prints: scalar channels by index, then rotation tracks by index, and how a
/// rotation is written.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Selection {
    /// Scalar channels, in print order.
    pub scalars: Vec<usize>,
    /// Rotation tracks, printed after the scalars.
    pub rotations: Vec<usize>,
    /// Print rotations as Euler angles of this order (degrees) instead of `w x y z`.
    pub euler: Option<EulerOrder>,
}

impl Selection {
    /// These scalar channels and no rotation tracks.
    pub fn scalars(scalars: &[usize]) -> Selection {
        Selection {
            scalars: scalars.to_vec(),
            ..Selection::default()
        }
    }
}

/// The numbers a rotation track gives for `query` at `t`: `w x y z` (or, with `euler`,
/// the three angles in degrees) for a value; the local angular velocity `x y z` in rad/s
/// for a derivative.
pub fn rotation_numbers(track: &RotationChannel, t: f64, query: Query, euler: Option<EulerOrder>) -> Vec<f64> {
    let (q, w) = track.sample(t, query);
    match (query, euler) {
        (Query::Derivative | Query::DerivativeLeft, _) => w.to_array().to_vec(),
        (_, Some(order)) => quat_to_euler(q, order).map(f64::to_degrees).to_vec(),
        (_, None) => vec![q.w, q.x, q.y, q.z],
    }
}

/// One line per time: the time, then each selected channel's value, shortest round-trip
/// numbers separated by one space. Sequential times reuse one cursor per channel.
pub fn eval_text(clip: &Clip, selected: &[usize], times: &[f64], query: Query) -> String {
    eval_text_of(clip, &Selection::scalars(selected), times, query)
}

/// [`eval_text`] for a selection that may hold rotation tracks: their numbers
/// ([`rotation_numbers`]) follow the scalar values on each line.
pub fn eval_text_of(clip: &Clip, selected: &Selection, times: &[f64], query: Query) -> String {
    eval_rows_text(clip, selected, &Row::at_times(times), query)
}

/// One printed row of `eval`: the time printed, the clip time evaluated (a retimed row
/// evaluates at its warped time) and the factor on rates (the warp's slope: a derivative
/// is the clip's rate there times it; 1 for plain times).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// The time printed.
    pub label: f64,
    /// The clip time evaluated.
    pub time: f64,
    /// Multiplies derivatives (chain rule through a retime).
    pub rate: f64,
}

impl Row {
    /// Rows printing and evaluating each time as it is.
    pub fn at_times(times: &[f64]) -> Vec<Row> {
        times
            .iter()
            .map(|&t| Row {
                label: t,
                time: t,
                rate: 1.0,
            })
            .collect()
    }
}

/// The numbers of one row: the selected scalars, then the rotation tracks' numbers.
fn row_numbers(
    clip: &Clip,
    selected: &Selection,
    row: &Row,
    query: Query,
    cursors: &mut [Cursor],
    mut each: impl FnMut(usize, f64),
) {
    let scale = |x: f64| {
        if query.is_derivative() && row.rate != 1.0 {
            x * row.rate
        } else {
            x
        }
    };
    for (j, &c) in selected.scalars.iter().enumerate() {
        each(j, scale(clip.channels()[c].sample(row.time, query, &mut cursors[c])));
    }
    let first = selected.scalars.len();
    for (j, &r) in selected.rotations.iter().enumerate() {
        for x in rotation_numbers(&clip.rotations()[r], row.time, query, selected.euler) {
            each(first + j, scale(x));
        }
    }
}

/// [`eval_text_of`] for rows that may be retimed.
pub fn eval_rows_text(clip: &Clip, selected: &Selection, rows: &[Row], query: Query) -> String {
    let mut cursors = vec![Cursor::default(); clip.len()];
    let mut out = String::new();
    for row in rows {
        write_f64(&mut out, row.label);
        row_numbers(clip, selected, row, query, &mut cursors, |_, x| {
            out.push(' ');
            write_f64(&mut out, x);
        });
        out.push('\n');
    }
    out
}

/// A number for JSON: shortest round trip, `null` when not finite.
pub fn json_number(out: &mut String, x: f64) {
    if x.is_finite() {
        write_f64(out, x);
    } else {
        out.push_str("null");
    }
}

/// The name `--json` output gives a query.
pub fn query_name(query: Query) -> &'static str {
    match query {
        Query::Value => "value",
        Query::ValueLeft => "value_left",
        Query::Derivative => "derivative",
        Query::DerivativeLeft => "derivative_left",
    }
}

/// `{"query", "channels", "channel_names", "rows": [{"time", "values"}]}` on one line,
/// then a newline.
pub fn eval_json(clip: &Clip, selected: &[usize], times: &[f64], query: Query) -> String {
    eval_json_of(clip, &Selection::scalars(selected), times, query)
}

/// [`eval_json`] for a selection that may hold rotation tracks: then the object also has
/// `"rotation_tracks"` (their names) and each row `"rotations"` (one array of
/// [`rotation_numbers`] per track).
pub fn eval_json_of(clip: &Clip, selected: &Selection, times: &[f64], query: Query) -> String {
    eval_rows_json(clip, selected, &Row::at_times(times), query)
}

/// [`eval_json_of`] for rows that may be retimed.
pub fn eval_rows_json(clip: &Clip, selected: &Selection, rows: &[Row], query: Query) -> String {
    let mut cursors = vec![Cursor::default(); clip.len()];
    let idx: Vec<String> = selected.scalars.iter().map(|c| c.to_string()).collect();
    let names: Vec<String> = selected
        .scalars
        .iter()
        .map(|&c| serde_json::Value::from(clip.names()[c].as_str()).to_string())
        .collect();
    let mut out = format!(
        "{{\"query\":\"{}\",\"channels\":[{}],\"channel_names\":[{}],",
        query_name(query),
        idx.join(","),
        names.join(",")
    );
    if !selected.rotations.is_empty() {
        let names: Vec<String> = selected
            .rotations
            .iter()
            .map(|&r| serde_json::Value::from(clip.rotation_names()[r].as_str()).to_string())
            .collect();
        out.push_str(&format!("\"rotation_tracks\":[{}],", names.join(",")));
    }
    out.push_str("\"rows\":[");
    let scalars = selected.scalars.len();
    for (r, row) in rows.iter().enumerate() {
        out.push_str(if r == 0 { "{\"time\":" } else { ",{\"time\":" });
        json_number(&mut out, row.label);
        out.push_str(",\"values\":[");
        // Scalars as a list; each rotation track's numbers as a list of its own.
        let mut last: Option<usize> = None;
        row_numbers(clip, selected, row, query, &mut cursors, |j, x| {
            if j < scalars {
                if j > 0 {
                    out.push(',');
                }
            } else if last != Some(j) {
                out.push_str(if j == scalars { "],\"rotations\":[[" } else { "],[" });
            } else {
                out.push(',');
            }
            last = Some(j);
            json_number(&mut out, x);
        });
        if scalars == 0 && !selected.rotations.is_empty() && last.is_none() {
            out.push_str("],\"rotations\":[[");
        }
        out.push(']');
        if !selected.rotations.is_empty() {
            out.push(']');
        }
        out.push('}');
    }
    out.push_str("]}\n");
    out
}

/// A CSV field as RFC 4180 writes it: as it is, or in double quotes (inner quotes
/// doubled) when it holds a comma, a quote or a line end.
pub fn csv_field(out: &mut String, text: &str) {
    if text.contains([',', '"', '\n', '\r']) {
        out.push('"');
        out.push_str(&text.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(text);
    }
}

/// The table `animcurve bake` writes: a header `time,name,...`, then one row per frame
/// `start + f / rate` for `frames` frames, the values straight from the channels.
pub fn baked_csv(clip: &Clip, rate: f64, frames: usize) -> String {
    let start = clip.range().0;
    baked_csv_at(clip, frames, |f| start + f as f64 / rate)
}

/// [`baked_csv`] with frame `f` at `frame_time(f)` (an exact rate's times).
pub fn baked_csv_at(clip: &Clip, frames: usize, frame_time: impl Fn(usize) -> f64) -> String {
    let mut out = String::from("time");
    for n in clip.names() {
        out.push(',');
        csv_field(&mut out, n);
    }
    out.push('\n');
    let mut cursors = vec![Cursor::default(); clip.len()];
    for f in 0..frames {
        let t = frame_time(f);
        write_f64(&mut out, t);
        for (ch, cursor) in clip.channels().iter().zip(&mut cursors) {
            out.push(',');
            write_f64(&mut out, ch.sample(t, Query::Value, cursor));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_only_what_needs_it() {
        let mut out = String::new();
        for name in ["hip.Xrotation", "a,b", "say \"hi\"", "two\nlines"] {
            csv_field(&mut out, name);
            out.push('|');
        }
        assert_eq!(out, "hip.Xrotation|\"a,b\"|\"say \"\"hi\"\"\"|\"two\nlines\"|");
    }
}
