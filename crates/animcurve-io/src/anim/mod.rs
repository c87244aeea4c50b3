//! The CSE169 course's `.anim` keyframe format.
//!
//! ```text
//! animation {
//!   range 0.0 2.0
//!   numchannels 1
//!   channel 0 {                      # or `channel {`, `channel 14{`
//!     extrapolate constant cycle     # constant linear cycle cycle_offset bounce
//!     keys 2 {
//!       0.0 0.1 smooth smooth        # time value tangent_in tangent_out
//!       1.1 0.4 13.7 -0.22           # a number is a fixed slope
//!     }
//!   }
//! }
//! ```
//! Tangent words are the course's `flat`, `linear`, `smooth`, and this project's
//! `clamped`, `mean` and (outgoing only) `step`. A channel index, when written, must
//! be the channel's position. Saving writes shortest round-trip numbers, so saving
//! then loading gives bit-identical keys.
//!
//! # Version 2: names and rotation tracks
//! A file that starts `version 2` may also name its channels and hold rotation tracks
//! (see [`rotations`] for their grammar); a course file (no `version`) reads exactly as
//! before, and a file is written as version 2 only when it holds what a course file
//! cannot (tracks, markers, weighted handles, loop tangents, anti-regression) or names
//! its channels; [`from_clip`] gives names only to a file that is version 2 anyway, so
//! every clip of plain scalar keyframes still saves as a course file.
//!
//! ```text
//! animation {
//!   version 2
//!   range 0 1
//!   numchannels 1
//!   channel 0 {
//!     name hip.Yposition             # a name: one token, unique in the file
//!     extrapolate constant constant
//!     keys 1 { 0 90 flat flat }
//!   }
//!   numrotations 1
//!   rotation hip.rotation {
//!     interpolation linear           # step linear nlerp cubicspline spline
//!     extrapolate constant cycle
//!     keys 2 {
//!       0 1 0 0 0                     # time w x y z
//!       1 0.7071067811865476 0 0 0.7071067811865476
//!     }
//!   }
//! }
//! ```
//!
//! ```
//! let text = "animation { range 0 1 numchannels 1 channel { extrapolate constant linear \
//!             keys 2 { 0 0 flat flat 1 1 linear 2.5 } } }";
//! let anim = animcurve_io::anim::parse("inline.anim", text).unwrap();
//! assert_eq!(anim.channels[0].keys()[1].tangent_out, 2.5);
//! assert_eq!(animcurve_io::anim::parse("inline.anim", &animcurve_io::anim::to_string(&anim)).unwrap(), anim);
//! let err = animcurve_io::anim::parse("bad.anim", "animation { range 0 1 numchannels x").unwrap_err();
//! assert_eq!(err.to_string(), "bad.anim:1:35: expected the number of channels, found 'x'");
//! ```

use std::path::Path;

use animcurve::channel::AntiRegression;
use animcurve::{format_f64, Channel, Extrapolation, Key, TangentRule};

use crate::text::{ParseError, Token, Tokens};
use crate::{read_text, write_atomic, FormatError};

pub mod rotations;
mod write;
pub use write::to_string;

pub use rotations::NamedRotation;

/// The newest version this reader knows (`version 2`: names and rotation tracks).
pub const VERSION: u32 = 2;

/// The contents of an `.anim` file: its declared range and its channels, in order.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct AnimFile {
    /// The `range a b` line (the clip's intended play range), if the file had one.
    pub range: Option<(f64, f64)>,
    /// The channels in file order.
    pub channels: Vec<Channel>,
    /// The channels' names (version 2), one per channel or none at all; a channel without
    /// a name is known by its index.
    pub names: Vec<String>,
    /// The rotation tracks (version 2), in file order.
    pub rotations: Vec<NamedRotation>,
    /// Named times (version 2, `marker NAME TIME`), in file order.
    pub markers: Vec<(String, f64)>,
}

impl AnimFile {
    /// Channels and a range, as a course file has them.
    pub fn course(range: Option<(f64, f64)>, channels: Vec<Channel>) -> AnimFile {
        AnimFile {
            range,
            channels,
            ..AnimFile::default()
        }
    }

    /// The name channel `i` has in a clip: its own, or its index.
    pub fn channel_name(&self, i: usize) -> String {
        self.names
            .get(i)
            .filter(|n| !n.is_empty())
            .cloned()
            .unwrap_or_else(|| i.to_string())
    }

    /// The declared range, or else the smallest holding every channel's and track's keys
    /// (`(0, 0)` when there are none).
    pub fn play_range(&self) -> (f64, f64) {
        self.range.unwrap_or_else(|| {
            let tracks = self.rotations.iter().filter_map(|r| r.channel.key_range());
            self.channels
                .iter()
                .filter_map(Channel::key_range)
                .chain(tracks)
                .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
                .unwrap_or((0.0, 0.0))
        })
    }

    /// Whether saving it needs version 2.
    fn needs_version_2(&self) -> bool {
        self.names.iter().any(|n| !n.is_empty()) || self.needs_version_2_besides_names()
    }

    /// Whether anything but the channels' names needs version 2.
    fn needs_version_2_besides_names(&self) -> bool {
        holds_version_2_content(!self.rotations.is_empty(), !self.markers.is_empty(), &self.channels)
    }
}

/// Whether a file with these parts (rotation tracks, markers, keyframe channels) needs
/// version 2 for anything but its channels' names.
fn holds_version_2_content<'a>(
    rotations: bool,
    markers: bool,
    channels: impl IntoIterator<Item = &'a Channel>,
) -> bool {
    rotations
        || markers
        || channels.into_iter().any(|c| {
            c.loop_tangents()
                || c.anti_regression() != AntiRegression::default()
                || c.keys().iter().any(Key::is_weighted)
        })
}

/// [`holds_version_2_content`] of the file `clip` saves as.
fn clip_holds_version_2_content(clip: &animcurve::Clip) -> bool {
    holds_version_2_content(
        clip.rotation_count() > 0,
        !clip.markers().is_empty(),
        clip.channels().iter().filter_map(animcurve::AnyChannel::as_keyframe),
    )
}

/// A clip channel an `.anim` file cannot hold.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("channel '{channel}' is {kind}, and an .anim file holds keyframe channels")]
pub struct NotKeyframes {
    /// Its name.
    pub channel: String,
    /// Its kind ("raw", "expression", "compressed").
    pub kind: &'static str,
}

/// The `.anim` contents of a clip of keyframe channels and rotation tracks, with `range`
/// (the clip's own when `None`). A clip of plain scalar keyframes becomes a course file, as
/// it always did (channels by index, so the course's own readers read it); one that is
/// version 2 anyway (rotation tracks, markers, weighted handles, loop tangents, an
/// anti-regression mode) keeps its channel names too.
pub fn from_clip(clip: &animcurve::Clip, range: Option<(f64, f64)>) -> Result<AnimFile, NotKeyframes> {
    let channels = clip
        .names()
        .iter()
        .zip(clip.channels())
        .map(|(n, c)| {
            c.as_keyframe().cloned().ok_or_else(|| NotKeyframes {
                channel: n.clone(),
                kind: c.kind(),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    // Names alone do not make a file version 2, which the course's readers cannot read.
    let keeps_names = own_name(clip).is_some() && clip_holds_version_2_content(clip);
    Ok(AnimFile {
        range: Some(range.unwrap_or(clip.range())),
        channels,
        names: if keeps_names { clip.names().to_vec() } else { Vec::new() },
        rotations: clip
            .rotation_names()
            .iter()
            .zip(clip.rotations())
            .map(|(name, channel)| NamedRotation {
                name: name.clone(),
                channel: channel.clone(),
            })
            .collect(),
        markers: clip.markers().iter().map(|m| (m.name.clone(), m.time)).collect(),
    })
}

/// The clip's first channel name that is not its index (what a course file reads as names).
fn own_name(clip: &animcurve::Clip) -> Option<&String> {
    clip.names()
        .iter()
        .enumerate()
        .find(|(i, n)| **n != i.to_string())
        .map(|(_, n)| n)
}

/// What saving `clip` as `.anim` leaves out, as a note for the person saving it: a clip
/// of plain scalar keyframes becomes a course file, its channels by index, and its own
/// names (a BVH's `Hips.Xposition`) are not written. `None` when nothing is left out.
pub fn names_left_out(clip: &animcurve::Clip) -> Option<String> {
    let first = own_name(clip)?;
    (!clip_holds_version_2_content(clip)).then(|| {
        format!(
            "a course .anim has its channels by index: '{first}' and the other names are not written (.acz, .usda and glTF keep them)"
        )
    })
}

/// Read an `.anim` file.
pub fn load(path: impl AsRef<Path>) -> Result<AnimFile, FormatError> {
    let path = path.as_ref();
    let text = read_text(path)?;
    Ok(parse(&path.display().to_string(), &text)?)
}

/// Write an `.anim` file atomically: a failed save leaves the old file intact.
pub fn save(path: impl AsRef<Path>, anim: &AnimFile) -> Result<(), FormatError> {
    if let Some((a, b)) = anim.range.filter(|(a, b)| b < a) {
        return Err(FormatError::Unsupported(format!(
            "{}: the range {} .. {} ends before it starts; nothing was written",
            path.as_ref().display(),
            format_f64(a),
            format_f64(b)
        )));
    }
    let markers = anim.markers.iter().map(|(n, _)| n);
    for name in anim
        .names
        .iter()
        .chain(anim.rotations.iter().map(|r| &r.name))
        .chain(markers)
    {
        if !name.is_empty() && !rotations::is_name_token(name) {
            return Err(FormatError::Unsupported(format!(
                "{}: the name '{name}' cannot be written in an .anim file (a name is one token: no white space or braces); nothing was written",
                path.as_ref().display()
            )));
        }
    }
    write_atomic(path.as_ref(), to_string(anim).as_bytes())
}

/// Save a clip of keyframe channels as `.anim` ([`from_clip`]'s rule: the course's format,
/// or version 2 when it also has rotation tracks, markers or weighted handles): what
/// `fit` and `convert` write, so every front end writes the same bytes.
pub fn save_clip(path: impl AsRef<Path>, clip: &animcurve::Clip) -> Result<(), FormatError> {
    let path = path.as_ref();
    let file = from_clip(clip, None).map_err(|e| FormatError::Unsupported(format!("{}: {e}", path.display())))?;
    save(path, &file)
}

/// What a tangent position in the file may hold: a rule word (`fixed` is written as its
/// slope, so it is not a word here) or a number.
fn rule_words(incoming: bool) -> String {
    let rules = TangentRule::ALL
        .into_iter()
        .filter(|r| *r != TangentRule::Fixed && !(incoming && *r == TangentRule::Step));
    if incoming {
        format!(
            "an incoming tangent rule ({}, or a number; 'step' is outgoing only)",
            TangentRule::words(rules)
        )
    } else {
        format!("a tangent rule ({}, or a number)", TangentRule::words(rules))
    }
}

/// Parse `.anim` text; `file` names it in errors.
pub fn parse(file: &str, text: &str) -> Result<AnimFile, ParseError> {
    let mut tokens = Tokens::new(file, text);
    tokens.expect_word("animation")?;
    tokens.expect_word("{")?;
    let mut range = None;
    let mut declared: Option<usize> = None;
    let mut channels = Vec::new();
    let mut names: Vec<(String, Option<Token<'_>>)> = Vec::new();
    let mut version = 1;
    let mut rotation_tracks: Vec<NamedRotation> = Vec::new();
    let mut declared_rotations: Option<usize> = None;
    let mut markers: Vec<(String, f64, Option<Token<'_>>)> = Vec::new();
    if tokens.peek().map(|t| t.text) == Some("version") {
        tokens.next_token();
        let at = tokens.peek();
        version = tokens.expect_count("a format version")?;
        if !(1..=VERSION as usize).contains(&version) {
            return Err(tokens.error_at(
                at,
                format!("version 1 or {VERSION} (a newer animcurve may read version {version})"),
            ));
        }
    }
    loop {
        let t = tokens.next_token();
        match t.map(|t| t.text) {
            Some(word @ ("numrotations" | "rotation")) if version < 2 => {
                return Err(tokens.error_at(
                    t,
                    format!("'range', 'numchannels', 'channel' or '}}' ('{word}' needs 'version 2' first in the file)"),
                ));
            }
            Some("numrotations") => declared_rotations = Some(tokens.expect_count("the number of rotation tracks")?),
            // `marker NAME TIME`: a named time (an event), within the play range.
            Some("marker") if version >= 2 => {
                let name = rotations::parse_name(&mut tokens)?;
                let at = tokens.peek();
                markers.push((name.text.to_string(), tokens.expect_number("the marker's time")?, at));
            }
            Some("rotation") => {
                if declared_rotations.is_some_and(|n| rotation_tracks.len() == n) {
                    return Err(tokens.error_at(
                        t,
                        format!(
                            "'}}' after {n} rotation tracks (numrotations {n})",
                            n = rotation_tracks.len()
                        ),
                    ));
                }
                rotation_tracks.push(rotations::parse_rotation(&mut tokens)?);
            }
            Some("range") => {
                let a = tokens.expect_number("the range start")?;
                let end = tokens.peek();
                let b = tokens.expect_number("the range end")?;
                if b < a {
                    return Err(tokens.error_at(end, format!("a range end at or after the start {}", format_f64(a))));
                }
                range = Some((a, b));
            }
            Some("numchannels") => declared = Some(tokens.expect_count("the number of channels")?),
            Some("channel") => {
                if declared.is_some_and(|n| channels.len() == n) {
                    return Err(tokens.error_at(
                        t,
                        format!(
                            "'}}' after {} (numchannels {})",
                            animcurve::format::counted(channels.len(), "channel"),
                            channels.len()
                        ),
                    ));
                }
                let (channel, name) = parse_channel(&mut tokens, channels.len(), version)?;
                channels.push(channel);
                names.push(name.map_or((String::new(), None), |t| (t.text.to_string(), Some(t))));
            }
            Some("}") => {
                if let Some(n) = declared.filter(|&n| n != channels.len()) {
                    return Err(tokens.error_at(t, format!("channel {} of {n} (numchannels {n})", channels.len())));
                }
                if let Some(n) = declared_rotations.filter(|&n| n != rotation_tracks.len()) {
                    return Err(tokens.error_at(
                        t,
                        format!("rotation track {} of {n} (numrotations {n})", rotation_tracks.len()),
                    ));
                }
                break;
            }
            _ if version >= 2 => {
                return Err(tokens.error_at(
                    t,
                    "'range', 'numchannels', 'channel', 'numrotations', 'rotation', 'marker' or '}'",
                ))
            }
            _ => return Err(tokens.error_at(t, "'range', 'numchannels', 'channel' or '}'")),
        }
    }
    tokens.expect_end()?;
    let mut anim = AnimFile {
        range,
        channels,
        names: Vec::new(),
        rotations: Vec::new(),
        markers: Vec::new(),
    };
    if names.iter().any(|(n, _)| !n.is_empty()) {
        anim.names = names.iter().map(|(n, _)| n.clone()).collect();
    }
    // Every name a clip will see, the index ones included, is unique.
    let mut seen = std::collections::HashMap::new();
    for (i, (_, at)) in names.iter().enumerate() {
        if let Some(first) = seen.insert(anim.channel_name(i), i) {
            return Err(tokens.error_at(
                *at,
                format!("a name no other channel has (channel {first} is called this)"),
            ));
        }
    }
    for r in &rotation_tracks {
        if seen.insert(r.name.clone(), usize::MAX).is_some() {
            return Err(tokens.error_at(
                None,
                format!("a rotation track name no channel or track has ('{}' is taken)", r.name),
            ));
        }
    }
    anim.rotations = rotation_tracks;
    let (start, end) = anim.play_range();
    for (name, time, at) in markers {
        if !(start..=end).contains(&time) {
            let range = format!("[{}, {}]", format_f64(start), format_f64(end));
            return Err(tokens.error_at(at, format!("a marker time within the play range {range}")));
        }
        anim.markers.push((name, time));
    }
    Ok(anim)
}

fn parse_channel<'a>(
    tokens: &mut Tokens<'a>,
    position: usize,
    version: usize,
) -> Result<(Channel, Option<Token<'a>>), ParseError> {
    let next = tokens.expect_any("'{' or a channel index")?;
    if next.text != "{" {
        if next.text.parse::<usize>().ok() != Some(position) {
            return Err(tokens.error_at(Some(next), format!("'{{' or channel index {position}")));
        }
        tokens.expect_word("{")?;
    }
    let mut extrapolation = (Extrapolation::Constant, Extrapolation::Constant);
    let mut keys = None;
    let mut name = None;
    let mut loop_tangents = false;
    let mut anti_regression = AntiRegression::default();
    loop {
        let t = tokens.next_token();
        match t.map(|t| t.text) {
            Some("extrapolate") => {
                extrapolation = (parse_extrapolation(tokens)?, parse_extrapolation(tokens)?);
            }
            Some("keys") => keys = Some(parse_keys(tokens)?),
            Some("name") if version >= 2 => name = Some(rotations::parse_name(tokens)?),
            // `tangents loop`: the end keys' rules look across a cycling seam.
            Some("tangents") if version >= 2 => {
                tokens.expect_word("loop")?;
                loop_tangents = true;
            }
            // `anti_regression contain|keep_ratio|keep_start|none` (default keep_ratio).
            Some("anti_regression") if version >= 2 => {
                let expected = "an anti-regression mode (none, contain, keep_ratio or keep_start)";
                let t = tokens.expect_any(expected)?;
                anti_regression =
                    AntiRegression::from_name(t.text).ok_or_else(|| tokens.error_at(Some(t), expected))?;
            }
            Some("}") => break,
            _ if version >= 2 => {
                return Err(tokens.error_at(t, "'name', 'extrapolate', 'tangents', 'anti_regression', 'keys' or '}'"))
            }
            _ => return Err(tokens.error_at(t, "'extrapolate', 'keys' or '}'")),
        }
    }
    let keys: Vec<(Key, Token<'_>)> = keys.unwrap_or_default();
    Channel::from_keys_with(keys.iter().map(|(k, _)| *k), anti_regression)
        .map(|c| {
            (
                c.with_extrapolation(extrapolation.0, extrapolation.1)
                    .with_loop_tangents(loop_tangents),
                name,
            )
        })
        .map_err(|e| {
            // The only refusal left after parsing is a third key at one time: point at it.
            let time = match e {
                animcurve::ChannelError::ThreeKeysAtTime { time } => Some(time),
                _ => None,
            };
            let third = keys
                .iter()
                .filter(|(k, _)| Some(k.time) == time)
                .nth(2)
                .map(|(_, t)| *t);
            tokens.error_at(
                third.or(keys.first().map(|(_, t)| *t)),
                format!("at most two keys at one time ({e})"),
            )
        })
}

pub(crate) fn parse_extrapolation(tokens: &mut Tokens<'_>) -> Result<Extrapolation, ParseError> {
    let expected = "an extrapolation mode (constant, linear, cycle, cycle_offset or bounce)";
    let t = tokens.expect_any(expected)?;
    t.text.parse().map_err(|_| tokens.error_at(Some(t), expected))
}

/// A `keys N { ... }` block after the word `keys`: `N`, the braces, and exactly `N` keys
/// read by `one` after each key's time token (`what` names a key in messages). Returns each
/// key with its time token, for errors that point at a key.
pub(crate) fn keys_block<'a, T>(
    tokens: &mut Tokens<'a>,
    what: &str,
    mut one: impl FnMut(&mut Tokens<'a>, f64) -> Result<T, ParseError>,
) -> Result<Vec<(T, Token<'a>)>, ParseError> {
    let count = tokens.expect_count("the number of keys")?;
    tokens.expect_word("{")?;
    let mut keys = Vec::with_capacity(count.min(1 << 16));
    loop {
        let t = tokens.peek();
        if t.map(|t| t.text) == Some("}") {
            if keys.len() != count {
                return Err(tokens.error_at(
                    t,
                    format!(
                        "{what} {} of {count} (keys {count}), the block closed early",
                        keys.len() + 1
                    ),
                ));
            }
            tokens.next_token();
            return Ok(keys);
        }
        if keys.len() == count {
            return Err(tokens.error_at(
                t,
                format!("'}}' after {} (keys {count})", animcurve::format::counted(count, "key")),
            ));
        }
        let at = tokens.expect_any("a key time")?;
        let time = crate::text::parse_finite(at.text).ok_or_else(|| tokens.error_at(Some(at), "a key time"))?;
        keys.push((one(tokens, time)?, at));
    }
}

fn parse_keys<'a>(tokens: &mut Tokens<'a>) -> Result<Vec<(Key, Token<'a>)>, ParseError> {
    keys_block(tokens, "key", |tokens, time| {
        let value = tokens.expect_number("a key value")?;
        let (rule_in, tangent_in) = parse_tangent(tokens, true)?;
        let (rule_out, tangent_out) = parse_tangent(tokens, false)?;
        // `weights IN OUT` (version 2): each side's handle length in seconds, `-` for the
        // Hermite's third.
        let (weight_in, weight_out) = if tokens.peek().is_some_and(|t| t.text == "weights") {
            tokens.next_token();
            (parse_weight(tokens)?, parse_weight(tokens)?)
        } else {
            (None, None)
        };
        Ok(Key {
            time,
            value,
            tangent_in,
            tangent_out,
            rule_in,
            rule_out,
            weight_in,
            weight_out,
        })
    })
}

fn parse_weight(tokens: &mut Tokens<'_>) -> Result<Option<f64>, ParseError> {
    let expected = "a handle length in seconds (a number >= 0, or '-' for a third of the span)";
    let t = tokens.expect_any(expected)?;
    if t.text == "-" {
        return Ok(None);
    }
    match crate::text::parse_finite(t.text) {
        Some(w) if w >= 0.0 => Ok(Some(w)),
        _ => Err(tokens.error_at(Some(t), expected)),
    }
}

fn parse_tangent(tokens: &mut Tokens<'_>, incoming: bool) -> Result<(TangentRule, f64), ParseError> {
    // The words are built only for a message, never per key.
    let Some(t) = tokens.next_token() else {
        return Err(tokens.error_at(None, rule_words(false)));
    };
    if let Some(slope) = crate::text::parse_finite(t.text) {
        return Ok((TangentRule::Fixed, slope));
    }
    match TangentRule::from_name(t.text) {
        Some(TangentRule::Step) if incoming => Err(tokens.error_at(Some(t), rule_words(true))),
        Some(rule) if rule != TangentRule::Fixed => Ok((rule, 0.0)),
        _ => Err(tokens.error_at(Some(t), rule_words(false))),
    }
}

/// The smallest range holding every channel's keys (`(0, 0)` when there are none).
pub fn overall_range(channels: &[Channel]) -> (f64, f64) {
    channels
        .iter()
        .filter_map(Channel::key_range)
        .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
        .unwrap_or((0.0, 0.0))
}
