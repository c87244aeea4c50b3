//! A cursor's cycled copy kept as the frame its next samples use at once
//! ([`FrameMemo`]), valid for the channel range it was made for ([`FrameStamp`]).

use super::Ends;

const MEMO_AFTER: u64 = 1;
const MEMO_MIRRORED: u64 = 2;
const MEMO_OFFSET: u64 = 4;
const MEMO_KIND: u64 = 7;

/// What a channel's range was when a [`FrameMemo`] was made: a number fresh for each
/// range and pair of modes (a clone keeps it), or [`FrameStamp::NONE`] where no memo may
/// be kept; the stretch of key times a memo's local time may be taken in; and what each
/// kind of memo needs of the range. Channels compare equal whatever their stamps.
#[derive(Clone, Debug)]
pub struct FrameStamp {
    stamp: u64,
    /// The stretch `(a, b)` of key times in which a memo's local time may be taken (see
    /// [`FrameStamp::fresh`]).
    stretch: (f64, f64),
    /// What each kind of memo needs of the range (boxed, so a channel grows by only 32
    /// bytes; none for [`FrameStamp::NONE`], so a `const`).
    kinds: Option<Box<MemoKinds>>,
}

/// By a memo's side and mirroring (its two low bits): how it turns
/// `R = ((t - from) - H) - L` into a local time `base + SIGN R` (an array each, so each
/// is one indexed load).
#[derive(Clone, Debug)]
struct MemoKinds {
    from: [f64; 4],
    base: [f64; 4],
}

/// By a memo's side and mirroring: a mirrored copy's local time runs as `-R`.
const SIGN: [f64; 4] = [1.0, 1.0, -1.0, -1.0];

impl PartialEq for FrameStamp {
    fn eq(&self, _: &FrameStamp) -> bool {
        true
    }
}

impl FrameStamp {
    /// No memo: its low bits are set, which no memo's stamp part has.
    pub const NONE: FrameStamp = FrameStamp {
        stamp: u64::MAX,
        stretch: (0.0, 0.0),
        kinds: None,
    };

    /// The stamp for a channel's `ends` and key `times` (whatever its modes: a memo
    /// records what it needs of them, and the channel renews the stamp when they change).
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
        // Indexed by the kind: `MEMO_AFTER` picks the end `x` is measured from; going up
        // (after and not mirrored, or before and mirrored) starts from `T0`.
        let (t0, t1) = (e.t0, e.t1);
        let after = |k: usize| k as u64 & MEMO_AFTER != 0;
        let mirrored = |k: usize| k as u64 & MEMO_MIRRORED != 0;
        let kinds = MemoKinds {
            from: std::array::from_fn(|k| if after(k) { t1 } else { t0 }),
            base: std::array::from_fn(|k| if after(k) != mirrored(k) { t0 } else { t1 }),
        };
        FrameStamp {
            // (2^61 renewals would wrap it: more than a channel edited every nanosecond
            // for 70 years.)
            stamp: NEXT.fetch_add(1, Ordering::Relaxed) << 3,
            stretch: (times[first], times[end]),
            kinds: Some(Box::new(kinds)),
        }
    }

    /// Whether a memo's local time may be taken: strictly inside the stretch.
    #[inline(always)]
    pub fn covers(&self, local: f64) -> bool {
        self.stretch.0 < local && local < self.stretch.1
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
/// and `lo` with the side's sign.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameMemo {
    /// The range's stamp with the kind in its low three bits (0: no memo).
    stamp_kind: u64,
    hi: f64,
    lo: f64,
    /// [`CopyPlace::offset`](super::CopyPlace::offset), added only when not 0 (the
    /// `MEMO_OFFSET` bit), as there, so a key's -0.0 stays.
    offset: f64,
}

impl FrameMemo {
    /// The memo of a copy (none where `stamp` allows none).
    pub(super) fn new(stamp: &FrameStamp, is_after: bool, mirrored: bool, offset: f64, hi: f64, lo: f64) -> FrameMemo {
        if stamp.stamp == FrameStamp::NONE.stamp {
            return FrameMemo::default();
        }
        let bit = |on: bool, bit: u64| if on { bit } else { 0 };
        let kind = bit(is_after, MEMO_AFTER) | bit(mirrored, MEMO_MIRRORED) | bit(offset != 0.0, MEMO_OFFSET);
        let sign = if is_after { 1.0 } else { -1.0 };
        FrameMemo {
            stamp_kind: stamp.stamp | kind,
            hi: sign * hi,
            lo: sign * lo,
            offset,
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
        let (k, kind) = (stamp.kinds.as_deref()?, kind & (MEMO_AFTER | MEMO_MIRRORED) as usize);
        let r = ((t - k.from[kind]) - self.hi) - self.lo;
        Some(k.base[kind] + SIGN[kind] * r)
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
        if self.stamp_kind & MEMO_OFFSET == 0 {
            v
        } else {
            v + self.offset
        }
    }
}
