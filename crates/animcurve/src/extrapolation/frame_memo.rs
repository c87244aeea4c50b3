//! A cursor's cycled copy kept as the frame its next samples use at once
//! ([`FrameMemo`]), valid for the channel range it was made for ([`FrameStamp`]).

use super::Ends;

/// A memo's kind, in the low bits of its stamp: whether its copy is mirrored.
const MEMO_MIRRORED: u64 = 1;
const MEMO_KIND: u64 = 7;

/// What a channel's range was when a [`FrameMemo`] was made: a number fresh for each
/// range and pair of modes (a clone keeps it), or [`FrameStamp::NONE`] where no memo may
/// be kept; the stretch of key times a memo's local time may be taken in, and the spans
/// whose values it may give at once; and what each kind of memo needs of the range.
/// Channels compare equal whatever their stamps.
#[derive(Clone, Debug)]
pub struct FrameStamp {
    stamp: u64,
    /// Keys `first_key` and `first_key + key_count` are the ends `(a, b)` of the stretch
    /// of key times in which a memo's local time may be taken (see
    /// [`FrameStamp::fresh`]); the stretch's spans may play a memo's local time at once.
    first_key: u32,
    key_count: u32,
}

/// By a memo's kind: a mirrored copy's local time runs as `-R`.
const SIGN: [f64; 8] = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0];

impl PartialEq for FrameStamp {
    fn eq(&self, _: &FrameStamp) -> bool {
        true
    }
}

impl FrameStamp {
    /// No memo: its low bits are set, which no memo's stamp part has.
    pub const NONE: FrameStamp = FrameStamp {
        stamp: u64::MAX,
        first_key: 0,
        key_count: 0,
    };

    /// The stamp for a channel's `ends` and key `times` (whatever its modes: a memo
    /// records what it needs of them, and the channel renews the stamp when they change,
    /// and when its weighted spans do).
    ///
    /// A memo's local time is taken only strictly inside a stretch `(a, b)` of key times
    /// with `b <= T0 + D` and `a >= T1 - D` (for `D = T1 - T0`, rounded): there it implies
    /// a remainder strictly inside `(0, D)` (see [`FrameMemo`]). Those two sums are `T1`
    /// and `T0` when the subtraction is exact; else one may be an ulp inside the range,
    /// and the first or last span is left to [`CopyCache::place`](super::CopyCache::place).
    /// A range of no length, or with no such stretch, keeps no memos.
    pub fn fresh(ends: Option<&Ends>, times: &[f64]) -> FrameStamp {
        use std::sync::atomic::{AtomicU64, Ordering};
        static NEXT: AtomicU64 = AtomicU64::new(1);
        let Some(e) = ends.filter(|e| e.t1 > e.t0) else {
            return FrameStamp::NONE;
        };
        let period = e.t1 - e.t0;
        let (up_limit, down_limit) = (e.t0 + period, e.t1 - period);
        let spans = times.len().saturating_sub(1);
        let first = (0..spans).find(|&j| times[j] >= down_limit).unwrap_or(spans);
        let end = (first..spans)
            .rev()
            .find(|&j| times[j + 1] <= up_limit)
            .map_or(first, |j| j + 1);
        if end <= first {
            return FrameStamp::NONE;
        }
        let (Ok(first_key), Ok(key_count)) = (u32::try_from(first), u32::try_from(end - first)) else {
            return FrameStamp::NONE;
        };
        FrameStamp {
            // (2^61 renewals would wrap it: more than a channel edited every nanosecond
            // for 70 years.)
            stamp: NEXT.fetch_add(1, Ordering::Relaxed) << 3,
            first_key,
            key_count,
        }
    }

    /// Whether a memo's local time may be taken: strictly inside the stretch (`times`
    /// being the channel's key times the stamp was made for).
    #[inline(always)]
    pub fn covers(&self, times: &[f64], local: f64) -> bool {
        let first = self.first_key as usize;
        match (times.get(first), times.get(first + self.key_count as usize)) {
            (Some(&a), Some(&b)) => a < local && local < b,
            _ => false,
        }
    }

    /// Whether a memo's local time strictly inside span `span` may be played there at
    /// once: the span is one of the stretch's (so its keys are within the stretch, and
    /// such a local time is [`covered`](Self::covers)).
    #[inline(always)]
    pub fn plays_span(&self, span: usize) -> bool {
        span.wrapping_sub(self.first_key as usize) < self.key_count as usize
    }
}

/// A cursor's remembered copy as a frame its next samples use at once: the copy's start
/// `q D = hi + lo`, its side, whether it is mirrored, and its offset, for
/// the channel stamped as the memo is ([`FrameStamp`]; any other stamp is a miss).
///
/// With it a time's local time is `T0 + r` or `T1 - r` with `r = (x - hi) - lo`, as
/// [`CopyCache::place`](super::CopyCache::place) computes it, but without `place`'s test
/// that `r` is in `(0, D)`: the caller accepts the local time only strictly inside the
/// stretch `(a, b)` of key times the stamp covers, and that implies the test. Going up,
/// `T0 + r > a >= T0` needs `r > 0`, and `T0 + r < b <= T0 + D` needs `r < D` (rounding
/// is monotone); going down likewise with `T1 - r`.
/// For a time on the other side or in the range, `x <= 0` so `r <= 0`: a miss. Then
/// `place`'s clamp to the range does nothing either, so the local time, and the value,
/// are `place`'s bit for bit.
///
/// Before the range `x = T0 - t`, and `r` is computed as `-R` with
/// `R = ((t - T0) + hi) + lo`, the same number (rounding is symmetric): so every kind is
/// one formula, `base + sign R` with `R = ((t - from) - H) - L`, `H` and `L` being `hi`
/// and `lo` with the side's sign, `from` the end `x` is measured from (`T1` after the
/// range) and `base` the end the local time runs from (`T0` going up: after and not
/// mirrored, or before and mirrored). The memo keeps the two ends' values, not which
/// they are: a sample then loads them beside `hi` and `lo`, with no index to make (the
/// stamp vouches for the range they came from).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameMemo {
    /// The range's stamp with the kind in its low three bits (0: no memo).
    stamp_kind: u64,
    from: f64,
    hi: f64,
    lo: f64,
    base: f64,
    /// [`CopyPlace::offset`](super::CopyPlace::offset), or -0.0 for none: `v + (-0.0)` is
    /// `v` bit for bit (a key's -0.0 stays), so adding it always gives what `place`'s
    /// copy gives, which adds an offset only when it is not 0, without a branch.
    offset: f64,
}

impl FrameMemo {
    /// The memo of a copy of the range `t0..t1` (none where `stamp` allows none).
    pub(super) fn new(
        stamp: &FrameStamp,
        (t0, t1): (f64, f64),
        is_after: bool,
        mirrored: bool,
        offset: f64,
        (hi, lo): (f64, f64),
    ) -> FrameMemo {
        if stamp.stamp == FrameStamp::NONE.stamp {
            return FrameMemo::default();
        }
        let sign = if is_after { 1.0 } else { -1.0 };
        FrameMemo {
            stamp_kind: stamp.stamp | if mirrored { MEMO_MIRRORED } else { 0 },
            from: if is_after { t1 } else { t0 },
            hi: sign * hi,
            lo: sign * lo,
            base: if is_after != mirrored { t0 } else { t1 },
            offset: if offset == 0.0 { -0.0 } else { offset },
        }
    }

    /// The local time of `t` by this memo when it was made for `stamp`, else `None`
    /// (only strictly inside the stretch the stamp covers is it `place`'s: see
    /// [`FrameMemo`]).
    #[inline(always)]
    pub fn local(&self, stamp: &FrameStamp, t: f64) -> Option<f64> {
        let kind = (self.stamp_kind ^ stamp.stamp) as usize;
        if kind > MEMO_KIND as usize {
            return None;
        }
        let r = ((t - self.from) - self.hi) - self.lo;
        Some(self.base + SIGN[kind] * r)
    }

    /// Whether the copy runs backwards (it asks for left limits).
    #[inline(always)]
    pub fn mirrored(&self) -> bool {
        self.stamp_kind & MEMO_MIRRORED != 0
    }

    /// `v` with the copy's offset added, as [`CopyPlace::offset`](super::CopyPlace::offset)
    /// is.
    #[inline(always)]
    pub fn with_offset(&self, v: f64) -> f64 {
        v + self.offset
    }
}
