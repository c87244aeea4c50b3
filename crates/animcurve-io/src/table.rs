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
    let mut out = String::from("time");
    for n in clip.names() {
        out.push(',');
        csv_field(&mut out, n);
    }
    out.push('\n');
    let (start, _) = clip.range();
    let mut cursors = vec![Cursor::default(); clip.len()];
    for f in 0..frames {
        let t = start + f as f64 / rate;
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
