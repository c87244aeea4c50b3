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
use animcurve::{Clip, Cursor, Query};

/// One line per time: the time, then each selected channel's value, shortest round-trip
/// numbers separated by one space. Sequential times reuse one cursor per channel.
pub fn eval_text(clip: &Clip, selected: &[usize], times: &[f64], query: Query) -> String {
    let mut cursors = vec![Cursor::default(); clip.len()];
    let mut out = String::new();
    for &t in times {
        write_f64(&mut out, t);
        for &c in selected {
            out.push(' ');
            write_f64(&mut out, clip.channels()[c].sample(t, query, &mut cursors[c]));
        }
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

/// `{"query", "channels", "rows": [{"time", "values"}]}` on one line, then a newline.
pub fn eval_json(clip: &Clip, selected: &[usize], times: &[f64], query: Query) -> String {
    let mut cursors = vec![Cursor::default(); clip.len()];
    let idx: Vec<String> = selected.iter().map(|c| c.to_string()).collect();
    let mut out = format!(
        "{{\"query\":\"{}\",\"channels\":[{}],\"rows\":[",
        query_name(query),
        idx.join(",")
    );
    for (r, &t) in times.iter().enumerate() {
        out.push_str(if r == 0 { "{\"time\":" } else { ",{\"time\":" });
        json_number(&mut out, t);
        out.push_str(",\"values\":[");
        for (j, &c) in selected.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            json_number(&mut out, clip.channels()[c].sample(t, query, &mut cursors[c]));
        }
        out.push_str("]}");
    }
    out.push_str("]}\n");
    out
}
