//! Writing a clip as a `.usda` layer: one `Scope` prim `/Clip`, every scalar channel a
//! `double` attribute with a Hermite spline, every rotation track a `quatd` attribute
//! with time samples; each attribute's `customData` keeps the channel's own name (USD
//! names are identifiers), the prim's the clip's markers.

use std::fmt::Write as _;

use animcurve::rotation::{RotationChannel, RotationInterpolation};
use animcurve::{Clip, Extrapolation, Query};
use glam::DQuat;

use super::spline::{from_channel, Extrap, Interp, Spline};
use crate::curve_keys::{sample, Interpolation, RotationSource, KEY_LIMIT};
use crate::FormatError;

/// A number as USD writes it: the shortest text that reads back to the same `f64`.
pub(super) fn number(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-5 || x.abs() >= 1e16) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A layer's header: `#usda 1.0` and its metadata (what wrote it, the time range in time
/// codes, the time codes per second, and `more`, lines of metadata of the layer's own),
/// then a blank line.
pub(super) fn layer_header(what: &str, (start, end): (f64, f64), rate: f64, more: &[&str]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "#usda 1.0\n(");
    let _ = writeln!(out, "    doc = \"animcurve {}: {what}\"", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(out, "    endTimeCode = {}", number(end * rate));
    for line in more {
        let _ = writeln!(out, "    {line}");
    }
    let _ = writeln!(out, "    startTimeCode = {}", number(start * rate));
    let _ = writeln!(out, "    timeCodesPerSecond = {}", number(rate));
    let _ = writeln!(out, ")\n");
    out
}

/// A string as a USD string literal.
fn quoted(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A USD identifier for a name (letters, digits and `_`; `prefix` before one that would
/// start with a digit), unique among `taken` (`_2`, `_3`, ... appended).
pub(super) fn identifier(name: &str, prefix: &str, taken: &mut std::collections::HashSet<String>) -> String {
    let mut id: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' })
        .collect();
    if id.is_empty() || id.starts_with(|c: char| c.is_ascii_digit()) {
        id.insert_str(0, prefix);
    }
    let mut unique = id.clone();
    let mut k = 2;
    while !taken.insert(unique.clone()) {
        unique = format!("{id}_{k}");
        k += 1;
    }
    unique
}

fn extrapolation_text(e: Extrap) -> String {
    match e {
        Extrap::Held => "held".into(),
        Extrap::Linear => "linear".into(),
        Extrap::Sloped(s) => format!("sloped({})", number(s)),
        Extrap::LoopRepeat => "loop repeat".into(),
        Extrap::LoopReset => "loop reset".into(),
        Extrap::LoopOscillate => "loop oscillate".into(),
        Extrap::ValueBlock => "none".into(),
    }
}

fn spline_text(out: &mut String, s: &Spline) {
    let _ = writeln!(out, "        {},", if s.bezier { "bezier" } else { "hermite" });
    let _ = writeln!(out, "        pre: {},", extrapolation_text(s.pre));
    let _ = writeln!(out, "        post: {},", extrapolation_text(s.post));
    for k in &s.knots {
        let value = match k.pre_value {
            Some(p) => format!("{} & {}", number(p), number(k.value)),
            None => number(k.value),
        };
        // `(slope)` in a Hermite spline, `(width, slope)` in a Bezier one.
        let tangent = |t: Option<super::spline::Tangent>| match t {
            Some(super::spline::Tangent { width: Some(w), slope }) => format!("{}, {}", number(w), number(slope)),
            Some(t) => number(t.slope),
            None => number(0.0),
        };
        let post = match k.interp {
            Interp::Curve => format!("curve ({})", tangent(k.post)),
            Interp::Linear => "linear".into(),
            Interp::Held => "held".into(),
            Interp::ValueBlock => "none".into(),
        };
        let _ = writeln!(
            out,
            "        {}: {value}; pre ({}); post {post},",
            number(k.time),
            tangent(k.pre)
        );
    }
}

fn declare(out: &mut String, kind: &str, id: &str, name: &str) {
    let _ = writeln!(out, "    custom {kind} {id} (");
    let _ = writeln!(out, "        customData = {{");
    let _ = writeln!(out, "            dictionary animcurve = {{");
    let _ = writeln!(out, "                string name = {}", quoted(name));
    let _ = writeln!(out, "            }}");
    let _ = writeln!(out, "        }}");
    let _ = writeln!(out, "    )");
}

/// The clip prim's metadata holding its markers (none without markers): `customData`'s
/// `animcurve` dictionary, `string[] markerNames` and `double[] markerTimes` in time codes,
/// in time order (pxr reads them as `prim.GetCustomDataByKey("animcurve:markerNames")`).
pub(super) fn markers_metadata(clip: &Clip, rate: f64) -> String {
    if clip.markers().is_empty() {
        return String::new();
    }
    let names: Vec<String> = clip.markers().iter().map(|m| quoted(&m.name)).collect();
    let times: Vec<String> = clip.markers().iter().map(|m| number(m.time * rate)).collect();
    format!(
        " (\n    customData = {{\n        dictionary animcurve = {{\n            string[] markerNames = [{}]\n            double[] markerTimes = [{}]\n        }}\n    }}\n)",
        names.join(", "),
        times.join(", ")
    )
}

/// A rotation track read at any time, for the slerp keys of time samples.
struct Track<'a>(&'a RotationChannel);

impl RotationSource for Track<'_> {
    fn rotation(&self, t: f64, left: bool) -> DQuat {
        self.0.sample(t, if left { Query::ValueLeft } else { Query::Value }).0
    }
}

/// True when a track's keys are its time samples: slerp, held outside, no jumps (a time
/// sample has one value).
fn is_exact(track: &RotationChannel) -> bool {
    track.interpolation() == RotationInterpolation::Linear
        && track.extrapolation() == (Extrapolation::Constant, Extrapolation::Constant)
        && track.times().windows(2).all(|w| w[0] < w[1])
}

/// A track's time samples over `[start, end]`: its keys for a slerp track inside them,
/// else slerp keys halved until within 1e-6 rad (its copies written out).
fn track_samples(track: &RotationChannel, name: &str, start: f64, end: f64) -> Result<Vec<(f64, DQuat)>, FormatError> {
    if is_exact(track) {
        return Ok(track
            .times()
            .iter()
            .copied()
            .zip(track.values().iter().copied())
            .collect());
    }
    let too_many = || {
        FormatError::Unsupported(format!(
            "rotation track '{name}': more than {KEY_LIMIT} keys in the range; give a shorter range"
        ))
    };
    let mut times = track.breakpoints(start, end, KEY_LIMIT).ok_or_else(too_many)?;
    times.extend([start, end]);
    times.retain(|t| (start..=end).contains(t));
    times.sort_by(f64::total_cmp);
    times.dedup();
    let keys = sample(
        &Track(track),
        &times,
        Interpolation::Linear,
        true,
        &format!("rotation track '{name}'"),
    )?;
    Ok(keys.keys.iter().map(|k| (k.t, DQuat::from_array(k.v))).collect())
}

/// The layer's text, and notes on what it holds differently from the clip.
pub fn write(clip: &Clip, rate: f64) -> Result<(String, Vec<String>), FormatError> {
    if !(rate.is_finite() && rate > 0.0) {
        return Err(FormatError::Unsupported(format!(
            "time codes per second must be a number > 0, found {rate}"
        )));
    }
    let (start, end) = clip.range();
    let mut out = layer_header(
        "channels as Hermite splines, rotation tracks as quaternion time samples",
        (start, end),
        rate,
        &[],
    );
    let _ = writeln!(out, "def Scope \"Clip\"{}", markers_metadata(clip, rate));
    let _ = writeln!(out, "{{");
    let mut taken = std::collections::HashSet::new();
    let mut notes = Vec::new();
    for (name, ch) in clip.names().iter().zip(clip.channels()) {
        let (keys, note) = crate::keyframes::as_keyframes(ch)
            .map_err(|e| FormatError::Unsupported(format!("channel '{name}' {e}")))?;
        if let Some(n) = note {
            notes.push(format!("{name}: {n}"));
        }
        let id = identifier(name, "channel_", &mut taken);
        declare(&mut out, "double", &id, name);
        let _ = writeln!(out, "    double {id}.spline = {{");
        spline_text(&mut out, &from_channel(&keys, rate));
        let _ = writeln!(out, "    }}");
    }
    for (name, track) in clip.rotation_names().iter().zip(clip.rotations()) {
        if !is_exact(track) {
            notes.push(format!(
                "{name}: a {} track as slerp time samples within 1e-6 rad (USD interpolates quaternion samples by slerp)",
                track.interpolation().name()
            ));
        }
        let id = identifier(name, "channel_", &mut taken);
        declare(&mut out, "quatd", &id, name);
        let _ = writeln!(out, "    quatd {id}.timeSamples = {{");
        for (t, q) in track_samples(track, name, start, end)? {
            let _ = writeln!(
                out,
                "        {}: ({}, {}, {}, {}),",
                number(t * rate),
                number(q.w),
                number(q.x),
                number(q.y),
                number(q.z)
            );
        }
        let _ = writeln!(out, "    }}");
    }
    let _ = writeln!(out, "}}");
    Ok((out, notes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_to_the_same_bits() {
        for x in [0.1, 1.0 / 3.0, 1e-17, -2.5e20, 123456.789, 0.0, -0.0, 5e-324] {
            assert_eq!(number(x).parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x}");
        }
    }

    #[test]
    fn names_become_unique_identifiers() {
        let mut taken = std::collections::HashSet::new();
        assert_eq!(identifier("Hips.Xposition", "channel_", &mut taken), "Hips_Xposition");
        assert_eq!(identifier("Hips:Xposition", "channel_", &mut taken), "Hips_Xposition_2");
        assert_eq!(identifier("0", "channel_", &mut taken), "channel_0");
        assert_eq!(quoted("a \"b\" \\"), "\"a \\\"b\\\" \\\\\"");
    }
}
