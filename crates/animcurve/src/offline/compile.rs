//! Compiling: cutting a clip at every channel's knots into the segment table of
//! [`CompiledClip`] (the runtime form, [`crate::runtime::compiled`]), checked against the
//! `f64` channels before it is handed out.

use crate::channel::Cursor;
use crate::clip::{AnyChannel, Clip};
use crate::extrapolation::Query;
use crate::runtime::compiled::{
    hermite_value, hermite_weights, CompiledClip, GridCell, GRID_CELLS_MAX, GRID_CELLS_PER_SEGMENT,
};

/// The table never grows past this many bytes; channels that would push it further are
/// evaluated exactly instead.
const TABLE_LIMIT_BYTES: usize = 256 << 20;

/// The stored numbers of `ch` on `(a, b)`: the right value at `a`, the change to the left
/// value at `b`, and the slopes at both ends scaled by the length.
fn hermite_numbers(ch: &AnyChannel, a: f64, b: f64) -> [f64; 4] {
    let d = b - a;
    let mut cur = Cursor::default();
    let p0 = ch.sample(a, Query::Value, &mut cur);
    [
        p0,
        ch.sample(b, Query::ValueLeft, &mut cur) - p0,
        ch.sample(a, Query::Derivative, &mut cur) * d,
        ch.sample(b, Query::DerivativeLeft, &mut cur) * d,
    ]
}

/// The bound every tabulated value is held to (the one the property test checks).
fn within_bound(got: f64, exact: f64) -> bool {
    (got - exact).abs() <= 1e-5 * exact.abs() + 1e-6
}

impl CompiledClip {
    /// Compile a clip: the only way to the playback form.
    pub fn compile(clip: &Clip) -> CompiledClip {
        let range = clip.range();
        let n = clip.len();
        let channels = clip.channels().to_vec();
        let mut exact: Vec<usize> = Vec::new();
        let (a, b) = range;
        let max_segments = TABLE_LIMIT_BYTES / (16 * n.max(1));
        let mut knots: Vec<f64> = vec![a, b];
        if a < b {
            for (c, ch) in channels.iter().enumerate() {
                if matches!(ch, AnyChannel::Expression(_)) {
                    exact.push(c);
                    continue;
                }
                match ch.breakpoints(a, b, max_segments) {
                    Some(points) => {
                        let mut merged = Vec::with_capacity(knots.len() + points.len());
                        merged.extend_from_slice(&knots);
                        merged.extend(points);
                        merged.sort_by(f64::total_cmp);
                        merged.dedup();
                        if merged.len() > max_segments + 1 {
                            exact.push(c);
                        } else {
                            knots = merged;
                        }
                    }
                    None => exact.push(c),
                }
            }
        }
        knots.dedup();
        let segments = knots.len().saturating_sub(1);
        let inv_len: Vec<f64> = knots.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        let mut table = vec![0.0f32; segments * 4 * n];
        for (k, w) in knots.windows(2).enumerate() {
            let row = &mut table[k * 4 * n..(k + 1) * 4 * n];
            for (c, ch) in channels.iter().enumerate() {
                if exact.contains(&c) {
                    continue;
                }
                let h = hermite_numbers(ch, w[0], w[1]);
                for (j, v) in h.iter().enumerate() {
                    row[j * n + c] = *v as f32;
                }
            }
        }
        let shortest = knots.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let wanted = if shortest > 0.0 {
            ((b - a) / shortest).ceil()
        } else {
            1.0
        };
        let cells = (wanted as usize).clamp(
            segments.max(1),
            (GRID_CELLS_PER_SEGMENT * segments.max(1)).min(GRID_CELLS_MAX),
        );
        let grid_scale = if b > a { cells as f64 / (b - a) } else { 0.0 };
        // Each cell with the segment at its start, and whether a second knot falls inside it
        // (the grid was capped; the search then scans).
        let (grid, crowded): (Vec<GridCell>, Vec<bool>) = (0..cells)
            .map(|j| {
                let start = a + j as f64 / grid_scale;
                let end = a + (j + 1) as f64 / grid_scale;
                let k = knots
                    .partition_point(|&x| x <= start)
                    .saturating_sub(1)
                    .min(segments.saturating_sub(1));
                let next = knots.get(k + 1).copied().unwrap_or(f64::INFINITY);
                let cell = GridCell {
                    split: if next < end { next } else { f64::INFINITY },
                    segment: k as u32,
                };
                (cell, knots.get(k + 2).is_some_and(|&x| x < end))
            })
            .unzip();
        let grid_single = !crowded.contains(&true);
        let mut compiled = CompiledClip {
            range,
            knots,
            inv_len,
            grid,
            grid_scale,
            grid_single,
            table,
            channels,
            exact,
        };
        compiled.check();
        compiled
    }

    /// Hold every tabulated segment to the bound at its quarter points; a channel that
    /// misses anywhere (a knot a rounding away from its true place, a value too large for
    /// `f32`) is evaluated exactly from then on.
    fn check(&mut self) {
        let n = self.channels.len();
        let mut failed: Vec<usize> = Vec::new();
        for k in 0..self.inv_len.len() {
            let (a, b) = (self.knots[k], self.knots[k + 1]);
            for u in [0.125, 0.25, 0.5, 0.75, 0.875] {
                let t = a + (b - a) * u;
                if !(t > a && t < b) {
                    continue;
                }
                let w = hermite_weights((t - a) * self.inv_len[k]);
                for c in 0..n {
                    if self.exact.contains(&c) || failed.contains(&c) {
                        continue;
                    }
                    let row = &self.table[k * 4 * n..(k + 1) * 4 * n];
                    let got = hermite_value(row[c], row[n + c], row[2 * n + c], row[3 * n + c], w);
                    if !within_bound(got as f64, self.channels[c].evaluate(t)) {
                        failed.push(c);
                    }
                }
            }
        }
        self.exact.extend(failed);
        self.exact.sort_unstable();
    }
}
