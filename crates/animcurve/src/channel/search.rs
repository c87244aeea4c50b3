//! Finding the span a time falls in: a linear walk, a branchless bisection, the time
//! grid, and the cursor's guess before either (the searches [`SpanSearch`] names).

use super::*;

/// How to find the key at or before a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpanSearch {
    /// Walk from the first key (fine for a handful of keys).
    Linear,
    /// Bisect the key times (O(log n) on any spacing).
    Binary,
    /// Look the time up in a uniform time grid, then refine within its bucket
    /// (O(1) for evenly spread keys, bisection within a crowded bucket).
    Grid,
}

/// Padding of `+inf` after the last key time, so the grid's fixed refinement and the
/// cursor's look-ahead never need a bounds test.
pub(super) const TIME_PAD: usize = 5;

/// A uniform grid over `[T0, T1]`: bucket `b` holds keys `first[b] ..= first[b + 1]`
/// candidates for the last key at or before any time in it.
///
/// With `bucket(x) = floor((x - T0) * inv_width)`, `first[b]` is the last key whose
/// bucket is below `b`. Rounding is monotone, so a key in a lower bucket is never
/// after `x` and a key in a higher bucket is never at or before it: the answer for
/// `x` lies in `first[b] ..= first[b + 1]` whatever the rounding.
#[derive(Clone, Debug, PartialEq, Default)]
pub(super) struct TimeGrid {
    t0: f64,
    inv_width: f64,
    buckets: usize,
    pub(super) first: Vec<u32>,
}

impl TimeGrid {
    pub(super) fn build(times: &[f64]) -> TimeGrid {
        let n = times.len();
        let (t0, t1) = match (times.first(), times.last()) {
            (Some(&a), Some(&b)) if b > a && n > 2 => (a, b),
            _ => return TimeGrid::default(),
        };
        let buckets = n;
        let inv_width = buckets as f64 / (t1 - t0);
        let grid = TimeGrid {
            t0,
            inv_width,
            buckets,
            first: Vec::new(),
        };
        let mut first = Vec::with_capacity(buckets + 2);
        let mut below = 0usize; // keys whose bucket is < b
        for b in 0..buckets + 2 {
            while below < n && grid.bucket(times[below]) < b {
                below += 1;
            }
            first.push(below.saturating_sub(1) as u32);
        }
        TimeGrid { first, ..grid }
    }

    #[inline(always)]
    fn bucket(&self, x: f64) -> usize {
        // `as` saturates, so NaN and negatives land in bucket 0; the top is clamped.
        (((x - self.t0) * self.inv_width) as usize).min(self.buckets)
    }
}

impl Channel {
    /// Index of the last key with time `<= local`, walking from the first key.
    /// `local` must not be before the first key.
    pub fn find_key_linear(&self, local: f64) -> usize {
        let mut i = 0;
        while self.times[i + 1] <= local {
            i += 1;
        }
        i
    }

    /// Index of the last key with time `<= local`, by bisection.
    ///
    /// Branchless: every step halves the range with a conditional move, so random
    /// times cost no mispredictions. `local` must not be before the first key.
    #[inline]
    pub fn find_key_binary(&self, local: f64) -> usize {
        let times = &self.times[..self.keys.len()];
        let mut base = 0usize;
        let mut len = times.len();
        while len > 1 {
            let half = len / 2;
            // A plain `if` here compiles to an unpredictable branch once inlined
            // (measured: 68 ns a search instead of 10 ns on 1000 random keys).
            base = std::hint::select_unpredictable(times[base + half] <= local, base + half, base);
            len -= half;
        }
        base
    }

    /// Index of the last key with time `<= local`, through the time grid.
    /// `local` must not be before the first key.
    #[inline]
    pub fn find_key_grid(&self, local: f64) -> usize {
        if self.grid.first.is_empty() {
            return self.find_key_binary(local);
        }
        let b = self.grid.bucket(local);
        let lo = self.grid.first[b] as usize;
        let hi = self.grid.first[b + 1] as usize;
        if hi - lo < TIME_PAD {
            // Count the candidates at or before `local`: no branch, one or two cache
            // lines. Keys past `hi` (and the padding) are all after `local`.
            let mut i = lo;
            for j in 1..TIME_PAD {
                i += usize::from(self.times[lo + j] <= local);
            }
            i
        } else {
            let mut base = lo;
            let mut len = hi - lo + 1;
            while len > 1 {
                let half = len / 2;
                base = std::hint::select_unpredictable(self.times[base + half] <= local, base + half, base);
                len -= half;
            }
            base
        }
    }

    /// Index of the last key with time `<= local`, trying the cursor's key and the
    /// next one before the grid search; the cursor is left on the result.
    #[inline]
    pub fn find_key_cursor(&self, local: f64, cursor: &mut Cursor) -> usize {
        let c = cursor.key as usize;
        if keys_after(c, 1, self.times.len()) && self.times[c] <= local {
            if local < self.times[c + 1] {
                return c;
            }
            if keys_after(c, 2, self.times.len()) && local < self.times[c + 2] {
                cursor.key = (c + 1) as u32;
                return c + 1;
            }
        } else if c >= 1 && c < self.times.len() && self.times[c - 1] <= local && local < self.times[c] {
            // Backward play moves on to the span before.
            cursor.key = (c - 1) as u32;
            return c - 1;
        }
        let i = self.find_key_grid(local);
        cursor.key = i as u32;
        i
    }

    /// [`find_key_left`](Self::find_key_left) trying the cursor's span first (a bounce
    /// copy plays backwards through left limits), and leaving the cursor there.
    pub(super) fn find_key_left_cursor(&self, local: f64, cursor: &mut Cursor) -> Option<usize> {
        let c = cursor.key as usize;
        if keys_after(c, 1, self.keys.len()) && local <= self.times[c + 1] {
            if self.times[c] < local {
                return Some(c);
            }
            // Backward play moves on to the span before.
            if c >= 1 && self.times[c - 1] < local && local <= self.times[c] {
                cursor.key = (c - 1) as u32;
                return Some(c - 1);
            }
        }
        let found = self.find_key_left(local);
        if let Some(i) = found {
            cursor.key = i as u32;
        }
        found
    }

    /// Index of the last key with time `< local` (the span arriving at `local`).
    pub(super) fn find_key_left(&self, local: f64) -> Option<usize> {
        let n = self.keys.len();
        self.times[..n].partition_point(|&k| k < local).checked_sub(1)
    }
}

/// Whether a cursor's key `c` has `ahead` more keys after it in a channel of `len`: in
/// `u64`, so a cold cursor's `u32::MAX` plus one cannot wrap to 0 where `usize` is 32
/// bits (WebAssembly: it did, and indexed past the keys); where `usize` is 64 bits this
/// is the plain `c + ahead < len`, instruction for instruction.
#[inline(always)]
pub(super) fn keys_after(c: usize, ahead: usize, len: usize) -> bool {
    (c as u64) + (ahead as u64) < len as u64
}
