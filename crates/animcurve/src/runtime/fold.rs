//! Playing a compiled clip beyond its play range: when its channels repeat the range (they
//! cycle or bounce over exactly that range, or hold one value), a time in a copy is folded
//! into the range and played from the table like any time inside it. An instance keeps the
//! copy it last played, so a time in it costs one addition, whatever the number of
//! channels; entering a copy costs a multiply and a floor (no division).
//!
//! The folded time `t - n L` is rounded once (the channels' own local time is exact), so it
//! can sit a few units in the last place from the true one. That moves a smooth value by
//! far less than the table's bound, but a jump must not be crossed by it: a folded time
//! within `SLACK_ULPS` units in the last place of `|t| + |a| + |b|` of a knot where some
//! column is not continuous (a jump, the range's ends, which are the seams) goes to the
//! exact path (and then an instance's remembered copy and a fresh fold, which may name
//! neighbouring copies for a time on a seam, give the same bits). Near a continuous knot,
//! which frame-aligned play through copies meets every other frame, the table plays; at a
//! seam where the side's copies join (`CompiledClip::at_seam`), the seam's value does.
//! Copies further out than `MAX_COPIES` go there too (the rounding grows with `t`).
//!
//! Channels that do not repeat the range on a side (a `cycle_offset` channel, whose copies
//! climb; a channel that cycles over a shorter key range; one whose side is `linear` or
//! `constant` past keys that move) are evaluated exactly in that side's copies, as
//! formulas are everywhere.

use crate::extrapolation::Extrapolation;
use crate::runtime::compiled::CompiledInstance;
use std::sync::atomic::{AtomicU64, Ordering};

/// How the clip's copies on one side relate to its range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FoldMode {
    /// No copies: a time on this side is evaluated exactly, channel by channel.
    #[default]
    None,
    /// Each copy repeats the range.
    Cycle,
    /// Copies alternate backwards and forwards (the first one backwards).
    Bounce,
}

impl FoldMode {
    /// The fold a channel's extrapolation on a side asks for, if it repeats the range.
    pub(crate) fn of(mode: Extrapolation) -> FoldMode {
        match mode {
            Extrapolation::Cycle => FoldMode::Cycle,
            Extrapolation::Bounce => FoldMode::Bounce,
            _ => FoldMode::None,
        }
    }
}

/// One side's fold: its mode and the channels it cannot fold.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct SideFold {
    pub(crate) mode: FoldMode,
    /// Scalar channels evaluated exactly in this side's copies.
    pub(crate) exact: Vec<usize>,
    /// Rotation tracks evaluated exactly in this side's copies.
    pub(crate) exact_rotations: Vec<usize>,
}

/// Copies further from the range than this are evaluated exactly.
pub(crate) const MAX_COPIES: f64 = (1u64 << 24) as f64;

/// A folded time this many units in the last place of `t` from a knot is evaluated exactly.
pub(crate) const SLACK_ULPS: f64 = 8.0;

/// Where a time plays from: inside the range, or folded from a copy on one side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Place {
    Inside = 0,
    Before = 1,
    After = 2,
}

/// How one copy maps onto the range: `local = offset + t`, or `offset - t` in a mirrored
/// copy (the sign flip is exact, so one rounding as for `t - n L`). An instance keeps the
/// last one it played (in its own fields).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CopyMap {
    /// Whose map it is: the [`Folds`] that made it and the [`Place`] of its side
    /// ([`Folds::key`]), 0 for none. An instance may go from clip to clip, and an offset
    /// of another clip's copies can put a time inside this clip's range and give the
    /// wrong copy's values.
    pub(crate) key: u64,
    pub(crate) mirrored: bool,
    pub(crate) offset: f64,
}

impl CopyMap {
    #[inline(always)]
    fn apply(&self, t: f64) -> f64 {
        let sign = u64::from(self.mirrored) << 63;
        self.offset + f64::from_bits(t.to_bits() ^ sign)
    }
}

/// Both sides' folds of a range `(a, b)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Folds {
    pub(crate) before: SideFold,
    pub(crate) after: SideFold,
    a: f64,
    b: f64,
    period: f64,
    inv_period: f64,
    /// `|a| + |b|`, for [`slack`](Self::slack).
    ends_size: f64,
    /// [`key`](Self::key) by [`Place`]: a number of these folds' own (from a counter no
    /// two compilations share) with the place in its low bits.
    keys: [u64; 3],
    /// [`exact_at`](Self::exact_at) by [`Place`] (a load where the sides' tests were
    /// eleven instructions a pose of a batch in copies: measured, callgrind).
    exact_by_place: [bool; 3],
}

impl SideFold {
    /// Whether this side's copies leave channels or tracks to exact evaluation.
    pub(crate) fn has_exact(&self) -> bool {
        !self.exact.is_empty() || !self.exact_rotations.is_empty()
    }
}

impl Folds {
    pub(crate) fn new(range: (f64, f64), before: SideFold, after: SideFold) -> Folds {
        let (a, b) = range;
        let period = b - a;
        let usable = period > 0.0 && period.is_finite();
        let side = |s: SideFold| if usable { s } else { SideFold::default() };
        let (before, after) = (side(before), side(after));
        static NEXT: AtomicU64 = AtomicU64::new(1);
        let own = NEXT.fetch_add(1, Ordering::Relaxed) << 2;
        Folds {
            keys: [own, own | Place::Before as u64, own | Place::After as u64],
            exact_by_place: [false, before.has_exact(), after.has_exact()],
            before,
            after,
            a,
            b,
            period,
            inv_period: if usable { 1.0 / period } else { 0.0 },
            ends_size: a.abs() + b.abs(),
        }
    }

    /// The [`CopyMap::key`] of this side's maps.
    #[inline(always)]
    pub(crate) fn key(&self, place: Place) -> u64 {
        self.keys[place as usize]
    }

    /// Whether a time at `place` leaves channels or tracks to exact evaluation.
    #[inline(always)]
    pub(crate) fn exact_at(&self, place: Place) -> bool {
        self.exact_by_place[place as usize]
    }

    /// The side a place's exact channels come from.
    pub(crate) fn side(&self, place: Place) -> Option<&SideFold> {
        match place {
            Place::Inside => None,
            Place::Before => Some(&self.before),
            Place::After => Some(&self.after),
        }
    }

    /// A time outside the open range folded from its copy; `None` for what the table
    /// cannot play (NaN, infinities, a side without a fold, copies too far out). The copy
    /// an instance played last is tried first: a time in it costs one addition. The folded
    /// time may land on a knot or outside the open range; the segment search refuses those.
    #[inline(always)]
    pub(crate) fn local_outside(&self, t: f64, instance: &mut CompiledInstance) -> Option<(f64, Place)> {
        let place = if t <= self.a { Place::Before } else { Place::After };
        let last = instance.copy();
        if last.key == self.key(place) {
            let local = last.apply(t);
            if local > self.a && local < self.b {
                return Some((local, place));
            }
        }
        let map = self.copy_map(t, place)?;
        instance.set_copy(map);
        Some((map.apply(t), place))
    }

    /// The map of the copy holding `t` (on side `place`) onto the range.
    #[inline(never)]
    fn copy_map(&self, t: f64, place: Place) -> Option<CopyMap> {
        let side = self.side(place)?;
        if side.mode == FoldMode::None {
            return None;
        }
        let x = (t - self.a) * self.inv_period;
        // NaN is refused too.
        if x.is_nan() || x.abs() > MAX_COPIES {
            return None;
        }
        let copies = x.floor();
        let shift = copies * self.period;
        let mirrored = side.mode == FoldMode::Bounce && (copies as i64) & 1 == 1;
        // Copy n is `(a + n L, b + n L)`; mirrored, it runs from `b` back to `a`.
        let offset = if mirrored { (self.a + self.b) + shift } else { -shift };
        Some(CopyMap {
            key: self.key(place),
            mirrored,
            offset,
        })
    }

    /// Half-width of the band around a knot a folded time from `t` is kept out of: the
    /// fold's roundings are of `n L` and of the sum with `t` (and of `a + b` in a mirrored
    /// copy), so their size is that of `|t| + |a| + |b|`, not of `t` alone (a seam near
    /// time 0 of a range far from it).
    #[inline(always)]
    pub(crate) fn slack(&self, t: f64) -> f64 {
        SLACK_ULPS * f64::EPSILON * (t.abs() + self.ends_size)
    }
}
