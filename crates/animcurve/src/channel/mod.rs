//! The keyframe channel: keys, their precomputed cubic spans, and evaluation.
//!
//! A [`Channel`] keeps its keys sorted by time (two keys may share a time: a jump),
//! applies the tangent rules, and precomputes one cubic [`Span`] per key in two
//! passes: tangents from rules, then Hermite coefficients with the `1/D` scaling
//! folded in, so that a span is evaluated in `x = t - t0` with three multiplies and
//! three adds. An edit recomputes only the keys and spans it can affect.
//!
//! A channel is immutable while it is evaluated and holds no per-instance state;
//! a [`Cursor`] is the caller's, so one channel serves many players and threads.
//!
//! ```
//! use animcurve::{Channel, Cursor, Extrapolation, Key, TangentRule};
//! let mut ch = Channel::from_keys([
//!     Key::new(1.0, 2.0),
//!     Key::new(0.0, 0.0).rules(TangentRule::Flat, TangentRule::Flat),
//! ]).unwrap();                        // unsorted input is sorted
//! assert_eq!(ch.evaluate(0.0), 0.0);  // a key's value, bit-exactly
//! assert_eq!(ch.evaluate(5.0), 2.0);  // constant extrapolation by default
//! ch.set_extrapolation(Extrapolation::Constant, Extrapolation::Linear);
//! let mut cursor = Cursor::default();
//! let v = ch.evaluate_with(0.5, &mut cursor);
//! assert!((v - 0.75).abs() < 1e-12); // Hermite: p1 h01 + D v1 h11 = 2 * 0.5 - 2 * 0.125
//! assert!(ch.set_time(0, 1.5).is_err()); // would pass key 1
//! ```

use crate::extrapolation::{
    evaluate_extrapolated, CopyCache, Ends, Extrapolation, FrameMemo, FrameStamp, KeyRange, Query,
};
use crate::key::{apply_rules, Key, Seams, TangentRule};

mod bezier;
mod edit;
mod playback;
mod regression;
mod search;

pub use search::SpanSearch;
use search::{TimeGrid, TIME_PAD};

pub use bezier::BezierSpan;
pub use regression::{is_regressive, AntiRegression, UnknownAntiRegression};

/// One cubic between two consecutive keys, in span-local time `x = t - t0`:
/// `f(x) = d + x (c + x (b + x a))`.
///
/// `c` is the outgoing slope of the span's first key and `d` its value. A `step`
/// span (and the zero-length span of a jump) has `a = b = c = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct Span {
    /// Cubic coefficient (value per second cubed).
    pub a: f64,
    /// Quadratic coefficient.
    pub b: f64,
    /// Linear coefficient: the outgoing slope of the first key.
    pub c: f64,
    /// Constant: the first key's value.
    pub d: f64,
}

impl Span {
    /// The Hermite span from `k0` to `k1`, with `1/D` folded into the coefficients.
    ///
    /// ```
    /// use animcurve::{Key, Span};
    /// let s = Span::hermite(&Key::fixed(0.0, 0.0, 0.0, 0.0), &Key::fixed(2.0, 1.0, 0.0, 0.0));
    /// assert_eq!(s.value(1.0), 0.5);     // smoothstep midpoint
    /// assert_eq!(s.value(2.0), 1.0);
    /// ```
    pub fn hermite(k0: &Key, k1: &Key) -> Span {
        let dt = k1.time - k0.time;
        if k0.rule_out == TangentRule::Step || dt <= 0.0 {
            return Span::constant(k0.value);
        }
        let (p0, p1, v0, v1) = (k0.value, k1.value, k0.tangent_out, k1.tangent_in);
        // The seed's coefficients in u = x / D, then scaled to x.
        let a_u = 2.0 * p0 - 2.0 * p1 + dt * v0 + dt * v1;
        let b_u = -3.0 * p0 + 3.0 * p1 - 2.0 * dt * v0 - dt * v1;
        let span = Span {
            a: a_u / dt / dt / dt,
            b: b_u / dt / dt,
            c: v0,
            d: p0,
        };
        if span.a.is_finite() && span.b.is_finite() {
            span
        } else {
            // A span shorter than ~1e-100 s cannot hold folded cubic terms: keep it linear.
            Span {
                a: 0.0,
                b: 0.0,
                c: (p1 - p0) / dt,
                d: p0,
            }
        }
    }

    /// A span that holds `value`.
    pub fn constant(value: f64) -> Span {
        Span {
            a: 0.0,
            b: 0.0,
            c: 0.0,
            d: value,
        }
    }

    /// The value at span-local time `x`.
    #[inline(always)]
    pub fn value(&self, x: f64) -> f64 {
        self.d + x * (self.c + x * (self.b + x * self.a))
    }

    /// The slope at span-local time `x`.
    #[inline(always)]
    pub fn slope(&self, x: f64) -> f64 {
        self.c + x * (2.0 * self.b + 3.0 * x * self.a)
    }
}

/// The caller's search state for one channel: the index of the last key found.
///
/// A cursor tries the key it found last and the next one before falling back to a
/// binary search, so sequential playback costs a couple of comparisons. Any cursor
/// works with any channel; a stale one only costs a search.
///
/// It also remembers the cycled copy it last played in (a [`CopyCache`]), so sequential
/// play through `cycle`, `cycle_offset` and `bounce` finds its copy without a division
/// and crosses a seam as it crosses a key: the same numbers as without it, bit for bit.
/// With the copy it keeps the copy's frame ([`FrameMemo`]), stamped with the channel's
/// range and modes, so a sample strictly inside a span of the copy costs a few
/// operations more than one in range; with another channel, or after an edit, the stamp
/// differs and the memo is not used. 56 bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cursor {
    key: u32,
    copy: CopyCache,
    /// The remembered copy's frame, so its next samples skip finding it.
    frame: FrameMemo,
}

impl Cursor {
    /// A cursor that remembers nothing, so the first look-up goes straight to the grid.
    fn cold() -> Cursor {
        Cursor {
            key: u32::MAX,
            copy: CopyCache::default(),
            frame: FrameMemo::default(),
        }
    }
}

/// Why a channel refused to be built or edited.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChannelError {
    /// A key time or value is NaN or infinite.
    #[error("key {index}: {what} must be a finite number, found {found}")]
    NotFinite {
        /// Which key (in input order when building).
        index: usize,
        /// "time", "value", "tangent in" or "tangent out".
        what: &'static str,
        /// The offending number.
        found: f64,
    },
    /// A weight (handle length) that is negative or not finite.
    #[error("key {index}: {what} must be a finite length of time >= 0, found {found}")]
    BadWeight {
        /// Which key.
        index: usize,
        /// "weight in" or "weight out".
        what: &'static str,
        /// The offending number.
        found: f64,
    },
    /// A third key at one time.
    #[error("three keys at t={time}: at most two keys (a jump) may share a time")]
    ThreeKeysAtTime {
        /// The shared time.
        time: f64,
    },
    /// A time edit would pass a neighbour.
    #[error("key {index} at t={time} would pass key {neighbour} at t={neighbour_time} (moving to t={new_time}); use move_key to re-sort")]
    WouldPass {
        /// The key being moved.
        index: usize,
        /// Its current time.
        time: f64,
        /// Where it was asked to go.
        new_time: f64,
        /// The neighbour it would pass.
        neighbour: usize,
        /// The neighbour's time.
        neighbour_time: f64,
    },
    /// `step` was given as an incoming rule.
    #[error("key {index}: 'step' is an outgoing rule only (it holds the value until the next key)")]
    StepIncoming {
        /// The key.
        index: usize,
    },
    /// No key at that index.
    #[error("no key {index}: the channel has {}", crate::format::counted(*len, "key"))]
    NoSuchKey {
        /// The index asked for.
        index: usize,
        /// How many keys there are.
        len: usize,
    },
}

/// A keyframe channel: sorted keys, precomputed spans, extrapolation on each side.
///
/// Invariants: keys are sorted by time, at most two share a time, times and values
/// are finite, tangents are those the rules give, `spans[i]` runs from key `i` to
/// key `i + 1` (the last one holds the last value), and `times` mirrors the key
/// times followed by `+inf` padding, and the time grid indexes `times`.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    keys: Vec<Key>,
    spans: Vec<Span>,
    times: Vec<f64>,
    grid: TimeGrid,
    before: Extrapolation,
    after: Extrapolation,
    ends: Option<Ends>,
    /// Renewed with `ends` and the modes, so a cursor's [`FrameMemo`] made for other ones
    /// is a miss.
    frame_stamp: FrameStamp,
    /// The end keys' neighbour rules look across a cycling side's seam.
    loop_tangents: bool,
    /// Each span's Bezier when a side of it is weighted (empty when no key is).
    bezier: Vec<Option<BezierSpan>>,
    /// Each weighted span's [`BezierSpan::parts_per_second`] beside the others (0 for the
    /// rest): the first number a weighted sample needs, 8 bytes a span where the span
    /// itself is 440, so a span met anew waits on memory for its guide only, not first
    /// for this.
    bezier_parts: Vec<f64>,
    /// How authored weights are kept from folding a span back in time.
    anti_regression: AntiRegression,
}

impl Default for Channel {
    fn default() -> Self {
        Channel {
            keys: Vec::new(),
            spans: Vec::new(),
            times: vec![f64::INFINITY; TIME_PAD],
            grid: TimeGrid::default(),
            before: Extrapolation::Constant,
            after: Extrapolation::Constant,
            ends: None,
            frame_stamp: FrameStamp::NONE,
            loop_tangents: false,
            bezier: Vec::new(),
            bezier_parts: Vec::new(),
            anti_regression: AntiRegression::KeepRatio,
        }
    }
}

fn check_key(index: usize, k: &Key) -> Result<(), ChannelError> {
    let checks = [
        ("time", k.time, true),
        ("value", k.value, true),
        ("tangent in", k.tangent_in, k.rule_in == TangentRule::Fixed),
        ("tangent out", k.tangent_out, k.rule_out == TangentRule::Fixed),
    ];
    for (what, found, applies) in checks {
        if applies && !found.is_finite() {
            return Err(ChannelError::NotFinite { index, what, found });
        }
    }
    if k.rule_in == TangentRule::Step {
        return Err(ChannelError::StepIncoming { index });
    }
    for (what, weight) in [("weight in", k.weight_in), ("weight out", k.weight_out)] {
        if let Some(w) = weight.filter(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(ChannelError::BadWeight { index, what, found: w });
        }
    }
    Ok(())
}

impl Channel {
    /// An empty channel (evaluates to 0 everywhere) with constant extrapolation.
    pub fn new() -> Channel {
        Channel::default()
    }

    /// Build a channel from keys in any order; equal times keep their input order
    /// (the later one is the value from that time on).
    ///
    /// Refuses non-finite numbers, `step` as an incoming rule, and three keys at one time.
    ///
    /// ```
    /// use animcurve::{Channel, Key};
    /// let err = Channel::from_keys([Key::new(1.0, 0.0), Key::new(1.0, 1.0), Key::new(1.0, 2.0)]);
    /// assert_eq!(err.unwrap_err().to_string(),
    ///            "three keys at t=1: at most two keys (a jump) may share a time");
    /// ```
    pub fn from_keys(keys: impl IntoIterator<Item = Key>) -> Result<Channel, ChannelError> {
        Channel::from_keys_with(keys, AntiRegression::default())
    }

    /// [`from_keys`](Self::from_keys) with the weights kept by `anti_regression` from the
    /// start (a file's mode: weights written under `none` must not pass `keep_ratio`).
    pub fn from_keys_with(
        keys: impl IntoIterator<Item = Key>,
        anti_regression: AntiRegression,
    ) -> Result<Channel, ChannelError> {
        let mut keys: Vec<Key> = keys.into_iter().collect();
        for (i, k) in keys.iter().enumerate() {
            check_key(i, k)?;
        }
        // A stable sort on the times' order as numbers (they are finite, checked above):
        // the two keys of a jump keep the order given even when one is at -0 and one at 0,
        // which `total_cmp` would swap (and `insert_key` places by `<=`).
        keys.sort_by(|a, b| a.time.partial_cmp(&b.time).unwrap_or(std::cmp::Ordering::Equal));
        if let Some(w) = keys.windows(3).find(|w| w[0].time == w[2].time) {
            return Err(ChannelError::ThreeKeysAtTime { time: w[0].time });
        }
        let mut ch = Channel {
            keys,
            anti_regression,
            ..Channel::default()
        };
        ch.rebuild();
        Ok(ch)
    }

    /// The same channel with the given extrapolation modes.
    pub fn with_extrapolation(mut self, before: Extrapolation, after: Extrapolation) -> Channel {
        self.set_extrapolation(before, after);
        self
    }

    /// Set the extrapolation before the first key and after the last.
    pub fn set_extrapolation(&mut self, before: Extrapolation, after: Extrapolation) {
        self.before = before;
        self.after = after;
        let ends = [self.keys.first(), self.keys.last()];
        let blender_ends = ends
            .into_iter()
            .flatten()
            .any(|k| k.rule_in.sets_weight() || k.rule_out.sets_weight());
        if self.loop_tangents || blender_ends {
            // The end keys' tangents look across the seams these modes make (and Blender's
            // rules flatten an end unless it extrapolates linearly). Only then: rebuilding
            // applies the authoring anti-regression to the stored weights once more, which
            // is not a no-op in the fringes of its limit.
            self.rebuild();
        } else {
            // (Rebuilding sets the ends, and so renews the frame stamp, itself.)
            self.set_ends(self.ends);
        }
    }

    /// The same channel with loop tangents on or off ([`set_loop_tangents`](Self::set_loop_tangents)).
    pub fn with_loop_tangents(mut self, on: bool) -> Channel {
        self.set_loop_tangents(on);
        self
    }

    /// Loop tangents: on a side that cycles (`cycle` or `cycle_offset`), the end key's
    /// neighbour rules (smooth, linear, mean, clamped, auto_ease) take the key next to it
    /// across the seam, from the copy there (shifted by the period, and for
    /// `cycle_offset` by the range's value change), so a looped walk has no kink at the
    /// loop point. Off (the default), an end key has one neighbour, as the course's rules
    /// say.
    pub fn set_loop_tangents(&mut self, on: bool) {
        if self.loop_tangents != on {
            self.loop_tangents = on;
            self.rebuild();
        }
    }

    /// The same channel with another anti-regression mode ([`set_anti_regression`](Self::set_anti_regression)).
    pub fn with_anti_regression(mut self, mode: AntiRegression) -> Channel {
        self.set_anti_regression(mode);
        self
    }

    /// How weighted handles are kept from folding a span back in time when keys are
    /// authored or edited (`keep_ratio` by default, as OpenUSD's). Setting a mode applies
    /// it to the weights now; the stored weights are the fixed ones.
    pub fn set_anti_regression(&mut self, mode: AntiRegression) {
        if self.anti_regression != mode {
            self.anti_regression = mode;
            self.rebuild();
        }
    }

    /// The anti-regression mode.
    pub fn anti_regression(&self) -> AntiRegression {
        self.anti_regression
    }

    /// Whether loop tangents are on.
    pub fn loop_tangents(&self) -> bool {
        self.loop_tangents
    }

    /// Extrapolation before the first key.
    pub fn before(&self) -> Extrapolation {
        self.before
    }

    /// Extrapolation after the last key.
    pub fn after(&self) -> Extrapolation {
        self.after
    }

    /// The keys, sorted by time, with the tangents in force.
    pub fn keys(&self) -> &[Key] {
        &self.keys
    }

    /// Key `i`, refused in the front ends' words past the last.
    pub fn key_at(&self, i: usize) -> Result<&Key, crate::lookup::IndexBeyond> {
        crate::lookup::IndexBeyond::at(&self.keys, i, "key")
    }

    /// The spans; `spans()[i]` starts at key `i` (the last one holds the last value).
    pub fn spans(&self) -> &[Span] {
        &self.spans
    }

    /// Number of keys.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// True when the channel has no keys.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// `(T0, T1)`, the first and last key times, or `None` without keys.
    pub fn key_range(&self) -> Option<(f64, f64)> {
        self.ends.map(|e| (e.t0, e.t1))
    }

    /// The end facts extrapolation uses, or `None` without keys.
    pub fn ends(&self) -> Option<Ends> {
        self.ends
    }

    // ----- evaluation -------------------------------------------------------------

    /// The value at `t` (binary search). Right-continuous at jumps; a key's own
    /// value bit-exactly at its time; extrapolated outside the key range.
    #[inline]
    pub fn evaluate(&self, t: f64) -> f64 {
        if let Some(e) = &self.ends {
            if t > e.t0 && t < e.t1 {
                return self.value_in_key(self.find_key_grid(t), t);
            }
        }
        self.sample(t, Query::Value, &mut Cursor::cold())
    }

    /// The limit from the left at `t`: at a jump the earlier key's value, at the end
    /// of a step span the held value.
    pub fn evaluate_left(&self, t: f64) -> f64 {
        self.sample(t, Query::ValueLeft, &mut Cursor::cold())
    }

    /// The right derivative at `t` (value per second).
    pub fn derivative(&self, t: f64) -> f64 {
        self.sample(t, Query::Derivative, &mut Cursor::cold())
    }

    /// The left derivative at `t`.
    pub fn derivative_left(&self, t: f64) -> f64 {
        self.sample(t, Query::DerivativeLeft, &mut Cursor::cold())
    }

    /// Any [`Query`] at `t` with the caller's cursor.
    #[inline]
    pub fn sample(&self, t: f64, query: Query, cursor: &mut Cursor) -> f64 {
        evaluate_extrapolated(self, self.before, self.after, t, query, cursor)
    }

    /// The value at `t` finding the span with the given search (for comparing searches).
    #[inline(always)]
    pub fn evaluate_searching(&self, t: f64, search: SpanSearch) -> f64 {
        struct Fixed<'a>(&'a Channel, SpanSearch);
        impl KeyRange for Fixed<'_> {
            type Cursor = ();
            #[inline(always)]
            fn ends(&self) -> Option<Ends> {
                self.0.ends
            }
            #[inline(always)]
            fn in_range(&self, local: f64, query: Query, _: &mut ()) -> f64 {
                if query == Query::Value {
                    let i = match self.1 {
                        SpanSearch::Linear => self.0.find_key_linear(local),
                        SpanSearch::Binary => self.0.find_key_binary(local),
                        SpanSearch::Grid => self.0.find_key_grid(local),
                    };
                    self.0.value_in_key(i, local)
                } else {
                    self.0.in_range(local, query, &mut Cursor::default())
                }
            }
        }
        evaluate_extrapolated(&Fixed(self, search), self.before, self.after, t, Query::Value, &mut ())
    }

    #[inline(always)]
    fn value_in_key(&self, i: usize, local: f64) -> f64 {
        let x = local - self.times[i];
        let s = &self.spans[i];
        if x == 0.0 {
            s.d // bit-exact key value (and -0.0 stays -0.0)
        } else {
            self.span_value(i, x)
        }
    }

    /// Span `i`'s value at span-local time `x`: its Bezier when weighted, else its cubic.
    #[inline(always)]
    fn span_value(&self, i: usize, x: f64) -> f64 {
        match self.bezier.get(i) {
            // (A branch, not a select: the span's own field is the slow one to wait on.)
            Some(Some(b)) => match self.bezier_parts.get(i) {
                Some(&parts) => {
                    debug_assert_eq!(parts, b.parts_per_second(), "span {i}'s parts follow its Bezier");
                    b.value_met(x, parts)
                }
                None => b.value(x),
            },
            _ => self.spans[i].value(x),
        }
    }

    /// [`span_value`](Self::span_value) for the span a cursor sits on (a weighted span's
    /// data is then in the cache: no prefetch of it).
    #[inline(always)]
    fn resident_span_value(&self, i: usize, x: f64) -> f64 {
        match self.bezier.get(i) {
            Some(Some(b)) => b.value_resident(x),
            _ => self.spans[i].value(x),
        }
    }

    /// Span `i`'s slope at span-local time `x`.
    #[inline(always)]
    fn span_slope(&self, i: usize, x: f64) -> f64 {
        match self.bezier.get(i) {
            Some(Some(b)) => b.slope(x),
            _ => self.spans[i].slope(x),
        }
    }
}

impl KeyRange for Channel {
    type Cursor = Cursor;

    #[inline(always)]
    fn ends(&self) -> Option<Ends> {
        self.ends
    }

    #[inline(always)]
    fn in_range(&self, local: f64, query: Query, cursor: &mut Cursor) -> f64 {
        match query {
            Query::Value => {
                let i = self.find_key_cursor(local, cursor);
                self.value_in_key(i, local)
            }
            Query::Derivative => {
                let i = self.find_key_cursor(local, cursor);
                self.span_slope(i, local - self.times[i])
            }
            Query::ValueLeft => match self.find_key_left_cursor(local, cursor) {
                None => self.keys[0].value,
                Some(i) => {
                    let end = self.times[i + 1];
                    if local == end && self.keys[i].rule_out != TangentRule::Step {
                        self.keys[i + 1].value
                    } else {
                        self.span_value(i, local - self.times[i])
                    }
                }
            },
            Query::DerivativeLeft => match self.find_key_left_cursor(local, cursor) {
                None => self.span_slope(0, 0.0),
                Some(i) => self.span_slope(i, local - self.times[i]),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn channel_and_cursor_are_send_and_sync() {
        assert_send_sync::<Channel>();
        assert_send_sync::<Cursor>();
    }
}
