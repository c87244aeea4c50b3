//! The compiled playback form of a clip: read-only, compact, fast to sample.
//!
//! [`CompiledClip::compile`] is the only way in. It lays every channel's spans out as
//! one shared table of span records: start and end time (`f64`) and `f32` Hermite
//! coefficients (end values and scaled slopes) in span-local time (a record per span
//! rather than separate arrays, because a look-up gathers one span per channel). The constant and linear ends
//! are spans too (from `-inf` and to `+inf`), so a channel never leaves its table
//! unless it cycles. Each instance owns a [`CompiledContext`]: one `u32` span index per
//! channel, 4 bytes, so a thousand instances of a 72-channel clip keep their state in
//! L2. A frame checks each channel's span, re-seats the few that moved on (next span,
//! then a bisection), and evaluates; the table is shared and stays hot in cache.
//!
//! The time mapping stays `f64`: cycled, offset and mirrored copies go through the same
//! [`locate`] as every channel kind, then the span found is evaluated at its span-local
//! time. Only the span-local time and the coefficients are `f32`. Results are within
//! `1e-5` relative plus `1e-6` absolute of the `f64` channels (a property test checks it).
//!
//! ```
//! use animcurve::{Channel, Clip, Key, Extrapolation::Cycle, compiled::CompiledClip};
//! let mut clip = Clip::new((0.0, 1.0));
//! clip.push("x", Channel::from_keys([Key::new(0.0, 0.0), Key::new(0.5, 1.0), Key::new(1.0, 0.0)])
//!     .unwrap().with_extrapolation(Cycle, Cycle)).unwrap();
//! let compiled = CompiledClip::compile(&clip);
//! let mut ctx = compiled.context();
//! let mut pose = vec![0.0f32; compiled.len()];
//! compiled.sample(&mut ctx, 10.25, &mut pose);
//! assert!((pose[0] as f64 - clip.channels()[0].evaluate(10.25)).abs() < 1e-6);
//! ```

use crate::channel::Span;
use crate::clip::{AnyChannel, Clip};
use crate::expression::ExpressionChannel;
use crate::extrapolation::{locate, Ends, Extrapolation, Located, Query};
use crate::raw::{Interpolation, RawChannel};

/// One channel's place in the shared span table.
#[derive(Clone, Debug)]
struct Track {
    /// First span of this track (the "before" span), and one past its last ("after").
    first: u32,
    end: u32,
    /// The first span also holds every time below its start (a constant or linear
    /// before side, or an empty channel).
    open_before: bool,
    ends: Option<Ends>,
    before: Extrapolation,
    after: Extrapolation,
    /// Formulas are evaluated exactly each frame rather than tabulated.
    formula: Option<ExpressionChannel>,
}

/// One span of the shared table, valid on `[start, stop)`, in Hermite form: end values
/// `p0`, `p1` and end slopes scaled by the span length `m0`, `m1`, evaluated at
/// `u = (t - start) / D`. The Hermite form keeps the `f32` numbers the size of the data
/// (power-basis coefficients can be far larger than the values they produce, and their
/// rounding shows near zero). A line (`inv_d == 0`) is `p0 + (t - start) m0`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
struct SpanRecord {
    start: f64,
    stop: f64,
    inv_d: f64,
    p0: f32,
    p1: f32,
    m0: f32,
    m1: f32,
}

impl SpanRecord {
    fn from_span(start: f64, stop: f64, s: &Span) -> SpanRecord {
        let d = stop - start;
        if d > 0.0 && d.is_finite() {
            // Back from the folded power form to the Hermite form (exact up to rounding).
            let p1 = s.value(d);
            let v1 = s.slope(d);
            SpanRecord {
                start,
                stop,
                inv_d: 1.0 / d,
                p0: s.d as f32,
                p1: p1 as f32,
                m0: (s.c * d) as f32,
                m1: (v1 * d) as f32,
            }
        } else {
            SpanRecord {
                start,
                stop,
                inv_d: 0.0,
                p0: s.d as f32,
                p1: s.d as f32,
                m0: s.c as f32,
                m1: 0.0,
            }
        }
    }

    /// The value in f64 from the f32 numbers (the loop is a scalar gather; f64 costs nothing).
    #[inline(always)]
    fn value(&self, t: f64) -> f32 {
        let x = t - self.start;
        let (p0, p1, m0, m1) = (self.p0 as f64, self.p1 as f64, self.m0 as f64, self.m1 as f64);
        if self.inv_d == 0.0 {
            return (p0 + x * m0) as f32;
        }
        let u = x * self.inv_d;
        let (u2, u3) = (u * u, u * u * u);
        ((2.0 * u3 - 3.0 * u2 + 1.0) * p0 + (u3 - 2.0 * u2 + u) * m0 + (-2.0 * u3 + 3.0 * u2) * p1 + (u3 - u2) * m1)
            as f32
    }
}

/// A clip compiled for playback. Build it with [`CompiledClip::compile`].
#[derive(Clone, Debug)]
pub struct CompiledClip {
    range: (f64, f64),
    tracks: Vec<Track>,
    spans: Vec<SpanRecord>,
}

/// One instance's playback state for a [`CompiledClip`]: the span each channel is on.
/// The clip itself stays shared and read-only.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CompiledContext {
    span: Vec<u32>,
}

impl CompiledContext {
    /// Bytes this context holds for its channels.
    pub fn bytes(&self) -> usize {
        4 * self.span.len()
    }
}

fn raw_spans(raw: &RawChannel) -> (Vec<f64>, Vec<Span>) {
    let v = raw.values();
    let n = v.len();
    let times: Vec<f64> = (0..n).map(|i| raw.sample_time(i)).collect();
    let slope = |i: usize| raw.sample_slope(i) * raw.rate();
    let mut spans = Vec::with_capacity(n);
    for i in 0..n {
        let span = if i + 1 == n {
            Span::constant(v[i])
        } else {
            let dt = times[i + 1] - times[i];
            match raw.interpolation() {
                Interpolation::Step => Span::constant(v[i]),
                Interpolation::Linear => Span {
                    a: 0.0,
                    b: 0.0,
                    c: (v[i + 1] - v[i]) / dt,
                    d: v[i],
                },
                Interpolation::Smooth => {
                    let k0 = crate::Key::fixed(times[i], v[i], slope(i), slope(i));
                    let k1 = crate::Key::fixed(times[i + 1], v[i + 1], slope(i + 1), slope(i + 1));
                    Span::hermite(&k0, &k1)
                }
            }
        };
        spans.push(span);
    }
    (times, spans)
}

impl CompiledClip {
    /// Compile a clip: the only way to the playback form.
    pub fn compile(clip: &Clip) -> CompiledClip {
        let mut out = CompiledClip {
            range: clip.range(),
            tracks: Vec::new(),
            spans: Vec::new(),
        };
        for ch in clip.channels() {
            let (before, after) = ch.extrapolation();
            let (times, spans, ends, formula): (Vec<f64>, Vec<Span>, Option<Ends>, Option<ExpressionChannel>) = match ch
            {
                AnyChannel::Keyframe(k) => (
                    k.keys().iter().map(|k| k.time).collect(),
                    k.spans().to_vec(),
                    k.ends(),
                    None,
                ),
                AnyChannel::Raw(r) => {
                    let (t, s) = raw_spans(r);
                    (t, s, crate::extrapolation::KeyRange::ends(r), None)
                }
                AnyChannel::Expression(e) => (Vec::new(), Vec::new(), None, Some(e.clone())),
                AnyChannel::Compressed(c) => {
                    // Decoded once into linear spans: the compiled form is for playback speed.
                    let (start, period) = c.timing();
                    let values = (0..c.len()).map(|i| c.sample_value(i)).collect();
                    match RawChannel::with_period(start, period, values, Interpolation::Linear) {
                        Ok(r) => {
                            let (t, s) = raw_spans(&r);
                            (t, s, crate::extrapolation::KeyRange::ends(&r), None)
                        }
                        Err(_) => (Vec::new(), Vec::new(), None, None),
                    }
                }
            };
            let first = out.spans.len() as u32;
            let cycles = |mode: Extrapolation| {
                matches!(
                    mode,
                    Extrapolation::Cycle | Extrapolation::CycleOffset | Extrapolation::Bounce
                ) && ends.is_some_and(|e| e.t1 > e.t0)
            };
            let line = |slope: f64, mode: Extrapolation| if mode == Extrapolation::Linear { slope } else { 0.0 };
            if let Some(e) = &ends {
                // The before side: a line in t - T0 holding below T0 (empty when it cycles).
                out.push_span(
                    e.t0,
                    e.t0,
                    Span {
                        a: 0.0,
                        b: 0.0,
                        c: line(e.slope_before, before),
                        d: e.p0,
                    },
                );
                for (i, s) in spans.iter().enumerate() {
                    // The last key's own span is empty: T1 belongs to the after span.
                    out.push_span(times[i], times.get(i + 1).copied().unwrap_or(times[i]), *s);
                }
                // The after side from T1 on; a cycling side keeps only T1 itself (P1).
                let hi = if cycles(after) { e.t1.next_up() } else { f64::INFINITY };
                out.push_span(
                    e.t1,
                    hi,
                    Span {
                        a: 0.0,
                        b: 0.0,
                        c: line(e.slope_after, after),
                        d: e.p1,
                    },
                );
            } else if formula.is_none() {
                out.push_span(0.0, f64::INFINITY, Span::constant(0.0));
            } else {
                // A span that never holds, so a formula always takes the exact path.
                out.push_span(f64::INFINITY, f64::NEG_INFINITY, Span::constant(0.0));
            }
            let end = out.spans.len() as u32;
            let open_before = formula.is_none() && !cycles(before);
            out.tracks.push(Track {
                first,
                end,
                open_before,
                ends,
                before,
                after,
                formula,
            });
        }
        out
    }

    /// Store a span valid on `[start, stop)` whose polynomial is in `x = t - start`.
    fn push_span(&mut self, start: f64, stop: f64, s: Span) {
        self.spans.push(SpanRecord::from_span(start, stop, &s));
    }

    /// Number of channels.
    pub fn len(&self) -> usize {
        self.tracks.len()
    }

    /// True without channels.
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    /// The clip's play range.
    pub fn range(&self) -> (f64, f64) {
        self.range
    }

    /// Bytes of the shared tables (span times and `f32` coefficients) and per-track facts.
    pub fn bytes(&self) -> usize {
        self.spans.len() * std::mem::size_of::<SpanRecord>() + self.tracks.len() * std::mem::size_of::<Track>()
    }

    /// A fresh per-instance context.
    pub fn context(&self) -> CompiledContext {
        CompiledContext {
            span: self.tracks.iter().map(|t| t.first).collect(),
        }
    }

    /// Is `t` inside span `s`'s validity? The first span may also hold everything below it.
    #[inline(always)]
    fn holds(&self, track: &Track, s: usize, t: f64) -> bool {
        let r = &self.spans[s];
        (t >= r.start || (track.open_before && s == track.first as usize)) && t < r.stop
    }

    /// Fill `pose` (one `f32` per channel) for clip time `t`, using and updating `ctx`.
    ///
    /// A context made for another compiled clip is replaced, never misread.
    pub fn sample(&self, ctx: &mut CompiledContext, t: f64, pose: &mut [f32]) {
        if ctx.span.len() != self.tracks.len() {
            *ctx = self.context();
        }
        if !t.is_finite() {
            for (track, out) in self.tracks.iter().zip(pose.iter_mut()) {
                *out = self.mapped(track, t) as f32;
            }
            return;
        }
        for ((track, cur), out) in self.tracks.iter().zip(ctx.span.iter_mut()).zip(pose.iter_mut()) {
            // The hot case: the channel is still on its span (one record, one cache line).
            if let Some(r) = self.spans.get(*cur as usize) {
                if t >= r.start && t < r.stop {
                    *out = r.value(t);
                    continue;
                }
            }
            *out = self.reseat(track, cur, t);
        }
    }

    /// A channel moved on: the next span (sequential playback), else a bisection over the
    /// track, else the mapped path (cycled copies, formulas).
    #[inline(never)]
    fn reseat(&self, track: &Track, cur: &mut u32, t: f64) -> f32 {
        let s = *cur as usize;
        if self.holds(track, s, t) {
            return self.spans[s].value(t);
        }
        let found = if s + 1 < track.end as usize && self.holds(track, s + 1, t) {
            Some(s + 1)
        } else {
            self.seat(track, t)
        };
        match found {
            Some(s) => {
                *cur = s as u32;
                self.spans[s].value(t)
            }
            None => self.mapped(track, t) as f32,
        }
    }

    /// Fill one pose per instance: `poses` holds `times.len()` rows of `len()` values.
    pub fn sample_many(&self, contexts: &mut [CompiledContext], times: &[f64], poses: &mut [f32]) {
        let n = self.len();
        if n == 0 {
            return;
        }
        for ((ctx, &t), pose) in contexts.iter_mut().zip(times).zip(poses.chunks_exact_mut(n)) {
            self.sample(ctx, t, pose);
        }
    }

    /// The span of `track` holding `t`, or `None` when `t` lies in a cycled copy (or is NaN).
    fn seat(&self, track: &Track, t: f64) -> Option<usize> {
        if track.formula.is_some() || t.is_nan() {
            return None;
        }
        let (first, end) = (track.first as usize, track.end as usize);
        // Spans are sorted by start; the last whose start is at or before t.
        let i = first + self.spans[first..end].partition_point(|r| r.start <= t);
        let candidate = i.saturating_sub(1).max(first);
        (self.holds(track, candidate, t))
            .then_some(candidate)
            .or_else(|| self.holds(track, first, t).then_some(first))
    }

    /// The value through the time mapping: cycled copies, formulas, NaN.
    fn mapped(&self, track: &Track, t: f64) -> f64 {
        if let Some(f) = &track.formula {
            return f.evaluate(t);
        }
        match locate(track.ends.as_ref(), track.before, track.after, t, Query::Value) {
            Located::Range {
                local, query, offset, ..
            } => {
                let (first, end) = (track.first as usize + 1, track.end as usize - 1);
                let keys = &self.spans[first..end];
                let count = if query == Query::ValueLeft {
                    keys.partition_point(|r| r.start < local)
                } else {
                    keys.partition_point(|r| r.start <= local)
                };
                let r = &self.spans[first + count.saturating_sub(1)];
                let v = if local == r.start { r.p0 } else { r.value(local) };
                v as f64 + offset
            }
            other => other.value_without_channel(t).unwrap_or(f64::NAN),
        }
    }
}
