//! Where a time plays from in a compiled clip: the segment holding it (the instance's
//! segment and its neighbours first, then the grid; segments are half-open, and a knot
//! plays its segment's start where compiling found that it may), and for a time beyond
//! the play range its copy's folded time, the seams of copies that join included.

use crate::runtime::compiled::{CompiledClip, CompiledInstance, GridCell};
use crate::runtime::fold::{FoldMode, Place};

impl CompiledClip {
    /// The segment holding `t`, trying the context's and its neighbours first.
    #[inline(always)]
    pub(crate) fn segment(&self, ctx: &mut CompiledInstance, t: f64) -> Option<usize> {
        // (A `match`, not `or_else`, whose closure was a call of its own per pose.)
        match self.segment_from_context(ctx, t) {
            Some(k) => Some(k),
            None => self.segment_from_grid(ctx, t),
        }
    }

    /// Whether segment `k` plays `t`: inside it, or exactly on its first knot where that
    /// knot plays from the row (segments are half-open, `[knots[k], knots[k + 1])`): one
    /// load and two comparisons ([`held`](CompiledClip::held)). A test of `t` against the
    /// knot itself was a branch that frame-aligned play, which lands on a knot or a
    /// rounding beside it at random, mispredicted every other pose.
    #[inline(always)]
    pub(crate) fn holds(&self, k: usize, t: f64) -> bool {
        self.held.get(k).is_some_and(|&[from, end]| from <= t && t < end)
    }

    /// The context's segment, the next or the one before, if one holds `t` (play runs
    /// backwards through a mirrored copy).
    #[inline(always)]
    pub(crate) fn segment_from_context(&self, ctx: &mut CompiledInstance, t: f64) -> Option<usize> {
        let inside = |k: usize| self.holds(k, t);
        let k = ctx.segment as usize;
        if inside(k) {
            return Some(k);
        }
        let step = if inside(k + 1) {
            k + 1
        } else if k > 0 && inside(k - 1) {
            k - 1
        } else {
            return None;
        };
        ctx.segment = step as u32;
        Some(step)
    }

    /// Whether segment `k` may play folded time `local` (from `t`): clear of both knots by
    /// the fold's rounding slack, or near knots where every column is continuous (the true
    /// time may lie across them, where the next segments give the same values). Times
    /// inside the range are exact and always may.
    #[inline(always)]
    pub(crate) fn plays(&self, k: usize, local: f64, t: f64, place: Place) -> bool {
        if place == Place::Inside {
            return true;
        }
        let slack = self.folds.slack(t);
        // The nearer knot's distance against the slack: one test where two were two
        // branches, the knots one slice (one bounds test, not two), and `<` rather than
        // `f64::min`, whose NaN handling was two instructions more: `k` holds `local`, so
        // neither distance is NaN.
        let Some(&[start, end]) = self.knots.get(k..k + 2) else {
            return false;
        };
        let (after_start, before_end) = (local - start, end - local);
        let nearer = if after_start < before_end {
            after_start
        } else {
            before_end
        };
        nearer > slack || self.continuous_near(k, local, slack)
    }

    /// A folded time at or a rounding away from a seam of its side's copies (the play
    /// range's ends), where that side's seams play from the table: the seam itself, one
    /// segment and time whichever neighbouring copy named it (so an instance's remembered
    /// copy and a fresh fold give the same bits). A cycle's seams join the range's end to
    /// its start: the start's row at `u = 0`. A bounce's join an end to itself: that end
    /// (the last row at `u = 1` for the range's end). Knots within the slack of the seam
    /// must be continuous too.
    #[cold]
    #[inline(never)]
    pub(crate) fn at_seam(&self, ctx: &mut CompiledInstance, local: f64, t: f64, place: Place) -> Option<(usize, f64)> {
        let side = self.folds.side(place)?;
        if !self.seam_plays[place as usize - 1] {
            return None;
        }
        let slack = self.folds.slack(t);
        let last = self.knots.len() - 1;
        let (a, b) = (self.knots[0], self.knots[last]);
        let near = |end: f64| (local - end).abs() <= slack;
        let seam = match (near(a), near(b)) {
            (true, _) => 0,
            (_, true) => last,
            _ => return None,
        };
        // The seam's own knots are not continuous (they are where copies meet).
        let inner = |j: &usize| *j != 0 && *j != last;
        if !self
            .knots_near(seam, local, slack)
            .filter(inner)
            .all(|j| self.knot_continuous[j])
        {
            return None;
        }
        let (k, at) = if side.mode == FoldMode::Bounce && near(b) {
            (last - 1, b)
        } else {
            (0, a)
        };
        ctx.segment = k as u32;
        Some((k, at))
    }

    /// Whether every knot within `slack` of `local` (in segment `k`) is continuous (out of
    /// line: the common case is clear of both its knots).
    #[cold]
    #[inline(never)]
    pub(crate) fn continuous_near(&self, k: usize, local: f64, slack: f64) -> bool {
        self.knots_near(k, local, slack).all(|j| self.knot_continuous[j])
    }

    /// The knots within `slack` of `local`, found from knot `from` (one of them, or the
    /// last before them) both ways: a few at most (segments shorter than the slack are
    /// rare; frame-aligned play through copies lands a rounding away from a knot every
    /// other frame).
    fn knots_near(&self, from: usize, local: f64, slack: f64) -> impl Iterator<Item = usize> + '_ {
        let near = move |j: &usize| (self.knots[*j] - local).abs() <= slack;
        let before = (0..=from).rev().take_while(near);
        let after = (from + 1..self.knots.len()).take_while(near);
        before.chain(after)
    }

    /// The segment and local time for `t`, or `None` for the exact path.
    #[inline(always)]
    pub(crate) fn locate(&self, ctx: &mut CompiledInstance, t: f64) -> (Option<(usize, f64)>, Place) {
        // Inside the range as before the folds: the context's segment, then the grid. (A
        // time outside skips the context's probes, which would all miss.)
        if self.inside(t) {
            return (self.segment(ctx, t).map(|k| (k, t)), Place::Inside);
        }
        self.locate_in_copy(ctx, t)
    }

    /// Whether some channels or tracks are always evaluated exactly (the table failed
    /// them at compile time, or they are formulas).
    #[inline(always)]
    pub(crate) fn has_exact(&self) -> bool {
        !self.exact.is_empty() || !self.exact_rotations.is_empty()
    }

    /// Whether `t` is inside the play range `[a, b)` the table spans (its end `b` takes the
    /// exact path: no segment starts there).
    #[inline(always)]
    pub(crate) fn inside(&self, t: f64) -> bool {
        t >= self.knots[0] && t < self.knots[self.knots.len() - 1]
    }

    /// [`locate`](Self::locate) for a time outside the range: its copy's segment and
    /// folded time, or `None` for the exact path.
    #[inline(always)]
    pub(crate) fn locate_in_copy(&self, ctx: &mut CompiledInstance, t: f64) -> (Option<(usize, f64)>, Place) {
        match self.segment_in_copy(ctx, t) {
            Some((Some(k), local, place)) => (Some((k, local)), place),
            Some((None, local, place)) => (self.at_seam(ctx, local, t, place), place),
            None => (None, Place::Inside),
        }
    }

    /// For a time outside the range, its copy's folded time and place, with the segment
    /// that plays it away from the copy's seams (`None` there: [`at_seam`](Self::at_seam)
    /// decides); `None` for what no copy plays.
    #[inline(always)]
    pub(crate) fn segment_in_copy(&self, ctx: &mut CompiledInstance, t: f64) -> Option<(Option<usize>, f64, Place)> {
        let (local, place) = self.folds.local_outside(t, ctx)?;
        // A `match`, not `filter(..)`: closures made a copy's pose 1.1x (measured, one pose
        // a call).
        let k = match self.segment(ctx, local) {
            Some(k) if self.plays(k, local, t, place) => Some(k),
            _ => None,
        };
        Some((k, local, place))
    }

    /// The segment holding `t` from segment `k` on, in a cell that holds several knots: a
    /// few steps, then a binary search over the rest (knots clumped in a long clip can put
    /// thousands in one cell of the capped grid).
    #[inline(always)]
    fn scan_crowded_cell(&self, mut k: usize, t: f64) -> usize {
        let last = self.knots.len() - 2;
        for _ in 0..4 {
            if !(k < last && self.knots[k + 1] <= t) {
                return k;
            }
            k += 1;
        }
        k + self.knots[(k + 1).min(last + 1)..=last].partition_point(|&x| x <= t)
    }

    /// The segment holding `t` found through the grid (the context is set to it).
    #[inline(always)]
    pub(crate) fn segment_from_grid(&self, ctx: &mut CompiledInstance, t: f64) -> Option<usize> {
        // NaN fails the range test and lands in the exact path.
        let (a, b) = (self.knots[0], self.knots[self.knots.len() - 1]);
        if !(t >= a && t < b) {
            return None;
        }
        // In range, so the product is in [0, cells]: the signed conversion is exact (and one
        // instruction, where the unsigned one is several).
        let cell = (((t - a) * self.grid_scale) as i64 as usize).min(self.grid.len().saturating_sub(1));
        // A cell that is its segment needs no load (one less on the way to the row, which
        // a random time waits for); a time past its knot is the neighbour test's below.
        // Otherwise past the cell's knot: the next segment (no branch, a random time would
        // mispredict one); a cell holding more knots (the grid is capped) finishes with a
        // short scan.
        let mut k = if self.grid_direct {
            cell
        } else {
            let &GridCell { split, segment } = self.grid.get(cell)?;
            segment as usize + usize::from(t >= split)
        };
        if !self.grid_single {
            k = self.scan_crowded_cell(k, t);
        }
        // A time on a knot at a cell's edge: the product may round it into the cell before
        // (whose split is then past its end) or after; the neighbour holds it.
        if !self.holds(k, t) {
            k = if t < self.knots[k.min(self.knots.len() - 1)] {
                k.checked_sub(1)?
            } else {
                k + 1
            };
        }
        if self.holds(k, t) {
            ctx.segment = k as u32;
            Some(k)
        } else {
            None
        }
    }
}
