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

use animcurve::{format::write_f64, format_f64, Channel, Extrapolation, Key, TangentRule};

use crate::text::{ParseError, Token, Tokens};
use crate::{read_text, write_atomic, FormatError};

/// The contents of an `.anim` file: its declared range and its channels, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimFile {
    /// The `range a b` line (the clip's intended play range), if the file had one.
    pub range: Option<(f64, f64)>,
    /// The channels in file order.
    pub channels: Vec<Channel>,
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
    write_atomic(path.as_ref(), to_string(anim).as_bytes())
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
    loop {
        let t = tokens.next_token();
        match t.map(|t| t.text) {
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
                            "'}}' after {} channels (numchannels {})",
                            channels.len(),
                            channels.len()
                        ),
                    ));
                }
                channels.push(parse_channel(&mut tokens, channels.len())?);
            }
            Some("}") => {
                if let Some(n) = declared.filter(|&n| n != channels.len()) {
                    return Err(tokens.error_at(t, format!("channel {} of {n} (numchannels {n})", channels.len())));
                }
                break;
            }
            _ => return Err(tokens.error_at(t, "'range', 'numchannels', 'channel' or '}'")),
        }
    }
    tokens.expect_end()?;
    Ok(AnimFile { range, channels })
}

fn parse_channel(tokens: &mut Tokens<'_>, position: usize) -> Result<Channel, ParseError> {
    let next = tokens.expect_any("'{' or a channel index")?;
    if next.text != "{" {
        if next.text.parse::<usize>().ok() != Some(position) {
            return Err(tokens.error_at(Some(next), format!("'{{' or channel index {position}")));
        }
        tokens.expect_word("{")?;
    }
    let mut extrapolation = (Extrapolation::Constant, Extrapolation::Constant);
    let mut keys = None;
    loop {
        let t = tokens.next_token();
        match t.map(|t| t.text) {
            Some("extrapolate") => {
                extrapolation = (parse_extrapolation(tokens)?, parse_extrapolation(tokens)?);
            }
            Some("keys") => keys = Some(parse_keys(tokens)?),
            Some("}") => break,
            _ => return Err(tokens.error_at(t, "'extrapolate', 'keys' or '}'")),
        }
    }
    let keys: Vec<(Key, Token<'_>)> = keys.unwrap_or_default();
    Channel::from_keys(keys.iter().map(|(k, _)| *k))
        .map(|c| c.with_extrapolation(extrapolation.0, extrapolation.1))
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

fn parse_extrapolation(tokens: &mut Tokens<'_>) -> Result<Extrapolation, ParseError> {
    let expected = "an extrapolation mode (constant, linear, cycle, cycle_offset or bounce)";
    let t = tokens.expect_any(expected)?;
    t.text.parse().map_err(|_| tokens.error_at(Some(t), expected))
}

fn parse_keys<'a>(tokens: &mut Tokens<'a>) -> Result<Vec<(Key, Token<'a>)>, ParseError> {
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
                        "key {} of {count} (keys {count}), the block closed early",
                        keys.len() + 1
                    ),
                ));
            }
            tokens.next_token();
            break;
        }
        if keys.len() == count {
            return Err(tokens.error_at(t, format!("'}}' after {count} keys (keys {count})")));
        }
        let at = tokens.expect_any("a key time")?;
        let time = crate::text::parse_finite(at.text).ok_or_else(|| tokens.error_at(Some(at), "a key time"))?;
        let value = tokens.expect_number("a key value")?;
        let (rule_in, tangent_in) = parse_tangent(tokens, true)?;
        let (rule_out, tangent_out) = parse_tangent(tokens, false)?;
        let key = Key {
            time,
            value,
            tangent_in,
            tangent_out,
            rule_in,
            rule_out,
        };
        keys.push((key, at));
    }
    Ok(keys)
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

fn tangent_word(out: &mut String, rule: TangentRule, slope: f64) {
    if rule == TangentRule::Fixed {
        write_f64(out, slope);
    } else {
        out.push_str(rule.name());
    }
}

/// The `.anim` text for `anim`, with shortest round-trip numbers.
pub fn to_string(anim: &AnimFile) -> String {
    let mut out = String::from("animation {\n");
    let range = anim.range.unwrap_or_else(|| overall_range(&anim.channels));
    out.push_str("  range ");
    write_f64(&mut out, range.0);
    out.push(' ');
    write_f64(&mut out, range.1);
    out.push_str(&format!("\n  numchannels {}\n", anim.channels.len()));
    for (i, ch) in anim.channels.iter().enumerate() {
        out.push_str(&format!(
            "  channel {i} {{\n    extrapolate {} {}\n    keys {} {{\n",
            ch.before(),
            ch.after(),
            ch.len()
        ));
        for k in ch.keys() {
            out.push_str("      ");
            write_f64(&mut out, k.time);
            out.push(' ');
            write_f64(&mut out, k.value);
            out.push(' ');
            tangent_word(&mut out, k.rule_in, k.tangent_in);
            out.push(' ');
            tangent_word(&mut out, k.rule_out, k.tangent_out);
            out.push('\n');
        }
        out.push_str("    }\n  }\n");
    }
    out.push_str("}\n");
    out
}

/// The smallest range holding every channel's keys (`(0, 0)` when there are none).
pub fn overall_range(channels: &[Channel]) -> (f64, f64) {
    channels
        .iter()
        .filter_map(Channel::key_range)
        .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
        .unwrap_or((0.0, 0.0))
}
