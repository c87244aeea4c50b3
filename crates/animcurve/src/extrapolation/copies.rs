//! The cycled copy a cursor remembers ([`CopyCache`]): sequential play through
//! `cycle`, `cycle_offset` and `bounce` finds its copy and local time without a
//! division, one time at a time ([`CopyCache::place`]) or a run at a time
//! ([`CopyCache::locals`]), with the numbers [`locate`](super::locate) gives.

use super::frame_memo::{FrameMemo, FrameStamp};
use super::remainder::{exact_div_rem_with, on_common_path, two_product_split};
use super::{Ends, Extrapolation};
use crate::error_free::two_product;

/// The cycled copy a cursor last played in, so sequential play through `cycle`,
/// `cycle_offset` and `bounce` finds its copy without a division: the quotient `q` of
/// `x / D` (4 bytes; copies past 2^32 are not remembered).
///
/// A time `t` outside the range has `x = t - T1` (after) or `T0 - t` (before), as
/// [`locate`](super::locate) computes it; with `q D = hi + lo` exactly (Dekker's
/// product, from the halves of `D` that [`Ends`] keeps), `r = (x - hi) - lo` is then the
/// exact remainder whenever `0 < r < D` (for `q >= 1` such an `x` is within a factor of
/// two of `hi`, so `x - hi` is exact by Sterbenz's lemma, and rounding is monotone, so a
/// rounded `r` inside `(0, D)` means the true one is): the very `r` that
/// [`exact_div_rem`](super::exact_div_rem) gives, hence the same local time, query and
/// offset as [`locate`](super::locate), bit for bit. The test needs nothing else
/// remembered, so an edited channel (another period, other modes or end values) is simply
/// a miss or a hit that is right; anything else (a seam, another copy, the range) misses
/// and takes [`locate`](super::locate), which refills it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CopyCache {
    /// `q`, or `u32::MAX` for none.
    q: u32,
}

impl Default for CopyCache {
    fn default() -> CopyCache {
        CopyCache { q: u32::MAX }
    }
}

/// A time placed in a cycled copy by a [`CopyCache`] hit (only for
/// [`Query::Value`](super::Query::Value)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CopyPlace {
    /// The time inside `[T0, T1]`.
    pub local: f64,
    /// Added to the value: `k (P1 - P0)` for `cycle_offset`, else 0.
    pub offset: f64,
    /// A bounce copy running backwards: ask the channel for its left limit there.
    pub mirrored: bool,
}

/// The side of the range a time outside it is on: its distance from that end and the
/// side's mode (`None` inside the range).
#[inline(always)]
fn outside(e: &Ends, before: Extrapolation, after: Extrapolation, t: f64) -> Option<(f64, Extrapolation, bool)> {
    if t > e.t1 {
        Some((t - e.t1, after, true))
    } else if t < e.t0 {
        Some((e.t0 - t, before, false))
    } else {
        None
    }
}

/// `v`, or `limit` where rounding took `v` past it: a plain comparison, not a NaN-aware
/// `min` (`v` is never NaN here), so the local time's chain has no blend on it; the one
/// clamp of [`CopyCache::place`] and [`CopyCache::locals`], so both give the same bits.
#[inline(always)]
fn at_most(v: f64, limit: f64) -> f64 {
    if v > limit {
        limit
    } else {
        v
    }
}

/// `v`, or `limit` where rounding took `v` below it (see [`at_most`]).
#[inline(always)]
fn at_least(v: f64, limit: f64) -> f64 {
    if v < limit {
        limit
    } else {
        v
    }
}

/// The cached copy seen from a time in it: what turns a time on its side into a local
/// time (one piece for [`CopyCache::place`] and [`CopyCache::locals`], so both give the
/// same bits).
#[derive(Clone, Copy)]
struct CopyFrame {
    is_after: bool,
    mirrored: bool,
    /// The copy's start from the range's end, `q (T1 - T0)`, exactly as `hi + lo`.
    hi: f64,
    lo: f64,
    period: f64,
    offset: f64,
}

impl CopyCache {
    /// The cached copy's frame when `t` is on a cycling side (its distance from that
    /// side's end beside it), else `None`.
    #[inline(always)]
    fn frame(&self, e: &Ends, before: Extrapolation, after: Extrapolation, t: f64) -> Option<(CopyFrame, f64)> {
        if !self.is_set() {
            return None;
        }
        let (x, mode, is_after) = outside(e, before, after, t)?;
        if !mode.cycles() {
            return None;
        }
        // (A range of no length has no `r` in `(0, period)`: a miss, with no test here.)
        let period = e.t1 - e.t0;
        let q = self.q as f64;
        // For `q = 0` this is `(0, 0)` too.
        let (hi, lo) = if self.q < 1 << 26 {
            two_product_split(q, period, e.period_halves)
        } else {
            two_product(q, period)
        };
        let offset = if mode == Extrapolation::CycleOffset {
            let copy = q + 1.0;
            let k = if is_after { copy } else { -copy };
            k * (e.p1 - e.p0)
        } else {
            0.0
        };
        let frame = CopyFrame {
            is_after,
            mirrored: mode == Extrapolation::Bounce && self.q & 1 == 0,
            hi,
            lo,
            period,
            offset,
        };
        Some((frame, x))
    }

    /// Where `t` lands when it is in the cached copy, else `None`.
    #[inline(always)]
    pub fn place(&self, e: &Ends, before: Extrapolation, after: Extrapolation, t: f64) -> Option<CopyPlace> {
        let (f, x) = self.frame(e, before, after, t)?;
        let r = (x - f.hi) - f.lo;
        if !(r > 0.0 && r < f.period) {
            return None;
        }
        let local = if f.is_after != f.mirrored {
            at_most(e.t0 + r, e.t1)
        } else {
            at_least(e.t1 - r, e.t0)
        };
        Some(CopyPlace {
            local,
            offset: f.offset,
            mirrored: f.mirrored,
        })
    }

    /// For times whose first is in the cached copy: the local times of the leading ones
    /// in that copy into `out` (as [`place`](Self::place) gives them, bit for bit), and how
    /// many, with the copy's offset and whether it is mirrored (0 when the first is not
    /// in it). Eight at a time, vectorized.
    pub fn locals(
        &self,
        e: &Ends,
        before: Extrapolation,
        after: Extrapolation,
        times: &[f64],
        out: &mut [f64],
    ) -> (usize, CopyPlace) {
        let none = CopyPlace {
            local: 0.0,
            offset: 0.0,
            mirrored: false,
        };
        let Some((f, _)) = times.first().and_then(|&t| self.frame(e, before, after, t)) else {
            return (0, none);
        };
        let place = CopyPlace {
            mirrored: f.mirrored,
            offset: f.offset,
            ..none
        };
        (locals_in_copy(e.t0, e.t1, &f, times, out), place)
    }

    /// Whether a copy is remembered.
    #[inline(always)]
    pub fn is_set(&self) -> bool {
        self.q != u32::MAX
    }

    /// The remembered copy's frame for `t` on its side, kept for the range stamped
    /// `stamp` (none when the stamp allows no memo). Made once a copy, when
    /// [`fill`](Self::fill) has found `t` strictly inside one (so `place`'s remainder test
    /// holds: the same remainder): out of line, so the fill keeps few registers.
    #[inline(never)]
    fn memo(&self, e: &Ends, before: Extrapolation, after: Extrapolation, t: f64, stamp: &FrameStamp) -> FrameMemo {
        let Some((f, x)) = self.frame(e, before, after, t) else {
            return FrameMemo::default();
        };
        debug_assert!(
            (0.0..f.period).contains(&((x - f.hi) - f.lo)),
            "t={t} is inside its copy"
        );
        FrameMemo::new(stamp, (e.t0, e.t1), f.is_after, f.mirrored, f.offset, (f.hi, f.lo))
    }

    /// Remember the copy `t` is in, when it is strictly inside a cycled copy of a
    /// cycling side, else nothing (called after a miss; costs one more remainder).
    ///
    /// With a copy remembered, `memo` becomes its frame for the range stamped `stamp`
    /// (without one it is left: it is read only with a copy).
    #[cold]
    pub fn fill(
        &mut self,
        e: &Ends,
        before: Extrapolation,
        after: Extrapolation,
        t: f64,
        stamp: &FrameStamp,
        memo: &mut FrameMemo,
    ) {
        self.q = u32::MAX;
        let Some((x, mode, _)) = outside(e, before, after, t) else {
            return;
        };
        let period = e.t1 - e.t0;
        // Only the common path of `exact_div_rem_with` (the same test), off the seams.
        if !(mode.cycles() && on_common_path(x, period, e.inv_period)) {
            return;
        }
        let (q, r) = exact_div_rem_with(x, period, e.inv_period);
        if r > 0.0 && q < u32::MAX as f64 {
            self.q = q as u32;
            *memo = self.memo(e, before, after, t, stamp);
        }
    }
}

/// The leading `times` inside the copy framed by `f`, their local times into `out`; how
/// many. The arithmetic is [`CopyCache::place`]'s, lane by lane (no fused operations),
/// so the same bits; each side and direction its own loop.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
fn locals_in_copy(t0: f64, t1: f64, f: &CopyFrame, times: &[f64], out: &mut [f64]) -> usize {
    let (hi, lo, period) = (f.hi, f.lo, f.period);
    let inside = |r: f64| r > 0.0 && r < period;
    match (f.is_after, f.is_after != f.mirrored) {
        (true, true) => locals_run(times, out, |t| {
            let r = ((t - t1) - hi) - lo;
            (inside(r), at_most(t0 + r, t1))
        }),
        (true, false) => locals_run(times, out, |t| {
            let r = ((t - t1) - hi) - lo;
            (inside(r), at_least(t1 - r, t0))
        }),
        (false, true) => locals_run(times, out, |t| {
            let r = ((t0 - t) - hi) - lo;
            (inside(r), at_most(t0 + r, t1))
        }),
        (false, false) => locals_run(times, out, |t| {
            let r = ((t0 - t) - hi) - lo;
            (inside(r), at_least(t1 - r, t0))
        }),
    }
}

/// `local` over the leading times for which it says they are inside, eight at a time
/// while all eight are.
#[inline(always)]
fn locals_run(times: &[f64], out: &mut [f64], local: impl Fn(f64) -> (bool, f64)) -> usize {
    const LANES: usize = 8;
    let n = times.len().min(out.len());
    let mut i = 0;
    while i + LANES <= n {
        let t: &[f64; LANES] = times[i..i + LANES].try_into().expect("LANES times");
        let o: &mut [f64; LANES] = (&mut out[i..i + LANES]).try_into().expect("LANES locals");
        let mut inside = true;
        for k in 0..LANES {
            let (ok, l) = local(t[k]);
            inside &= ok;
            o[k] = l;
        }
        if !inside {
            break;
        }
        i += LANES;
    }
    while i < n {
        let (ok, l) = local(times[i]);
        if !ok {
            break;
        }
        out[i] = l;
        i += 1;
    }
    i
}
