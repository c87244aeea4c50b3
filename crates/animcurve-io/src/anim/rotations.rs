//! Rotation tracks in an `.anim` file (version 2).
//!
//! ```text
//! rotation NAME {
//!   interpolation WORD        # step linear nlerp cubicspline spline (default linear)
//!   extrapolate BEFORE AFTER  # as for channels (default constant constant)
//!   keys N {
//!     t w x y z                # step, linear, nlerp
//!     t w x y z  iw ix iy iz  ow ox oy oz    # cubicspline: in and out tangents, per second
//!     t w x y z  ix iy iz  ox oy oz          # spline: in and out angular velocity, local, rad/s
//!   }
//! }
//! ```
//! `interpolation`, when written, comes before `keys` (it says how many numbers a key has).
//! Rotations are written `w x y z` with shortest round-trip numbers; a key that is not unit
//! length is normalized when read (one of length zero is refused), so saving and loading a
//! track gives the very same keys. A spline track's velocities are written as numbers
//! whatever rule made them, so it reads back as the same curve.

use animcurve::format::write_f64;
use animcurve::rotation::{AngularTangent, RotationChannel, RotationError, RotationInterpolation};
use animcurve::Extrapolation;
use glam::{DQuat, DVec3};

use crate::text::{ParseError, Token, Tokens};

/// A rotation track and its name.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedRotation {
    /// Its name (one token).
    pub name: String,
    /// The track.
    pub channel: RotationChannel,
}

/// Whether `name` can be written as one token of the format.
pub fn is_name_token(name: &str) -> bool {
    !name.is_empty() && !name.contains(|c: char| c.is_whitespace() || c == '{' || c == '}')
}

/// A channel or track name: one token that is not a brace.
pub(crate) fn parse_name<'a>(tokens: &mut Tokens<'a>) -> Result<Token<'a>, ParseError> {
    let t = tokens.expect_any("a name")?;
    if t.text == "{" || t.text == "}" {
        return Err(tokens.error_at(Some(t), "a name"));
    }
    Ok(t)
}

fn interpolation_words() -> String {
    let words: Vec<&str> = RotationInterpolation::ALL.iter().map(|i| i.name()).collect();
    format!("a rotation interpolation ({})", words.join(", "))
}

/// The numbers a key has besides its time and rotation.
fn extra_numbers(how: RotationInterpolation) -> usize {
    match how {
        RotationInterpolation::CubicSpline => 8,
        RotationInterpolation::Spline => 6,
        _ => 0,
    }
}

/// One `rotation NAME { ... }` block, after the word `rotation`.
pub(crate) fn parse_rotation(tokens: &mut Tokens<'_>) -> Result<NamedRotation, ParseError> {
    let name = parse_name(tokens)?;
    tokens.expect_word("{")?;
    let mut how = RotationInterpolation::Linear;
    let mut extrapolation = (Extrapolation::Constant, Extrapolation::Constant);
    let mut keys: Option<Vec<(Token<'_>, f64, [f64; 12])>> = None;
    loop {
        let t = tokens.next_token();
        match t.map(|t| t.text) {
            Some("interpolation") => {
                if keys.is_some() {
                    return Err(tokens.error_at(t, "'extrapolate' or '}' ('interpolation' comes before 'keys')"));
                }
                let w = tokens.expect_any(&interpolation_words())?;
                how = RotationInterpolation::from_name(w.text)
                    .ok_or_else(|| tokens.error_at(Some(w), interpolation_words()))?;
            }
            Some("extrapolate") => {
                extrapolation = (super::parse_extrapolation(tokens)?, super::parse_extrapolation(tokens)?)
            }
            Some("keys") => keys = Some(parse_keys(tokens, how)?),
            Some("}") => break,
            _ => return Err(tokens.error_at(t, "'interpolation', 'extrapolate', 'keys' or '}'")),
        }
    }
    let keys = keys.unwrap_or_default();
    let quat = |n: &[f64; 12], at: usize| DQuat::from_xyzw(n[at + 1], n[at + 2], n[at + 3], n[at]);
    let times: Vec<f64> = keys.iter().map(|k| k.1).collect();
    let values: Vec<DQuat> = keys.iter().map(|k| quat(&k.2, 0)).collect();
    let refused = |e: RotationError| {
        let index = match e {
            RotationError::BadTime { index, .. }
            | RotationError::NotARotation { index, .. }
            | RotationError::ThreeKeysAtTime { index, .. }
            | RotationError::BadTangent { index, .. } => index,
            RotationError::LengthMismatch { .. } => 0,
        };
        let at = keys.get(index).or(keys.first()).map(|k| k.0);
        let at = if matches!(e, RotationError::ThreeKeysAtTime { .. }) {
            keys.get(index + 2).map(|k| k.0).or(at)
        } else {
            at
        };
        tokens.error_at(at, format!("a rotation key ({e})"))
    };
    let mut channel = RotationChannel::with_interpolation(times, values, how).map_err(refused)?;
    match how {
        RotationInterpolation::CubicSpline => {
            let tangents = keys.iter().map(|k| (quat(&k.2, 4), quat(&k.2, 8))).collect();
            channel = channel.with_tangents(tangents).map_err(refused)?;
        }
        RotationInterpolation::Spline => {
            let v = |n: &[f64; 12], at: usize| AngularTangent::Fixed(DVec3::new(n[at], n[at + 1], n[at + 2]));
            let rules = keys.iter().map(|k| (v(&k.2, 4), v(&k.2, 7))).collect();
            channel = channel.with_angular_tangents(rules).map_err(refused)?;
        }
        _ => {}
    }
    Ok(NamedRotation {
        name: name.text.to_string(),
        channel: channel.with_extrapolation(extrapolation.0, extrapolation.1),
    })
}

fn parse_keys<'a>(
    tokens: &mut Tokens<'a>,
    how: RotationInterpolation,
) -> Result<Vec<(Token<'a>, f64, [f64; 12])>, ParseError> {
    const WHAT: [&str; 4] = ["w", "x", "y", "z"];
    let extra = extra_numbers(how);
    let keys = super::keys_block(tokens, "rotation key", |tokens, time| {
        let mut numbers = [0.0; 12];
        for (i, n) in numbers.iter_mut().enumerate().take(4 + extra) {
            let what = match (how, i) {
                (_, 0..=3) => format!("the rotation's {}", WHAT[i]),
                (RotationInterpolation::CubicSpline, 4..=7) => format!("the in-tangent's {}", WHAT[i - 4]),
                (RotationInterpolation::CubicSpline, _) => format!("the out-tangent's {}", WHAT[i - 8]),
                (_, 4..=6) => format!("the in angular velocity's {}", WHAT[i - 3]),
                _ => format!("the out angular velocity's {}", WHAT[i - 6]),
            };
            *n = tokens.expect_number(&what)?;
        }
        Ok((time, numbers))
    })?;
    Ok(keys
        .into_iter()
        .map(|((time, numbers), at)| (at, time, numbers))
        .collect())
}

fn write_numbers(out: &mut String, numbers: &[f64]) {
    for &n in numbers {
        out.push(' ');
        write_f64(out, n);
    }
}

/// Append the block of `track`.
pub(crate) fn write_rotation(out: &mut String, track: &NamedRotation) {
    let ch = &track.channel;
    let (before, after) = ch.extrapolation();
    out.push_str(&format!(
        "  rotation {} {{\n    interpolation {}\n    extrapolate {before} {after}\n    keys {} {{\n",
        track.name,
        ch.interpolation().name(),
        ch.len()
    ));
    let wxyz = |q: DQuat| [q.w, q.x, q.y, q.z];
    for (i, (&t, &q)) in ch.times().iter().zip(ch.values()).enumerate() {
        out.push_str("     ");
        write_numbers(out, &[t]);
        write_numbers(out, &wxyz(q));
        match ch.interpolation() {
            RotationInterpolation::CubicSpline => {
                let (a, b) = ch.tangents()[i];
                write_numbers(out, &wxyz(a));
                write_numbers(out, &wxyz(b));
            }
            RotationInterpolation::Spline => {
                let (a, b) = ch.velocities()[i];
                write_numbers(out, &a.to_array());
                write_numbers(out, &b.to_array());
            }
            _ => {}
        }
        out.push('\n');
    }
    out.push_str("    }\n  }\n");
}
