//! Any kind of scalar channel a clip holds, and what every kind shares: the value at a
//! time, the key range, the extrapolation and the breakpoints of its copies.

use crate::channel::{Channel, Cursor};
use crate::expression::ExpressionChannel;
use crate::extrapolation::{Extrapolation, Query};
use crate::raw::RawChannel;

/// Any kind of channel a clip can hold. All kinds share the extrapolation mapping.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyChannel {
    /// Keys with tangents and cubic spans.
    Keyframe(Channel),
    /// Samples at a fixed rate.
    Raw(RawChannel),
    /// A formula of time.
    Expression(ExpressionChannel),
    /// Samples stored compressed under a tolerance.
    Compressed(crate::compress::CompressedChannel),
}

/// A key edit or a key query on a channel that has no keys (raw, expression, compressed).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("this channel is {kind}; only keyframe channels have keys{}", if *.editing { " to edit" } else { "" })]
pub struct NotKeyframe {
    /// The channel's kind ([`AnyChannel::kind`]).
    pub kind: &'static str,
    /// Whether an edit was asked for (else a read of the keys).
    pub editing: bool,
}

impl AnyChannel {
    /// Any [`Query`] at `t`; `cursor` speeds up keyframe channels and is ignored by the others.
    #[inline]
    pub fn sample(&self, t: f64, query: Query, cursor: &mut Cursor) -> f64 {
        match self {
            AnyChannel::Keyframe(c) if query == Query::Value => c.evaluate_with(t, cursor),
            other => other.sample_other(t, query, cursor),
        }
    }

    /// [`sample`](Self::sample) but for a keyframe channel's value, out of line, so what
    /// play asks for inlines alone into its callers (measured: `ac_channel_sample` in
    /// steady play 5.0 ns, against 5.6-5.9 with this special case in the C crate and 8.3
    /// with neither; the clip bench's 1000 players 13.2 ms a frame set against 17.0).
    #[inline(never)]
    fn sample_other(&self, t: f64, query: Query, cursor: &mut Cursor) -> f64 {
        match self {
            AnyChannel::Keyframe(c) => c.sample(t, query, cursor),
            AnyChannel::Raw(r) => r.sample(t, query),
            AnyChannel::Expression(e) => e.sample(t, query),
            AnyChannel::Compressed(c) => c.sample(t, query),
        }
    }

    /// `query` at every time of `times` into `out` (as many as both hold), moving
    /// `cursor`: a keyframe channel's values through its batch
    /// ([`Channel::evaluate_many_with`]), anything else a sample at a time. The same
    /// numbers as [`sample`](Self::sample) time by time.
    pub fn sample_many(&self, times: &[f64], query: Query, out: &mut [f64], cursor: &mut Cursor) {
        match (self, query) {
            (AnyChannel::Keyframe(c), Query::Value) => c.evaluate_many_with(times, out, cursor),
            (channel, query) => {
                for (o, &t) in out.iter_mut().zip(times) {
                    *o = channel.sample(t, query, cursor);
                }
            }
        }
    }

    /// The value at `t`.
    pub fn evaluate(&self, t: f64) -> f64 {
        self.sample_once(t, Query::Value)
    }

    /// Any [`Query`] at `t` without a cursor, for one-off queries: a keyframe channel
    /// finds the span through its time grid (a fresh cursor would try the first span,
    /// then search: measured 3x slower at random times). The same numbers as
    /// [`sample`](Self::sample) with any cursor.
    pub fn sample_once(&self, t: f64, query: Query) -> f64 {
        match self {
            AnyChannel::Keyframe(c) => match query {
                Query::Value => c.evaluate(t),
                Query::ValueLeft => c.evaluate_left(t),
                Query::Derivative => c.derivative(t),
                Query::DerivativeLeft => c.derivative_left(t),
            },
            other => other.sample(t, query, &mut Cursor::default()),
        }
    }

    /// The keyframe channel, for reading its keys.
    pub fn keyframe(&self) -> Result<&Channel, NotKeyframe> {
        self.as_keyframe().ok_or(NotKeyframe {
            kind: self.kind(),
            editing: false,
        })
    }

    /// The keyframe channel, for an edit.
    pub fn keyframe_mut(&mut self) -> Result<&mut Channel, NotKeyframe> {
        let kind = self.kind();
        match self {
            AnyChannel::Keyframe(c) => Ok(c),
            _ => Err(NotKeyframe { kind, editing: true }),
        }
    }

    /// The first and last key (or sample, or domain end) time, if any.
    pub fn key_range(&self) -> Option<(f64, f64)> {
        match self {
            AnyChannel::Keyframe(c) => c.key_range(),
            AnyChannel::Raw(r) => (!r.is_empty()).then(|| (r.start(), r.end_time())),
            AnyChannel::Expression(e) => e.domain(),
            AnyChannel::Compressed(c) => {
                (!c.is_empty()).then(|| (c.timing().0, c.timing().0 + (c.len() - 1) as f64 * c.timing().1))
            }
        }
    }

    /// Extrapolation before and after.
    pub fn extrapolation(&self) -> (Extrapolation, Extrapolation) {
        match self {
            AnyChannel::Keyframe(c) => (c.before(), c.after()),
            AnyChannel::Raw(r) => r.extrapolation(),
            AnyChannel::Expression(e) => e.extrapolation(),
            AnyChannel::Compressed(c) => c.extrapolation(),
        }
    }

    /// "keyframe", "raw" or "expression".
    pub fn kind(&self) -> &'static str {
        match self {
            AnyChannel::Keyframe(_) => "keyframe",
            AnyChannel::Raw(_) => "raw",
            AnyChannel::Expression(_) => "expression",
            AnyChannel::Compressed(_) => "compressed",
        }
    }

    /// Times in `[a, b]` where the curve may bend or jump: its key or sample times, repeated
    /// over every cycled, offset or mirrored copy that reaches into `[a, b]`, sorted. Between
    /// two consecutive breakpoints the channel is one smooth piece (for a keyframe channel,
    /// one cubic; an expression has none listed). `None` when there would be more than
    /// `limit`.
    ///
    /// ```
    /// use animcurve::{AnyChannel, Channel, Key, Extrapolation::Cycle};
    /// let ch: AnyChannel = Channel::from_keys([Key::new(0.0, 0.0), Key::new(0.5, 1.0), Key::new(1.0, 0.0)])
    ///     .unwrap().with_extrapolation(Cycle, Cycle).into();
    /// assert_eq!(ch.breakpoints(0.25, 2.0, 100), Some(vec![0.5, 1.0, 1.5, 2.0]));
    /// assert_eq!(ch.breakpoints(0.0, 1e9, 100), None);
    /// ```
    pub fn breakpoints(&self, a: f64, b: f64, limit: usize) -> Option<Vec<f64>> {
        let count = match self {
            AnyChannel::Keyframe(c) => c.len(),
            AnyChannel::Raw(r) => r.len(),
            AnyChannel::Compressed(c) => c.len(),
            AnyChannel::Expression(_) => 0,
        };
        let at = |i: usize| -> f64 {
            match self {
                AnyChannel::Keyframe(c) => c.keys()[i].time,
                AnyChannel::Raw(r) => r.sample_time(i),
                AnyChannel::Compressed(c) => c.timing().0 + i as f64 * c.timing().1,
                AnyChannel::Expression(_) => f64::NAN,
            }
        };
        breakpoints_of(count, at, self.extrapolation(), a, b, limit)
    }

    /// The keyframe channel, if this is one.
    pub fn as_keyframe(&self) -> Option<&Channel> {
        match self {
            AnyChannel::Keyframe(c) => Some(c),
            _ => None,
        }
    }
}

impl From<Channel> for AnyChannel {
    fn from(c: Channel) -> Self {
        AnyChannel::Keyframe(c)
    }
}
impl From<RawChannel> for AnyChannel {
    fn from(c: RawChannel) -> Self {
        AnyChannel::Raw(c)
    }
}
impl From<crate::compress::CompressedChannel> for AnyChannel {
    fn from(c: crate::compress::CompressedChannel) -> Self {
        AnyChannel::Compressed(c)
    }
}
impl From<ExpressionChannel> for AnyChannel {
    fn from(c: ExpressionChannel) -> Self {
        AnyChannel::Expression(c)
    }
}

/// The breakpoints of a track whose `count` key times are `at(0) <= at(1) <= ...`, played
/// with `extrapolation` (see [`AnyChannel::breakpoints`]): the one piece every kind of
/// track (scalar or rotation) shares.
pub(crate) fn breakpoints_of(
    count: usize,
    at: impl Fn(usize) -> f64,
    extrapolation: (Extrapolation, Extrapolation),
    a: f64,
    b: f64,
    limit: usize,
) -> Option<Vec<f64>> {
    if count == 0 || a.is_nan() || b.is_nan() || a > b {
        return Some(Vec::new());
    }
    let (first, last) = (at(0), at(count - 1));
    let period = last - first;
    let inside = |t: f64| t >= a && t <= b;
    let mut out: Vec<f64> = Vec::new();
    // The key range itself: only the part inside [a, b] (key times are sorted).
    let (mut lo, mut hi) = (0, count);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if at(mid) < a {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    for i in lo..count {
        let t = at(i);
        if t > b {
            break;
        }
        out.push(t);
        if out.len() > limit {
            return None;
        }
    }
    let (before, after) = extrapolation;
    let repeats = |e: Extrapolation| !matches!(e, Extrapolation::Constant | Extrapolation::Linear);
    if period > 0.0 {
        for (mode, dir) in [(before, -1.0), (after, 1.0)] {
            let copies = if dir < 0.0 {
                (first - a) / period
            } else {
                (b - last) / period
            };
            if !repeats(mode) || copies.is_nan() || copies <= 0.0 {
                continue;
            }
            if copies * count as f64 + out.len() as f64 > limit as f64 {
                return None;
            }
            for n in 1..=(copies.ceil() as i64) {
                let shift = dir * n as f64 * period;
                let mirrored = mode == Extrapolation::Bounce && n % 2 == 1;
                for i in 0..count {
                    let local = if mirrored { first + last - at(i) } else { at(i) };
                    let x = local + shift;
                    if inside(x) {
                        out.push(x);
                    }
                }
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    Some(out)
}
