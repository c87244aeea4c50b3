//! Values of a `.usda` text that more than one kind of prim holds: arrays, tuples of
//! numbers, matrices, time samples, strings' escapes; the precision a value type holds.

use super::lexer::{Kind, Lexer, Tok};
use crate::text::ParseError;

/// A `[a, b, ...]` array, each element read by `element` (None: refused as not `what`).
pub(super) fn array<T>(
    lex: &mut Lexer<'_>,
    what: &str,
    element: impl Fn(&Tok<'_>) -> Option<T>,
) -> Result<Vec<T>, ParseError> {
    lex.expect("[")?;
    let mut out = Vec::new();
    loop {
        let t = lex.expect_any(&format!("{what} or ']'"))?;
        if t.is("]") {
            return Ok(out);
        }
        if t.is(",") && !out.is_empty() {
            continue;
        }
        out.push(element(&t).ok_or_else(|| lex.error_at(Some(t), what))?);
    }
}

/// A USD string's escapes (`\"`, `\\`, `\n`, `\t`) undone.
pub(super) fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next() {
            Some('n') => out.push('\n'),
            Some('t') => out.push('\t'),
            Some(other) => out.push(other),
            None => out.push('\\'),
        }
    }
    out
}

/// `(a, b, ...)`: `N` numbers, each refused as not `what` when it is not one.
pub(super) fn tuple<const N: usize>(lex: &mut Lexer<'_>, what: &str) -> Result<[f64; N], ParseError> {
    lex.expect("(")?;
    let mut out = [0.0; N];
    for (k, c) in out.iter_mut().enumerate() {
        if k > 0 {
            lex.expect(",")?;
        }
        *c = lex.expect_number(what)?;
    }
    lex.expect(")")?;
    Ok(out)
}

/// `[e, e, ...]` (a comma may end it), each element read by `element`.
fn list<T>(
    lex: &mut Lexer<'_>,
    mut element: impl FnMut(&mut Lexer<'_>) -> Result<T, ParseError>,
) -> Result<Vec<T>, ParseError> {
    lex.expect("[")?;
    let mut out = Vec::new();
    loop {
        if lex.peek()?.is_some_and(|t| t.is("]")) {
            lex.next()?;
            return Ok(out);
        }
        if !out.is_empty() {
            lex.expect(",")?;
            if lex.peek()?.is_some_and(|t| t.is("]")) {
                continue;
            }
        }
        out.push(element(lex)?);
    }
}

/// `[(...), (...)]`: tuples of `N` numbers.
pub(super) fn tuples<const N: usize>(lex: &mut Lexer<'_>) -> Result<Vec<[f64; N]>, ParseError> {
    list(lex, |lex| tuple::<N>(lex, "a number of a tuple"))
}

/// `[( (4), (4), (4), (4) ), ...]`: 4x4 matrices, row after row as USD writes them.
pub(super) fn matrices(lex: &mut Lexer<'_>) -> Result<Vec<[f64; 16]>, ParseError> {
    list(lex, |lex| {
        lex.expect("(")?;
        let mut m = [0.0; 16];
        for r in 0..4 {
            if r > 0 {
                lex.expect(",")?;
            }
            m[4 * r..4 * r + 4].copy_from_slice(&tuple::<4>(lex, "a number of a matrix row")?);
        }
        lex.expect(")")?;
        Ok(m)
    })
}

/// `{ time: value, ... }`, each value read by `value`: in time order, as USD holds them (a
/// time written twice keeps its last value).
pub(super) fn time_samples<T>(
    lex: &mut Lexer<'_>,
    mut value: impl FnMut(&mut Lexer<'_>) -> Result<T, ParseError>,
) -> Result<Vec<(f64, T)>, ParseError> {
    lex.expect("{")?;
    let mut out = Vec::new();
    loop {
        let t = lex.expect_any("a time sample or '}'")?;
        if t.is("}") {
            out.reverse();
            out.sort_by(|a: &(f64, T), b| a.0.total_cmp(&b.0));
            out.dedup_by(|later, earlier| later.0 == earlier.0);
            return Ok(out);
        }
        if t.is(",") {
            continue;
        }
        let time = crate::text::parse_finite(t.text)
            .filter(|_| t.kind == Kind::Word)
            .ok_or_else(|| lex.error_at(Some(t), "a time sample's time"))?;
        lex.expect(":")?;
        out.push((time, value(lex)?));
    }
}

/// The precision of an attribute's values: what USD makes of the digits written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Precision {
    Double,
    Float,
    Half,
}

impl Precision {
    /// The precision of a value type's numbers (`half3`, `quatf`, `double3`, ...).
    pub(super) fn of(value_type: &str) -> Precision {
        if value_type.starts_with("half") || value_type == "quath" {
            Precision::Half
        } else if value_type.starts_with("float") || value_type == "quatf" {
            Precision::Float
        } else {
            Precision::Double
        }
    }

    /// `x` as the attribute holds it: a `half3` written `1.095` is the half nearest,
    /// 1.0947265625, which is what OpenUSD poses with.
    pub(super) fn round(self, x: f64) -> f64 {
        match self {
            Precision::Double => x,
            Precision::Float => f64::from(x as f32),
            Precision::Half => half::f16::from_f64(x).to_f64(),
        }
    }
}
