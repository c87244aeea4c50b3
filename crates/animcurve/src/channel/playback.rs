//! Sequential playback with a cursor: one sample at a time ([`Channel::evaluate_with`])
//! and many ([`Channel::evaluate_many_with`]). Inside the cursor's span the cubic is
//! evaluated at once; inside the cursor's cycled copy the local time comes from the
//! copy's remembered frame ([`FrameMemo`]) where the channel's stamp vouches for it, else
//! from the copy ([`CopyCache`]) without a division; anything else goes through the
//! extrapolation contract.
//! Every path gives the numbers `evaluate` gives, bit for bit.
//!
//! [`FrameMemo`]: crate::extrapolation::FrameMemo

use super::bezier::values_resident;
use super::search::keys_after;
use super::{Channel, Cursor, Span};
use crate::extrapolation::{CopyCache, CopyPlace, KeyRange, Query};

/// What a cursor's frame memo makes of a time in its copy.
enum Remembered {
    /// The value: the local time is inside a span beside the cursor's.
    Value(f64),
    /// The local time (the copy's, bit for bit): the span is to be searched for.
    Local(f64),
    /// Not known from the memo.
    Miss,
}

impl Channel {
    /// The value at `t`, using and updating the caller's cursor (fast for sequential times).
    ///
    /// The hot case, `t` inside the cursor's span or the next, skips the extrapolation
    /// decision: a span `[t_i, t_{i+1})` with `i + 1 < len` lies inside the key range.
    /// Only that case is inlined into the caller (a few compares and the span's cubic, so
    /// a caller's loop keeps it inline); a cursor in a cycled copy, or a time elsewhere,
    /// takes one call ([`evaluate_beyond_spans`](Self::evaluate_beyond_spans)). (Measured:
    /// left to the compiler, the whole function was not inlined into the benchmark's loop,
    /// and a Hermite sample in steady play paid a call: 4.6 ns against 2.8.)
    #[inline(always)]
    pub fn evaluate_with(&self, t: f64, cursor: &mut Cursor) -> f64 {
        let c = cursor.key as usize;
        if !cursor.copy.is_set() && keys_after(c, 1, self.keys.len()) {
            let (start, end) = (self.times[c], self.times[c + 1]);
            if start <= t && t < end {
                let x = t - start;
                let s = &self.spans[c];
                return if x == 0.0 { s.d } else { self.resident_span_value(c, x) };
            }
            // Sequential play moves on to the next span.
            if keys_after(c, 2, self.keys.len()) && end <= t && t < self.times[c + 2] {
                cursor.key += 1;
                let x = t - end;
                let s = &self.spans[c + 1];
                return if x == 0.0 { s.d } else { self.span_value(c + 1, x) };
            }
        }
        self.evaluate_beyond_spans(t, cursor)
    }

    /// [`evaluate_with`](Self::evaluate_with) where `t` is in neither the cursor's span nor
    /// the next, or the cursor is in a cycled copy.
    #[inline(never)]
    fn evaluate_beyond_spans(&self, t: f64, cursor: &mut Cursor) -> f64 {
        // A cursor in a cycled copy stays there for a while: its copy first (by the
        // frame it remembers when it can).
        if cursor.copy.is_set() {
            return match self.remembered_copy_value(t, cursor) {
                Remembered::Value(v) => v,
                Remembered::Local(local) => self.value_in_remembered_copy(local, cursor),
                Remembered::Miss => self.evaluate_off_span(t, cursor),
            };
        }
        self.evaluate_off_span(t, cursor)
    }

    /// [`evaluate_with`](Self::evaluate_with) for a time outside the cursor's span: in
    /// the cursor's cycled copy without a division, else through the extrapolation
    /// contract (which refills the copy).
    #[inline]
    fn evaluate_off_span(&self, t: f64, cursor: &mut Cursor) -> f64 {
        if let Some(e) = &self.ends {
            if let Some(place) = cursor.copy.place(e, self.before, self.after, t) {
                return self.copy_value(place, cursor);
            }
        }
        self.evaluate_refilling(t, cursor)
    }

    /// Through the extrapolation contract, then remember the copy `t` is in.
    #[inline(never)]
    fn evaluate_refilling(&self, t: f64, cursor: &mut Cursor) -> f64 {
        let v = self.sample(t, Query::Value, cursor);
        if let Some(e) = &self.ends {
            if e.t1 > e.t0 {
                cursor
                    .copy
                    .fill(e, self.before, self.after, t, &self.frame_stamp, &mut cursor.frame);
            } else {
                // (A range of no length, a channel of one key: no copies to remember.)
                cursor.copy = CopyCache::default();
            }
        }
        v
    }

    /// A time in the cursor's copy by the frame it remembers: its value when its local
    /// time is strictly inside the cursor's span or one beside it and the channel's stamp
    /// lets that span play at once, else the local time when it is strictly inside the
    /// stretch of keys the stamp covers (the only places where the memo's local time is
    /// known to be [`place`](crate::extrapolation::CopyCache::place)'s; see
    /// [`FrameMemo`]), else a miss. What [`copy_value`](Self::copy_value) gives, without
    /// finding the copy.
    #[inline(always)]
    fn remembered_copy_value(&self, t: f64, cursor: &mut Cursor) -> Remembered {
        let stamp = &self.frame_stamp;
        let Some(local) = cursor.frame.local(stamp, t) else {
            return Remembered::Miss;
        };
        // The span beside the cursor's that `local` is in, picked without a branch (a
        // branch on it would miss at every key crossed, and wait for `local` to know),
        // then checked: one the stamp plays, and `local` strictly inside it (which
        // implies the stretch's test). (`c + 1` has no overflow where `usize` is wider
        // than the key: then in bounds means `c` is too, and only one test is made.)
        let c = cursor.key as usize;
        if let Some(&after) = c.checked_add(1).and_then(|n| self.times.get(n)) {
            let before = self.times[c];
            let span = c
                .wrapping_add((local >= after) as usize)
                .wrapping_sub((local <= before) as usize);
            if stamp.plays_span(span) {
                // (One range, one test of its end; `span` may have wrapped below 0, and then
                // the range is empty.)
                let ends = self.times.get(span..span.wrapping_add(2));
                if let Some(&[start, end]) = ends {
                    if start < local && local < end {
                        cursor.key = span as u32;
                        // (Strictly inside: `x` is not 0. A weighted span goes the way
                        // of one met anew, its parts per second from the channel's
                        // array and its guide asked for at once: it may be the span
                        // beside the cursor's, not yet in the cache; with the span's own
                        // fields waited on first, stepping over keys through copies
                        // read 2-3 % slower.)
                        let v = self.span_value(span, local - start);
                        return Remembered::Value(cursor.frame.with_offset(v));
                    }
                }
            }
        }
        if stamp.covers(&self.times, local) {
            Remembered::Local(local)
        } else {
            Remembered::Miss
        }
    }

    /// The value at a local time of the cursor's remembered copy (one its frame memo
    /// vouches for) found by a search: what [`copy_value`](Self::copy_value) gives there.
    /// Out of line, so nothing is kept across its calls in `evaluate_with`.
    #[inline(never)]
    fn value_in_remembered_copy(&self, local: f64, cursor: &mut Cursor) -> f64 {
        let v = self.local_value(local, cursor.frame.mirrored(), cursor);
        cursor.frame.with_offset(v)
    }

    /// The value (or left limit) at a time inside the key range, by the cursor's search.
    #[inline(always)]
    fn local_value(&self, local: f64, left_limit: bool, cursor: &mut Cursor) -> f64 {
        let query = if left_limit { Query::ValueLeft } else { Query::Value };
        self.in_range(local, query, cursor)
    }

    /// The value at a place in a cycled copy: what `evaluate_extrapolated` does with it.
    #[inline(always)]
    fn copy_value(&self, place: CopyPlace, cursor: &mut Cursor) -> f64 {
        let local = place.local;
        let v = if let Some(c) = self.span_holding(cursor, local, place.mirrored) {
            let x = local - self.times[c];
            if x == 0.0 {
                self.spans[c].d
            } else {
                self.span_value(c, x)
            }
        } else {
            self.local_value(local, place.mirrored, cursor)
        };
        // Not `v + 0.0`, which would turn a key's -0.0 into +0.0.
        if place.offset == 0.0 {
            v
        } else {
            v + place.offset
        }
    }

    /// The values at many times into `out` (which must be as long as `times`), with the
    /// caller's cursor. The same numbers as [`evaluate_with`](Self::evaluate_with)
    /// one at a time, but a run of times inside one span keeps that span in registers,
    /// which is what sequential playback and baking are made of.
    ///
    /// ```
    /// use animcurve::{Channel, Cursor, Key};
    /// let ch = Channel::from_keys([Key::new(0.0, 0.0), Key::new(1.0, 1.0)]).unwrap();
    /// let times = [0.0, 0.25, 0.5, 2.0];
    /// let mut out = [0.0; 4];
    /// ch.evaluate_many_with(&times, &mut out, &mut Cursor::default());
    /// assert_eq!(out, times.map(|t| ch.evaluate(t)));
    /// ```
    pub fn evaluate_many_with(&self, times: &[f64], out: &mut [f64], cursor: &mut Cursor) {
        let n = times.len().min(out.len());
        let (times, out) = (&times[..n], &mut out[..n]);
        let Some(e) = self.ends else {
            return self.in_range_many(times, out, cursor);
        };
        let inside = |t: f64| t >= e.t0 && t <= e.t1;
        // Local times of a run in a copy (a batch's worth: the run's set-up is paid once
        // per copy crossed, not per few dozen samples).
        let mut locals = [0.0f64; 1024];
        let mut i = 0;
        while i < n {
            // A run inside the key range.
            let run = times[i..].iter().take_while(|&&t| inside(t)).count();
            if run > 0 {
                self.in_range_many(&times[i..i + run], &mut out[i..i + run], cursor);
                i += run;
                continue;
            }
            // A run inside the cursor's copy: its local times, then the in-range run over
            // them (the mirrored run in a mirrored copy, which asks for left limits), then
            // the copy's offset (the same numbers as one at a time).
            let end = n.min(i + locals.len());
            let (m, copy) = cursor
                .copy
                .locals(&e, self.before, self.after, &times[i..end], &mut locals);
            if m == 0 {
                out[i] = self.evaluate_off_span(times[i], cursor);
                i += 1;
                continue;
            }
            let values = &mut out[i..i + m];
            if copy.mirrored {
                self.mirrored_many(&locals[..m], values, cursor);
            } else {
                self.in_range_many(&locals[..m], values, cursor);
            }
            if copy.offset != 0.0 {
                for v in values.iter_mut() {
                    *v += copy.offset;
                }
            }
            i += m;
        }
    }

    /// The cursor's span if it holds `t`, else the one beside it on `t`'s side if that one
    /// does (a copy played forwards, backwards, or mirrored, where local time runs back),
    /// the cursor moved there; `None` (the cursor as it was) for any other time. A span
    /// holds `[t_k, t_k+1)`, or `(t_k, t_k+1)` for left limits (a mirrored copy's: strictly
    /// inside a span a left limit is the value: [`holds_time`]).
    #[inline(always)]
    fn span_holding(&self, cursor: &mut Cursor, t: f64, left_limits: bool) -> Option<usize> {
        let holds = |k: usize| {
            // (No span holds anything for a `k` past the last, or wrapped below 0.)
            let ends = self.times.get(k..k.wrapping_add(2));
            matches!(ends, Some(&[start, end]) if holds_time((start, end), t, left_limits))
        };
        let c = cursor.key as usize;
        if holds(c) {
            return Some(c);
        }
        let beside = match self.times.get(c) {
            Some(&start) if t < start => c.wrapping_sub(1),
            // (Wrapping: a cold cursor's key is u32::MAX, whose next wraps where `usize`
            // is 32 bits; span 0 is then only checked, as any other.)
            _ => c.wrapping_add(1),
        };
        holds(beside).then(|| {
            cursor.key = beside as u32;
            beside
        })
    }

    /// The values at times inside the key range (any time works; those outside go
    /// through the extrapolation contract one by one).
    fn in_range_many(&self, times: &[f64], out: &mut [f64], cursor: &mut Cursor) {
        self.runs_many::<false>(times, out, cursor)
    }

    /// The left limits at local times of a mirrored copy (any local time in the key
    /// range works), without the copy's offset.
    fn mirrored_many(&self, locals: &[f64], out: &mut [f64], cursor: &mut Cursor) {
        self.runs_many::<true>(locals, out, cursor)
    }

    /// Values (or, `MIRRORED`, left limits) at many times, span by span: a run of times
    /// in the cursor's span, or the one beside it (a key crossed is no search, played
    /// either way), is one [`horner_run`] (a weighted span's solves four at a time:
    /// [`values_resident`]); anything else goes one at a time through the contract. A left
    /// limit strictly inside a span is the value, so the mirrored runs keep off the spans'
    /// keys (whose left limit is the span before's end).
    fn runs_many<const MIRRORED: bool>(&self, times: &[f64], out: &mut [f64], cursor: &mut Cursor) {
        if self.bezier.is_empty() {
            self.runs::<MIRRORED>(times, out, cursor)
        } else {
            weighted_runs::<MIRRORED>(self, times, out, cursor)
        }
    }

    /// [`runs_many`](Self::runs_many)'s work, inlined into its callers (one of them
    /// compiled for AVX2 and FMA: [`weighted_runs`]).
    #[inline(always)]
    fn runs<const MIRRORED: bool>(&self, times: &[f64], out: &mut [f64], cursor: &mut Cursor) {
        let n = times.len().min(out.len());
        let mut i = 0;
        while i < n {
            let t = times[i];
            let Some(c) = self.span_holding(cursor, t, MIRRORED) else {
                // Inside the range what the contract does there, without its call.
                let inside = matches!(self.ends, Some(e) if t > e.t0 && t < e.t1);
                out[i] = if MIRRORED || inside {
                    self.local_value(t, MIRRORED, cursor)
                } else {
                    self.sample(t, Query::Value, cursor)
                };
                i += 1;
                continue;
            };
            let (start, end) = (self.times[c], self.times[c + 1]);
            if let Some(Some(span)) = self.bezier.get(c) {
                // A weighted span: the run of times it holds, solved four at a time.
                let run = times[i..n]
                    .iter()
                    .take_while(|&&t| holds_time((start, end), t, MIRRORED))
                    .count();
                let key = (start, self.spans[c].d);
                values_resident(span, key, &times[i..i + run], &mut out[i..i + run]);
                i += run;
            } else {
                // (`next_up` for left limits: the first time after the key, so the run
                // stops before it.)
                let first = if MIRRORED { start.next_up() } else { start };
                i += horner_run(&self.spans[c], start, (first, end), &times[i..n], &mut out[i..n]);
            }
        }
    }
}

/// Whether a span from `start` to `end` holds `t`: `[start, end)`, or `(start, end)` for
/// left limits.
#[inline(always)]
fn holds_time((start, end): (f64, f64), t: f64, left_limits: bool) -> bool {
    (if left_limits { start < t } else { start <= t }) && t < end
}

/// A weighted channel's runs ([`Channel::runs_many`]) compiled whole for AVX2 and FMA as
/// well as the baseline: a weighted span's run is solved inline ([`values_resident`]), not
/// through a dispatched call for each run of a few times, its constants set up once.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn weighted_runs<const MIRRORED: bool>(channel: &Channel, times: &[f64], out: &mut [f64], cursor: &mut Cursor) {
    channel.runs::<MIRRORED>(times, out, cursor)
}

/// Branch-free Horner over a run of times inside one span, compiled for AVX2 as well as
/// the baseline (picked at run time). Multiplies and adds stay separate (Rust never
/// fuses them), so every build gives the same bits. A time on the key gives the key's
/// value exactly.
/// Evaluate the leading `times` that lie in `[first, end)` with span `s` (which starts at
/// `start`; `first` is `start`, or the time after it for a mirrored copy's left limits);
/// returns how many.
/// Eight at a time the range check is one vector compare (non-short-circuit `&`) and the
/// cubic is vectorized; the arithmetic is [`Span::value`]'s, so results are bit-identical
/// to one-at-a-time evaluation (Rust never contracts `a * b + c` into a fused multiply-add).
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
fn horner_run(s: &Span, start: f64, (first, end): (f64, f64), times: &[f64], out: &mut [f64]) -> usize {
    const LANES: usize = 8;
    let n = times.len().min(out.len());
    let mut i = 0;
    while i + LANES <= n {
        let t: &[f64; LANES] = times[i..i + LANES].try_into().expect("LANES times");
        let inside = t.iter().fold(true, |acc, &t| acc & (first <= t) & (t < end));
        if !inside {
            break;
        }
        let o: &mut [f64; LANES] = (&mut out[i..i + LANES]).try_into().expect("LANES values");
        for k in 0..LANES {
            let x = t[k] - start;
            // At a key (x == 0) the key's value bit for bit, so -0.0 stays -0.0; written as a
            // mask, not a branch, so the eight lanes stay vectorized.
            let at_key = ((x == 0.0) as u64).wrapping_neg();
            o[k] = f64::from_bits((s.d.to_bits() & at_key) | (s.value(x).to_bits() & !at_key));
        }
        i += LANES;
    }
    while i < n && first <= times[i] && times[i] < end {
        let x = times[i] - start;
        let v = s.value(x);
        out[i] = if x == 0.0 { s.d } else { v };
        i += 1;
    }
    i
}
