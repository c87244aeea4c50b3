//! Extrapolation: what a channel does before its first key and after its last.
//!
//! Everything here is a *time mapping* that any channel kind (keyframe, raw,
//! compressed, expression) shares: [`evaluate_extrapolated`] decides whether a
//! time lies in the key range, on a constant or linear side, or in a cycled copy,
//! and hands the in-range part back to the channel through [`KeyRange`].
//!
//! # Edges, as `docs/semantics.md` fixes them
//! - Cycle seams belong to the key range's nearest end: after the range,
//!   `t = T1 + kD` gives `P1` (+ `k (P1 - P0)` for `cycle_offset`); before it,
//!   `t = T0 - kD` gives `P0` (- `k (P1 - P0)`).
//! - Left limits and derivatives are true limits: the left limit at a seam is the
//!   end of the copy before it, the derivative at a seam the start of the copy after.
//! - A mirrored `bounce` copy runs backwards, so its derivative is negated and its
//!   right limit is the in-range *left* limit (the channel stays right-continuous).
//! - `D = T1 - T0 = 0` turns every cycling mode into `constant`.
//! - NaN gives NaN; `±inf` gives the end value (`constant`), `±inf` or the end value
//!   (`linear`), NaN (cycling modes).
//!
//! # Precision
//! The copy index and the local time come from `t - T1` (or `T0 - t`) and an exact
//! remainder (`%` on `f64` is exact), never from accumulated periods, so for `|t|`
//! up to 1e9 s the result is as exact as the input time allows.
//!
//! ```
//! use animcurve::{Channel, Extrapolation, Key};
//! let mut ch = Channel::from_keys([Key::new(0.0, 0.0), Key::new(1.0, 2.0)]).unwrap();
//! ch.set_extrapolation(Extrapolation::Cycle, Extrapolation::CycleOffset);
//! assert_eq!(ch.evaluate(3.0), 2.0 + 2.0 * 2.0); // third copy after: P1 + 2 (P1 - P0)
//! assert_eq!(ch.evaluate(-1.0), 0.0);           // seam before belongs to P0
//! assert_eq!(ch.evaluate(f64::NAN).is_nan(), true);
//! ```

use std::fmt;
use std::str::FromStr;

mod copies;
mod frame_memo;
mod remainder;

pub use copies::{CopyCache, CopyPlace};
pub use frame_memo::{FrameMemo, FrameStamp};
pub use remainder::{exact_div_rem, exact_div_rem_with};

/// What a channel does on one side of its key range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Extrapolation {
    /// Hold the end value.
    #[default]
    Constant,
    /// Continue along the end key's outer tangent.
    Linear,
    /// Repeat the key range with period `D = T1 - T0`.
    Cycle,
    /// Repeat, adding `P1 - P0` per copy so the curve climbs (a walk cycle's root).
    CycleOffset,
    /// Repeat alternately forwards and backwards (continuous at every seam).
    Bounce,
}

impl Extrapolation {
    /// Every mode, in the order the `.anim` format documents them.
    pub const ALL: [Extrapolation; 5] = [
        Extrapolation::Constant,
        Extrapolation::Linear,
        Extrapolation::Cycle,
        Extrapolation::CycleOffset,
        Extrapolation::Bounce,
    ];

    /// The word used in `.anim` files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Extrapolation::Constant => "constant",
            Extrapolation::Linear => "linear",
            Extrapolation::Cycle => "cycle",
            Extrapolation::CycleOffset => "cycle_offset",
            Extrapolation::Bounce => "bounce",
        }
    }

    fn cycles(self) -> bool {
        matches!(
            self,
            Extrapolation::Cycle | Extrapolation::CycleOffset | Extrapolation::Bounce
        )
    }
}

impl fmt::Display for Extrapolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The error for a word that names no extrapolation mode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected an extrapolation mode (constant, linear, cycle, cycle_offset or bounce), found '{0}'")]
pub struct UnknownExtrapolation(pub String);

impl FromStr for Extrapolation {
    type Err = UnknownExtrapolation;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Extrapolation::ALL
            .into_iter()
            .find(|e| e.name() == s)
            .ok_or_else(|| UnknownExtrapolation(s.to_string()))
    }
}

/// Which one-sided quantity a query asks for.
///
/// `Value` is the value *at* t: right-continuous, except that a cycle seam after
/// the range takes the end of the copy before it (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Query {
    /// The value at t (the later key of a jump).
    Value,
    /// The limit from the left (the earlier key of a jump; the held value at the end of a step).
    ValueLeft,
    /// The right derivative.
    Derivative,
    /// The left derivative.
    DerivativeLeft,
}

impl Query {
    /// True for the two derivative queries.
    #[inline]
    pub fn is_derivative(self) -> bool {
        matches!(self, Query::Derivative | Query::DerivativeLeft)
    }

    /// True for the two queries that approach t from below.
    #[inline]
    pub fn from_below(self) -> bool {
        matches!(self, Query::ValueLeft | Query::DerivativeLeft)
    }

    /// The same quantity approached from the other side.
    #[inline]
    pub fn flipped(self) -> Query {
        match self {
            Query::Value => Query::ValueLeft,
            Query::ValueLeft => Query::Value,
            Query::Derivative => Query::DerivativeLeft,
            Query::DerivativeLeft => Query::Derivative,
        }
    }
}

/// The error for a word that names no query.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected a query (value, value_left, derivative or derivative_left), found '{0}'")]
pub struct UnknownQuery(pub String);

impl FromStr for Query {
    type Err = UnknownQuery;
    /// The words the viewer, the npm package and the CLI's `--json` use.
    fn from_str(word: &str) -> Result<Self, Self::Err> {
        match word {
            "value" => Ok(Query::Value),
            "value_left" => Ok(Query::ValueLeft),
            "derivative" => Ok(Query::Derivative),
            "derivative_left" => Ok(Query::DerivativeLeft),
            other => Err(UnknownQuery(other.to_string())),
        }
    }
}

/// The facts about a key range that extrapolation needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ends {
    /// First key time `T0`.
    pub t0: f64,
    /// Last key time `T1`.
    pub t1: f64,
    /// Value at `T0` (the later key of a jump there).
    pub p0: f64,
    /// Value at `T1` (the later key of a jump there).
    pub p1: f64,
    /// Slope used by `linear` before the range (the first key's incoming tangent).
    pub slope_before: f64,
    /// Slope used by `linear` after the range (the last key's outgoing tangent).
    pub slope_after: f64,
    /// `1 / (T1 - T0)`, or 0 for a zero-length range.
    pub inv_period: f64,
    /// `T1 - T0` split in halves of 26 bits (Veltkamp's), so a cursor's copy start
    /// `q (T1 - T0)` is Dekker's product in four operations.
    pub period_halves: (f64, f64),
}

impl Ends {
    /// The facts for a range, computing `inv_period`.
    pub fn new(t0: f64, t1: f64, p0: f64, p1: f64, slope_before: f64, slope_after: f64) -> Ends {
        let inv_period = if t1 > t0 { 1.0 / (t1 - t0) } else { 0.0 };
        Ends {
            t0,
            t1,
            p0,
            p1,
            slope_before,
            slope_after,
            inv_period,
            period_halves: crate::error_free::split(t1 - t0),
        }
    }
}

/// A channel kind seen through its key range: what [`evaluate_extrapolated`] needs.
pub trait KeyRange {
    /// Per-instance search state (a span cursor; `()` for kinds that need none).
    type Cursor;
    /// The range facts, or `None` for an empty channel (which evaluates to 0).
    fn ends(&self) -> Option<Ends>;
    /// Evaluate `query` at `local`, which lies in `[T0, T1]`.
    fn in_range(&self, local: f64, query: Query, cursor: &mut Self::Cursor) -> f64;
}

/// Where a time lands once extrapolation is applied (see [`locate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Located {
    /// The answer whatever the channel holds: 0 for no keys, NaN for NaN (and for
    /// infinite times in a cycling mode).
    Fixed(f64),
    /// A constant or linear side: `end_value + slope * (t - end_time)`, derivative `slope`.
    Line {
        /// `T0` or `T1`.
        end_time: f64,
        /// `P0` or `P1`.
        end_value: f64,
        /// 0 for `constant`, the end key's outer tangent for `linear`.
        slope: f64,
    },
    /// Inside the key range, or inside a cycled copy of it.
    Range {
        /// The time inside `[T0, T1]`.
        local: f64,
        /// What to ask the channel at `local` (a mirrored copy flips the direction).
        query: Query,
        /// Added to values: `k (P1 - P0)` for the k-th `cycle_offset` copy, else 0.
        offset: f64,
        /// A bounce copy running backwards (its derivative is negated).
        mirrored: bool,
    },
}

impl Located {
    /// The value at `t` when the answer needs no channel (`Fixed` and `Line`); `None` for `Range`.
    #[inline]
    pub fn value_without_channel(&self, t: f64) -> Option<f64> {
        match *self {
            Located::Fixed(v) => Some(v),
            // A zero slope gives the end value, also for infinite t (where 0 * inf is NaN).
            Located::Line {
                end_time,
                end_value,
                slope,
            } => Some(if slope == 0.0 {
                end_value
            } else {
                end_value + slope * (t - end_time)
            }),
            Located::Range { .. } => None,
        }
    }
}

/// Where `query` at time `t` lands, given the range facts and the two modes.
///
/// This is the one implementation of the extrapolation contract; [`evaluate_extrapolated`]
/// evaluates on top of it, and the compiled playback form uses it to find which span and
/// copy a time belongs to. It never loops, allocates or panics, whatever `t` is.
#[inline]
pub fn locate(ends: Option<&Ends>, before: Extrapolation, after: Extrapolation, t: f64, query: Query) -> Located {
    let Some(e) = ends else {
        return Located::Fixed(0.0);
    };
    if t.is_nan() {
        return Located::Fixed(f64::NAN);
    }
    let below = query.from_below();
    let inside = if below {
        t > e.t0 && t <= e.t1
    } else if query.is_derivative() {
        t >= e.t0 && t < e.t1
    } else {
        t >= e.t0 && t <= e.t1
    };
    if inside {
        return Located::Range {
            local: t,
            query,
            offset: 0.0,
            mirrored: false,
        };
    }
    // An end of a one-instant range (one key or one jump) also counts as a side.
    let after_side = if below { t > e.t1 } else { t >= e.t1 };
    if after_side {
        side(e, after, Side::After, t - e.t1, query)
    } else {
        side(e, before, Side::Before, e.t0 - t, query)
    }
}

/// Evaluate `query` at time `t` for any channel kind, applying `before` and `after`.
///
/// Every channel kind calls this (through [`KeyRange`]); the in-range case costs two
/// comparisons before the channel's own evaluation.
#[inline]
pub fn evaluate_extrapolated<C: KeyRange + ?Sized>(
    channel: &C,
    before: Extrapolation,
    after: Extrapolation,
    t: f64,
    query: Query,
    cursor: &mut C::Cursor,
) -> f64 {
    let ends = channel.ends();
    if let Some(e) = &ends {
        // The common case first, without building a `Located`.
        if t > e.t0 && t < e.t1 {
            return channel.in_range(t, query, cursor);
        }
    }
    let located = locate(ends.as_ref(), before, after, t, query);
    match located {
        Located::Fixed(v) => v,
        Located::Line { slope, .. } if query.is_derivative() => slope,
        Located::Line { .. } => located.value_without_channel(t).unwrap_or(f64::NAN),
        Located::Range {
            local,
            query: q,
            offset,
            mirrored,
        } => {
            let v = channel.in_range(local, q, cursor);
            if query.is_derivative() {
                if mirrored {
                    -v
                } else {
                    v
                }
            } else if offset == 0.0 {
                // Not `v + 0.0`, which would turn a key's -0.0 into +0.0.
                v
            } else {
                v + offset
            }
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Side {
    Before,
    After,
}

/// One side of the range; `x >= 0` is the distance from the range's end on that side.
#[inline(never)]
fn side(e: &Ends, mode: Extrapolation, side: Side, x: f64, query: Query) -> Located {
    let period = e.t1 - e.t0;
    if !mode.cycles() || period <= 0.0 {
        let (end_time, end_value, slope) = match side {
            Side::Before => (e.t0, e.p0, e.slope_before),
            Side::After => (e.t1, e.p1, e.slope_after),
        };
        let slope = if mode == Extrapolation::Linear { slope } else { 0.0 };
        return Located::Line {
            end_time,
            end_value,
            slope,
        };
    }
    if !x.is_finite() {
        return Located::Fixed(f64::NAN);
    }
    let place = cycle_place(side, x, period, e.inv_period, query);
    // Copy numbers are whole and below 2^53 here; an integer parity test avoids fmod.
    let mirrored = mode == Extrapolation::Bounce && (place.copy as u64) & 1 == 1;
    // `pos` is measured from the copy's start (after) or from its end (before).
    let (local, local_query) = match (side, mirrored) {
        (Side::After, false) => (from_start(e, place.pos, period), query),
        (Side::After, true) => (from_end(e, place.pos, period), query.flipped()),
        (Side::Before, false) => (from_end(e, place.pos, period), query),
        (Side::Before, true) => (from_start(e, place.pos, period), query.flipped()),
    };
    // A value at an after-seam is the copy's exact end point, not a limit.
    let local_query = if place.seam_point { Query::Value } else { local_query };
    let offset = if mode == Extrapolation::CycleOffset {
        let k = match side {
            Side::Before => -place.copy,
            Side::After => place.copy,
        };
        k * (e.p1 - e.p0)
    } else {
        0.0
    };
    Located::Range {
        local,
        query: local_query,
        offset,
        mirrored,
    }
}

/// Where a distance `x` from the range's end lands among the cycled copies.
struct CyclePlace {
    /// Which copy, 1 for the one touching the range.
    copy: f64,
    /// The distance into that copy, in `[0, D]`, from its near end.
    pos: f64,
    /// The time is exactly the far end of `copy` and the query is a plain value.
    seam_point: bool,
}

#[inline(always)]
fn cycle_place(side: Side, x: f64, period: f64, inv_period: f64, query: Query) -> CyclePlace {
    let (whole, r) = exact_div_rem_with(x, period, inv_period);
    if r > 0.0 {
        return CyclePlace {
            copy: whole + 1.0,
            pos: r,
            seam_point: false,
        };
    }
    // On a seam: which copy owns it depends on the side and the direction.
    let owned_by_far_copy_end = match (side, query) {
        (Side::After, Query::Value) => x > 0.0,
        (Side::After, Query::ValueLeft | Query::DerivativeLeft) => true,
        (Side::After, Query::Derivative) => false,
        (Side::Before, Query::Value | Query::Derivative) => true,
        (Side::Before, Query::ValueLeft | Query::DerivativeLeft) => false,
    };
    if owned_by_far_copy_end && whole >= 1.0 {
        CyclePlace {
            copy: whole,
            pos: period,
            seam_point: side == Side::After && query == Query::Value,
        }
    } else {
        CyclePlace {
            copy: whole + 1.0,
            pos: 0.0,
            seam_point: false,
        }
    }
}

/// `T0 + pos`, exact at both ends and never outside the range.
#[inline]
fn from_start(e: &Ends, pos: f64, period: f64) -> f64 {
    if pos >= period {
        e.t1
    } else {
        (e.t0 + pos).min(e.t1)
    }
}

/// `T1 - pos`, exact at both ends and never outside the range.
#[inline]
fn from_end(e: &Ends, pos: f64, period: f64) -> f64 {
    if pos >= period {
        e.t0
    } else {
        (e.t1 - pos).max(e.t0)
    }
}

#[cfg(test)]
mod tests {
    use super::exact_div_rem;

    #[test]
    fn the_fast_remainder_equals_fmod_bit_for_bit() {
        let mut state = 0x2545F4914F6CDD1Du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200_000 {
            let p = 10f64.powf(next() * 8.0 - 4.0);
            let x = 10f64.powf(next() * 13.0 - 4.0);
            let (q, r) = exact_div_rem(x, p);
            assert_eq!(super::exact_div_rem_with(x, p, 1.0 / p).1.to_bits(), r.to_bits());
            assert_eq!(r.to_bits(), (x % p).to_bits(), "x={x} p={p}");
            assert!(r >= 0.0 && r < p && q == q.floor());
        }
        for (x, p) in [(0.0, 1.0), (3.0, 1.5), (1e9, 0.6), (0.6, 0.6), (5e-324, 1.0)] {
            assert_eq!(exact_div_rem(x, p).1.to_bits(), (x % p).to_bits(), "x={x} p={p}");
        }
    }
}
