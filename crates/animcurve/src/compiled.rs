//! The compiled playback form of a clip: read-only, compact, fast to sample.
//!
//! [`CompiledClip::compile`] is the only way in. It stores every channel's spans as
//! structure-of-arrays `f32` coefficients in span-local time (`x = t - t_i`), key times
//! in `f64`, and each channel's extrapolation. Each instance owns a [`CompiledContext`]:
//! per channel, the span it is on, the clip-time interval where that span holds, and
//! its coefficients, so a frame is two straight loops over the channels (a staleness
//! check and a Horner evaluation) that the compiler vectorizes.
//!
//! The time mapping stays `f64` (cycles, offsets and mirrored copies go through the same
//! [`locate`] as every channel kind); only the span-local time and the coefficients are
//! `f32`. Results are within `1e-5` relative plus `1e-6` absolute of the `f64` channels.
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

/// One channel's place in the compiled tables.
#[derive(Clone, Debug)]
struct Track {
    /// Key times followed by one `+inf`.
    times: Vec<f64>,
    /// Index of this track's first span in the coefficient tables.
    first_span: usize,
    ends: Option<Ends>,
    before: Extrapolation,
    after: Extrapolation,
    /// Formulas are evaluated exactly each frame rather than tabulated.
    formula: Option<ExpressionChannel>,
}

/// A clip compiled for playback. Build it with [`CompiledClip::compile`].
#[derive(Clone, Debug)]
pub struct CompiledClip {
    range: (f64, f64),
    tracks: Vec<Track>,
    a: Vec<f32>,
    b: Vec<f32>,
    c: Vec<f32>,
    d: Vec<f32>,
}

/// One instance's playback state for a [`CompiledClip`]: per channel the cached span
/// and where in clip time it holds. The clip itself stays shared and read-only.
#[derive(Clone, Debug, Default)]
pub struct CompiledContext {
    lo: Vec<f64>,
    hi: Vec<f64>,
    base: Vec<f64>,
    sign: Vec<f64>,
    a: Vec<f32>,
    b: Vec<f32>,
    c: Vec<f32>,
    d: Vec<f32>,
}

impl CompiledContext {
    /// Bytes this context holds for its channels.
    pub fn bytes(&self) -> usize {
        self.lo.len() * (4 * 8 + 4 * 4)
    }
}

fn raw_spans(raw: &RawChannel) -> (Vec<f64>, Vec<Span>) {
    let v = raw.values();
    let n = v.len();
    let times: Vec<f64> = (0..n).map(|i| raw.sample_time(i)).collect();
    let slope = |i: usize| -> f64 {
        // Catmull-Rom slope per second, as RawChannel's smooth interpolation uses.
        let per_sample = match (i.checked_sub(1), (i + 1 < n).then_some(i + 1)) {
            (Some(p), Some(q)) => 0.5 * (v[q] - v[p]),
            (None, Some(q)) => v[q] - v[i],
            (Some(p), None) => v[i] - v[p],
            (None, None) => 0.0,
        };
        per_sample * raw.rate()
    };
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
            a: Vec::new(),
            b: Vec::new(),
            c: Vec::new(),
            d: Vec::new(),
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
                    let ends = crate::extrapolation::KeyRange::ends(r);
                    (t, s, ends, None)
                }
                AnyChannel::Expression(e) => (Vec::new(), Vec::new(), None, Some(e.clone())),
            };
            let first_span = out.a.len();
            for s in &spans {
                out.a.push(s.a as f32);
                out.b.push(s.b as f32);
                out.c.push(s.c as f32);
                out.d.push(s.d as f32);
            }
            let mut times = times;
            times.push(f64::INFINITY);
            out.tracks.push(Track {
                times,
                first_span,
                ends,
                before,
                after,
                formula,
            });
        }
        out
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

    /// Bytes of the shared tables: `f32` coefficients, `f64` key times, per-track facts.
    pub fn bytes(&self) -> usize {
        let tables = 4 * 4 * self.a.len();
        let times: usize = self.tracks.iter().map(|t| 8 * t.times.len()).sum();
        tables + times + self.tracks.len() * std::mem::size_of::<Track>()
    }

    /// A fresh per-instance context (every channel stale).
    pub fn context(&self) -> CompiledContext {
        let n = self.len();
        CompiledContext {
            lo: vec![f64::NAN; n],
            hi: vec![f64::NAN; n],
            base: vec![0.0; n],
            sign: vec![0.0; n],
            a: vec![0.0; n],
            b: vec![0.0; n],
            c: vec![0.0; n],
            d: vec![0.0; n],
        }
    }

    /// Fill `pose` (one `f32` per channel) for clip time `t`, using and updating `ctx`.
    ///
    /// A context from another compiled clip is resized and refreshed, never misread.
    pub fn sample(&self, ctx: &mut CompiledContext, t: f64, pose: &mut [f32]) {
        let n = self.len().min(pose.len());
        if ctx.lo.len() != self.len() {
            *ctx = self.context();
        }
        if !t.is_finite() {
            for (i, p) in pose.iter_mut().enumerate().take(n) {
                *p = self.exact(i, t) as f32;
            }
            return;
        }
        // Pass 1: which channels left their cached span (a reduction the compiler vectorizes).
        let mut any_stale = false;
        for i in 0..n {
            any_stale |= !(t >= ctx.lo[i] && t < ctx.hi[i]);
        }
        if any_stale {
            for i in 0..n {
                if !(t >= ctx.lo[i] && t < ctx.hi[i]) {
                    self.refresh(ctx, i, t);
                }
            }
        }
        // Pass 2: Horner on every channel, structure of arrays, no branches.
        let (base, sign) = (&ctx.base[..n], &ctx.sign[..n]);
        let (a, b, c, d) = (&ctx.a[..n], &ctx.b[..n], &ctx.c[..n], &ctx.d[..n]);
        for i in 0..n {
            let x = ((t - base[i]) * sign[i]) as f32;
            pose[i] = d[i] + x * (c[i] + x * (b[i] + x * a[i]));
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

    fn span_coefficients(&self, track: &Track, key: usize) -> (f32, f32, f32, f32) {
        let s = track.first_span + key;
        (self.a[s], self.b[s], self.c[s], self.d[s])
    }

    /// The value by the mapping alone (non-finite times, seam points, formulas).
    fn exact(&self, i: usize, t: f64) -> f64 {
        let track = &self.tracks[i];
        if let Some(f) = &track.formula {
            return f.evaluate(t);
        }
        match locate(track.ends.as_ref(), track.before, track.after, t, Query::Value) {
            Located::Fixed(v) => v,
            Located::Line {
                end_time,
                end_value,
                slope,
            } => {
                if slope == 0.0 {
                    end_value
                } else {
                    end_value + slope * (t - end_time)
                }
            }
            Located::Range {
                local, query, offset, ..
            } => {
                let key = find_key(&track.times, local, query == Query::ValueLeft);
                let (a, b, c, d) = self.span_coefficients(track, key);
                let x = (local - track.times[key]) as f32;
                let v = if x == 0.0 { d } else { d + x * (c + x * (b + x * a)) };
                v as f64 + offset
            }
        }
    }

    /// Re-seat channel `i` of `ctx` on the span that holds clip time `t`.
    fn refresh(&self, ctx: &mut CompiledContext, i: usize, t: f64) {
        let track = &self.tracks[i];
        let set = |ctx: &mut CompiledContext, lo: f64, hi: f64, base: f64, sign: f64, abcd: (f32, f32, f32, f32)| {
            ctx.lo[i] = lo;
            ctx.hi[i] = hi;
            ctx.base[i] = base;
            ctx.sign[i] = sign;
            (ctx.a[i], ctx.b[i], ctx.c[i], ctx.d[i]) = abcd;
        };
        // Valid for this instant only: the exact value, held, and stale again next frame.
        let this_frame_only =
            |ctx: &mut CompiledContext, v: f64| set(ctx, f64::NAN, f64::NAN, t, 0.0, (0.0, 0.0, 0.0, v as f32));
        if track.formula.is_some() {
            return this_frame_only(ctx, self.exact(i, t));
        }
        match locate(track.ends.as_ref(), track.before, track.after, t, Query::Value) {
            Located::Fixed(v) => set(
                ctx,
                f64::NEG_INFINITY,
                f64::INFINITY,
                0.0,
                0.0,
                (0.0, 0.0, 0.0, v as f32),
            ),
            Located::Line {
                end_time,
                end_value,
                slope,
            } => {
                let e = track.ends.as_ref();
                let (lo, hi) = match e {
                    Some(e) if end_time == e.t1 && t >= e.t1 => (e.t1.next_up(), f64::INFINITY),
                    _ => (f64::NEG_INFINITY, end_time),
                };
                if t >= lo && t < hi {
                    set(ctx, lo, hi, end_time, 1.0, (0.0, 0.0, slope as f32, end_value as f32));
                } else {
                    this_frame_only(ctx, self.exact(i, t));
                }
            }
            Located::Range {
                local,
                query,
                offset,
                mirrored,
            } => {
                let key = find_key(&track.times, local, query == Query::ValueLeft);
                let (a, b, c, d) = self.span_coefficients(track, key);
                let d = (d as f64 + offset) as f32;
                let (t0, t1) = (
                    track.times[key],
                    track.times[key + 1].min(track.times[track.times.len() - 2]),
                );
                let (lo, hi, base, sign) = if mirrored {
                    let m = t + local; // local = m - t on this copy
                    (m - t1, m - t0, m - t0, -1.0)
                } else {
                    let shift = t - local; // local = t - shift on this copy
                    (t0 + shift, t1 + shift, t0 + shift, 1.0)
                };
                if t >= lo && t < hi {
                    set(ctx, lo, hi, base, sign, (a, b, c, d));
                } else {
                    // A seam point or an end key: exact, and re-seated next frame.
                    this_frame_only(ctx, self.exact(i, t));
                }
            }
        }
    }
}

/// Last key at or before `local` (or strictly before it, for a left approach).
fn find_key(times: &[f64], local: f64, left: bool) -> usize {
    let keys = &times[..times.len() - 1];
    let count = if left {
        keys.partition_point(|&k| k < local)
    } else {
        keys.partition_point(|&k| k <= local)
    };
    count.saturating_sub(1)
}
