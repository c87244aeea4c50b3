//! Reading a `.usda` layer's splines: the layer's metadata (`timeCodesPerSecond`, start and
//! end time codes), its prims (`def`, `over`, `class`, nested), and every attribute with a
//! `.spline` value, as a channel named by its `customData` (`animcurve.name`, which this
//! project writes) or by its prim path and attribute (`Anim.x`); quaternion attributes'
//! time samples as rotation tracks; `Skeleton` and `SkelAnimation` prims' attributes handed
//! to `skel_read`. Everything else a layer may hold (other attributes, time samples,
//! relationships, variants) is skipped by its brackets.

use animcurve::Clip;

use super::lexer::{Kind, Lexer, Tok};
use super::skel_read::{character, Frame, SkelPrim, SkelPrims};
use super::spline::{to_channel, Extrap, Interp, Knot, Spline, Tangent};
use super::values::{array, time_samples, tuple, unescape, Precision};
use super::UsdaFile;
use crate::text::ParseError;
use crate::FormatError;

/// How deep prims and dictionaries may nest (each level is a call: a hostile file must
/// not overflow the stack).
const MAX_DEPTH: usize = 64;

/// One spline attribute as read.
struct SplineAttribute {
    name: String,
    at: crate::text::Position,
    spline: Spline,
}

/// One quaternion attribute's time samples as read (time codes, `w x y z`).
struct QuatAttribute {
    name: String,
    at: crate::text::Position,
    samples: Vec<(f64, [f64; 4])>,
}

/// What a layer's prims hold that becomes a clip.
#[derive(Default)]
struct Found {
    splines: Vec<SplineAttribute>,
    rotations: Vec<QuatAttribute>,
    /// The first prim's `customData.animcurve` markers: (name, time code) each, and where.
    markers: Option<(crate::text::Position, Vec<(String, f64)>)>,
    /// UsdSkel skeletons and animations.
    skel: SkelPrims,
}

/// Parse a `.usda` text; `file` names it in errors.
pub fn parse(file: &str, text: &str) -> Result<UsdaFile, FormatError> {
    let body = text.strip_prefix('\u{feff}').unwrap_or(text);
    if !body.starts_with("#usda ") {
        return Err(ParseError {
            file: file.to_string(),
            at: crate::text::Position { line: 1, column: 1 },
            expected: "the header '#usda 1.0'".into(),
            found: crate::text::quote_token(body.lines().next().unwrap_or("")),
        }
        .into());
    }
    let mut lex = Lexer::new(file, body);
    let mut rate = 24.0;
    let (mut start, mut end) = (None, None);
    // USD's fallbacks where a layer says nothing: Y up, centimetres.
    let (mut z_up, mut meters_per_unit) = (false, 0.01);
    if lex.peek()?.is_some_and(|t| t.is("(")) {
        let data = metadata(&mut lex)?;
        for (key, value) in data.numbers {
            match key.as_str() {
                "timeCodesPerSecond" => rate = value,
                "startTimeCode" => start = Some(value),
                "endTimeCode" => end = Some(value),
                "metersPerUnit" => meters_per_unit = value,
                _ => {}
            }
        }
        z_up = data.strings.iter().any(|(key, value)| key == "upAxis" && value == "Z");
    }
    if !(rate.is_finite() && rate > 0.0) {
        return Err(FormatError::Unsupported(format!(
            "{file}: timeCodesPerSecond must be a number > 0, found {rate}"
        )));
    }
    if !(meters_per_unit.is_finite() && meters_per_unit > 0.0) {
        return Err(FormatError::Unsupported(format!(
            "{file}: metersPerUnit must be a number > 0, found {meters_per_unit}"
        )));
    }
    let mut found = Found::default();
    while let Some(t) = lex.peek()? {
        if !is_specifier(&t) {
            return Err(lex.error_at(Some(t), "a prim ('def', 'over' or 'class')").into());
        }
        prim(&mut lex, "", &mut found)?;
    }
    let splines = found.splines;
    let mut channels = Vec::with_capacity(splines.len());
    for s in &splines {
        let channel = to_channel(&s.spline, rate)
            .map_err(|why| FormatError::Unsupported(format!("{file}:{}: spline '{}': {why}", s.at, s.name)))?;
        channels.push((s.name.clone(), channel));
    }
    let frame = Frame {
        z_up,
        meters_per_unit,
        rate,
    };
    // Rotation tracks: the skeleton's, then each quaternion attribute's (with its place
    // for refusals).
    let mut tracks = Vec::with_capacity(found.rotations.len());
    let skeleton = match character(file, found.skel, frame)? {
        Some(c) => {
            channels.extend(c.channels);
            tracks.extend(c.rotations.into_iter().map(|(name, t)| (name, t, String::new())));
            Some(c.nodes)
        }
        None => None,
    };
    for r in &found.rotations {
        let times = r.samples.iter().map(|(t, _)| t / rate).collect();
        let values = r
            .samples
            .iter()
            .map(|(_, q)| glam::DQuat::from_xyzw(q[1], q[2], q[3], q[0]))
            .collect();
        let at = format!(":{}: '{}'", r.at, r.name);
        let track = animcurve::rotation::RotationChannel::new(times, values)
            .map_err(|e| FormatError::Unsupported(format!("{file}{at}: {e}")))?;
        tracks.push((r.name.clone(), track, at));
    }
    // The layer's own times, or else the keys', the samples' and the markers' (in time
    // codes).
    let marker_times = found
        .markers
        .iter()
        .flat_map(|(_, m)| m.iter().map(|(_, t)| (t / rate, t / rate)));
    let range = match (start, end) {
        (Some(a), Some(b)) if a <= b => (a / rate, b / rate),
        _ => channels
            .iter()
            .filter_map(|(_, c)| c.key_range())
            .chain(tracks.iter().filter_map(|(_, t, _)| t.key_range()))
            .chain(marker_times)
            .fold(None, |r: Option<(f64, f64)>, (a, b)| {
                Some(r.map_or((a, b), |(x, y)| (x.min(a), y.max(b))))
            })
            .unwrap_or((0.0, 0.0)),
    };
    let mut clip = Clip::with_range(range).map_err(|e| FormatError::Unsupported(format!("{file}: {e}")))?;
    for (k, (name, channel)) in channels.into_iter().enumerate() {
        // (A spline's place; the skeleton's channels come after the splines.)
        let at = splines.get(k).map_or_else(String::new, |s| format!(":{}", s.at));
        clip.push(name, channel)
            .map_err(|e| FormatError::Unsupported(format!("{file}{at}: {e}")))?;
    }
    for (name, track, at) in tracks {
        clip.push_rotation(name, track)
            .map_err(|e| FormatError::Unsupported(format!("{file}{at}: {e}")))?;
    }
    if let Some((at, markers)) = found.markers {
        let in_seconds = markers.into_iter().map(|(name, code)| (name, code / rate)).collect();
        clip.add_markers(in_seconds)
            .map_err(|e| FormatError::Unsupported(format!("{file}:{at}: {e}")))?;
    }
    Ok(UsdaFile {
        clip,
        time_codes_per_second: rate,
        skeleton,
    })
}

fn is_specifier(t: &Tok<'_>) -> bool {
    t.kind == Kind::Word && matches!(t.text, "def" | "over" | "class")
}

/// What a metadata block says that we read: numbers by key, and its `customData`'s
/// `animcurve` entries.
#[derive(Default)]
struct Metadata {
    numbers: Vec<(String, f64)>,
    /// Strings by key (`upAxis = "Z"`), as written.
    strings: Vec<(String, String)>,
    animcurve: Animcurve,
}

/// A `customData`'s `animcurve` dictionary as this project writes it: an attribute's
/// channel name; a clip prim's markers (`string[] markerNames`, `double[] markerTimes` in
/// time codes, one each).
#[derive(Default)]
struct Animcurve {
    name: Option<String>,
    marker_names: Option<Vec<String>>,
    /// The times and where their array starts.
    marker_times: Option<(crate::text::Position, Vec<f64>)>,
}

/// A `( ... )` metadata block.
fn metadata(lex: &mut Lexer<'_>) -> Result<Metadata, ParseError> {
    lex.expect("(")?;
    let mut out = Metadata::default();
    loop {
        let t = lex.expect_any("metadata or ')'")?;
        match t.kind {
            Kind::Punct if t.is(")") => return Ok(out),
            Kind::Punct if t.is(",") || t.is(";") => {}
            Kind::Str => {}
            Kind::Word if matches!(t.text, "prepend" | "append" | "add" | "delete" | "reorder") => {}
            Kind::Word => {
                if !lex.peek()?.is_some_and(|n| n.is("=")) {
                    continue;
                }
                lex.expect("=")?;
                if t.text == "customData" {
                    dictionary(lex, "", &mut out.animcurve)?;
                } else if let Some(v) = lex.peek()?.filter(|v| v.kind == Kind::Word) {
                    lex.next()?;
                    if let Some(x) = crate::text::parse_finite(v.text) {
                        out.numbers.push((t.text.to_string(), x));
                    }
                } else if let Some(v) = lex.peek()?.filter(|v| v.kind == Kind::Str) {
                    lex.next()?;
                    out.strings.push((t.text.to_string(), v.text.to_string()));
                } else {
                    lex.skip_value()?;
                }
            }
            Kind::Punct => return Err(lex.error_at(Some(t), "metadata or ')'")),
        }
    }
}

/// A `{ type key = value ... }` dictionary; the `animcurve` entries go into `found`.
fn dictionary(lex: &mut Lexer<'_>, path: &str, found: &mut Animcurve) -> Result<(), ParseError> {
    let open = lex.expect("{")?;
    if path.matches('.').count() >= MAX_DEPTH {
        return Err(lex.error_at(Some(open), format!("dictionaries nested at most {MAX_DEPTH} deep")));
    }
    loop {
        let t = lex.expect_any("a dictionary entry or '}'")?;
        if t.is("}") {
            return Ok(());
        }
        if t.is(",") || t.is(";") {
            continue;
        }
        if t.kind != Kind::Word {
            return Err(lex.error_at(Some(t), "a dictionary entry (type, key, '=', value)"));
        }
        let is_array = lex.peek()?.is_some_and(|n| n.is("["));
        if is_array {
            lex.expect("[")?;
            lex.expect("]")?;
        }
        let key = lex.expect_any("a key")?;
        lex.expect("=")?;
        let here = if path.is_empty() {
            key.text.to_string()
        } else {
            format!("{path}.{}", key.text)
        };
        match (t.text, is_array, here.as_str()) {
            ("dictionary", _, _) => dictionary(lex, &here, found)?,
            ("string", false, "animcurve.name") => {
                let v = lex.expect_any("a string")?;
                found.name = Some(unescape(v.text));
            }
            ("string", true, "animcurve.markerNames") => {
                found.marker_names = Some(array(lex, "a marker's name (a string)", |t| {
                    (t.kind == Kind::Str).then(|| unescape(t.text))
                })?);
            }
            ("double", true, "animcurve.markerTimes") => {
                let at = lex.peek()?.map_or(key.at, |t| t.at);
                let times = array(lex, "a marker's time code (a finite number)", |t| {
                    crate::text::parse_finite(t.text).filter(|_| t.kind == Kind::Word)
                })?;
                found.marker_times = Some((at, times));
            }
            _ => lex.skip_value()?,
        }
    }
}

/// One prim and everything in it, under `parent` (a path without the leading `/`).
fn prim(lex: &mut Lexer<'_>, parent: &str, found: &mut Found) -> Result<(), ParseError> {
    let specifier = lex.next()?;
    if parent.matches('/').count() >= MAX_DEPTH {
        return Err(lex.error_at(specifier, format!("prims nested at most {MAX_DEPTH} deep")));
    }
    let mut skel = None;
    if let Some(t) = lex.peek()?.filter(|t| t.kind == Kind::Word) {
        lex.next()?; // the type
        skel = SkelPrim::of_type(t.text);
    }
    let name = lex.expect_any("the prim's name (a string)")?;
    if name.kind != Kind::Str {
        return Err(lex.error_at(Some(name), "the prim's name (a string)"));
    }
    let path = if parent.is_empty() {
        name.text.to_string()
    } else {
        format!("{parent}/{}", name.text)
    };
    if lex.peek()?.is_some_and(|t| t.is("(")) {
        let data = metadata(lex)?.animcurve;
        if let (Some(names), Some((at, times)), None) = (data.marker_names, data.marker_times, &found.markers) {
            if names.len() != times.len() {
                return Err(ParseError {
                    file: lex.file().to_string(),
                    at,
                    expected: format!("as many markerTimes as markerNames ({})", names.len()),
                    found: format!("{} times", times.len()),
                });
            }
            found.markers = Some((at, names.into_iter().zip(times).collect()));
        }
    }
    lex.expect("{")?;
    if let Some(kind) = skel {
        found.skel.begin(kind, &path, name.at);
    }
    // Attribute declarations carry the names (customData), spline values come after.
    let mut names: Vec<(String, String)> = Vec::new();
    loop {
        let t = lex.expect_any("a prim, an attribute or '}'")?;
        if t.is("}") {
            return Ok(());
        }
        if is_specifier(&t) {
            lex.peeked_back(t);
            prim(lex, &path, found)?;
            continue;
        }
        if t.kind != Kind::Word {
            return Err(lex.error_at(Some(t), "a prim, an attribute or '}'"));
        }
        match t.text {
            "variantSet" | "variantSets" => {
                let _name = lex.expect_any("the variant set's name")?;
                if lex.peek()?.is_some_and(|n| n.is("=")) {
                    lex.expect("=")?;
                    lex.skip_value()?;
                }
                continue;
            }
            "reorder" => {
                lex.expect_any("a name")?;
                lex.expect("=")?;
                lex.skip_value()?;
                continue;
            }
            _ => {}
        }
        // Qualifiers, then the type (maybe an array), then the name.
        let mut word = t;
        while matches!(
            word.text,
            "custom" | "uniform" | "varying" | "config" | "prepend" | "append" | "add" | "delete"
        ) {
            word = lex.expect_any("an attribute's type")?;
        }
        let is_rel = word.text == "rel";
        let is_array = !is_rel && lex.peek()?.is_some_and(|n| n.is("["));
        if is_array {
            lex.expect("[")?;
            lex.expect("]")?;
        }
        let attr = lex.expect_any("an attribute's name")?;
        if attr.kind != Kind::Word {
            return Err(lex.error_at(Some(attr), "an attribute's name"));
        }
        if lex.peek()?.is_some_and(|n| n.is("=")) {
            lex.expect("=")?;
            let name_of = |base: &str| {
                names
                    .iter()
                    .find(|(a, _)| a == base)
                    .map_or_else(|| format!("{path}.{base}"), |(_, n)| n.clone())
            };
            // One quaternion per sample (an array of them, a UsdSkel animation's, is skipped).
            let quaternion = !is_array && matches!(word.text, "quatd" | "quatf" | "quath");
            let read_by_skel = match skel {
                Some(kind) => found.skel.attribute(lex, kind, word.text, attr)?,
                None => false,
            };
            match (
                attr.text.strip_suffix(".spline"),
                attr.text.strip_suffix(".timeSamples"),
            ) {
                _ if read_by_skel => {}
                (Some(base), _) if !is_rel => {
                    let spline = spline(lex)?;
                    found.splines.push(SplineAttribute {
                        name: name_of(base),
                        at: attr.at,
                        spline,
                    });
                }
                (_, Some(base)) if quaternion => {
                    let samples = quaternion_samples(lex, Precision::of(word.text))?;
                    found.rotations.push(QuatAttribute {
                        name: name_of(base),
                        at: attr.at,
                        samples,
                    });
                }
                _ => lex.skip_value()?,
            }
        }
        if lex.peek()?.is_some_and(|n| n.is("(")) {
            if let Some(n) = metadata(lex)?.animcurve.name {
                names.push((attr.text.to_string(), n));
            }
        }
    }
}

/// `{ time: (w, x, y, z), ... }`, each component as `precision` holds it.
fn quaternion_samples(lex: &mut Lexer<'_>, precision: Precision) -> Result<Vec<(f64, [f64; 4])>, ParseError> {
    time_samples(lex, |lex| {
        Ok(tuple::<4>(lex, "a quaternion component (w, x, y, z)")?.map(|c| precision.round(c)))
    })
}

/// A spline value `{ hermite, pre: held, post: loop repeat, 0: 1; pre (0.5); post curve (0.5), ... }`.
fn spline(lex: &mut Lexer<'_>) -> Result<Spline, ParseError> {
    lex.expect("{")?;
    let mut s = Spline {
        bezier: true,
        pre: Extrap::Held,
        post: Extrap::Held,
        knots: Vec::new(),
    };
    loop {
        let t = lex.expect_any("a knot, a curve type, 'pre:', 'post:' or '}'")?;
        if t.is("}") {
            return Ok(s);
        }
        if t.is(",") {
            continue;
        }
        match t.text {
            "hermite" => s.bezier = false,
            "bezier" => s.bezier = true,
            "pre" | "post" => {
                lex.expect(":")?;
                let mode = extrapolation(lex)?;
                if t.text == "pre" {
                    s.pre = mode;
                } else {
                    s.post = mode;
                }
            }
            "loop" => {
                return Err(lex.error_at(
                    Some(t),
                    "knots or extrapolation (inner loops, 'loop:', are deprecated in OpenUSD and not read)",
                ))
            }
            _ if t.kind == Kind::Word => {
                let time = crate::text::parse_finite(t.text)
                    .ok_or_else(|| lex.error_at(Some(t), "a knot time, a curve type, 'pre:', 'post:' or '}'"))?;
                s.knots.push(knot(lex, time)?);
            }
            _ => return Err(lex.error_at(Some(t), "a knot, a curve type, 'pre:', 'post:' or '}'")),
        }
    }
}

fn extrapolation(lex: &mut Lexer<'_>) -> Result<Extrap, ParseError> {
    let t = lex.expect_any("an extrapolation")?;
    Ok(match t.text {
        "held" => Extrap::Held,
        "linear" => Extrap::Linear,
        "none" => Extrap::ValueBlock,
        "sloped" => {
            lex.expect("(")?;
            let v = lex.expect_number("a slope")?;
            lex.expect(")")?;
            Extrap::Sloped(v)
        }
        "loop" => {
            let how = lex.expect_any("'repeat', 'reset' or 'oscillate'")?;
            match how.text {
                "repeat" => Extrap::LoopRepeat,
                "reset" => Extrap::LoopReset,
                "oscillate" => Extrap::LoopOscillate,
                _ => return Err(lex.error_at(Some(how), "'repeat', 'reset' or 'oscillate'")),
            }
        }
        _ => return Err(lex.error_at(
            Some(t),
            "an extrapolation ('held', 'linear', 'sloped(s)', 'loop repeat', 'loop reset', 'loop oscillate', 'none')",
        )),
    })
}

/// `(slope)` or `(width, slope)`.
fn tangent(lex: &mut Lexer<'_>) -> Result<Tangent, ParseError> {
    lex.expect("(")?;
    let first = lex.expect_number("a tangent slope (or width)")?;
    let t = if lex.peek()?.is_some_and(|t| t.is(",")) {
        lex.expect(",")?;
        let slope = lex.expect_number("a tangent slope")?;
        Tangent {
            width: Some(first),
            slope,
        }
    } else {
        Tangent {
            width: None,
            slope: first,
        }
    };
    lex.expect(")")?;
    Ok(t)
}

/// `time: value [& value]; pre (..); post interp (..)` after its time.
fn knot(lex: &mut Lexer<'_>, time: f64) -> Result<Knot, ParseError> {
    lex.expect(":")?;
    let first = lex.expect_number("a knot value")?;
    let (pre_value, value) = if lex.peek()?.is_some_and(|t| t.is("&")) {
        lex.expect("&")?;
        (Some(first), lex.expect_number("the knot's value after '&'")?)
    } else {
        (None, first)
    };
    let mut k = Knot {
        time,
        value,
        pre_value,
        pre: None,
        interp: Interp::Held,
        post: None,
    };
    while lex.peek()?.is_some_and(|t| t.is(";")) {
        lex.expect(";")?;
        let part = lex.expect_any("'pre', 'post' or knot data")?;
        match part.text {
            "pre" => k.pre = Some(tangent(lex)?),
            "post" => {
                let how = lex.expect_any("'held', 'linear', 'curve' or 'none'")?;
                k.interp = match how.text {
                    "held" => Interp::Held,
                    "linear" => Interp::Linear,
                    "curve" => Interp::Curve,
                    "none" => Interp::ValueBlock,
                    _ => return Err(lex.error_at(Some(how), "'held', 'linear', 'curve' or 'none'")),
                };
                if lex.peek()?.is_some_and(|t| t.is("(")) {
                    k.post = Some(tangent(lex)?);
                }
            }
            "{" => {
                lex.peeked_back(part);
                lex.skip_value()?;
            }
            _ => return Err(lex.error_at(Some(part), "'pre', 'post' or knot data")),
        }
    }
    Ok(k)
}
