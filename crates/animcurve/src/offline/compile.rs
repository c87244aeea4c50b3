//! Compiling: cutting a clip at every channel's knots into the segment table of
//! [`CompiledClip`] (the runtime form, [`crate::runtime::compiled`]), checked against the
//! `f64` channels before it is handed out.

use glam::DQuat;

use crate::channel::Cursor;
use crate::clip::{AnyChannel, Clip};
use crate::extrapolation::Extrapolation;
use crate::extrapolation::Query;
use crate::rotation::{angle_between, RotationChannel};
use crate::runtime::compiled::{
    hermite_value, hermite_weights, rotation_slot, row_len, CompiledClip, GridCell, GRID_CELLS_MAX,
    GRID_CELLS_PER_SEGMENT,
};
use crate::runtime::fold::{FoldMode, Folds, SideFold};
use crate::runtime::rotation_lanes;

/// The bound on the angle between a tabulated rotation and the track's own (radians).
pub(crate) const ROTATION_BOUND: f64 = 1e-5;

/// The stored numbers of a rotation track on `(a, b)`, four per component `w x y z`: the
/// rotation at `a`, the change to the left limit at `b` (taken in `a`'s hemisphere), and
/// both ends' derivatives `dq/dt = q (0, w) / 2` scaled by the length.
fn rotation_hermite_numbers(track: &RotationChannel, a: f64, b: f64) -> [[f64; 4]; 4] {
    let d = b - a;
    // Each with its own query: at the key range's ends value and velocity come from
    // different sides of the contract (the key; the extrapolation's turning).
    let (q0, w0) = (track.sample(a, Query::Value).0, track.sample(a, Query::Derivative).1);
    let (mut q1, w1) = (
        track.sample(b, Query::ValueLeft).0,
        track.sample(b, Query::DerivativeLeft).1,
    );
    let mut dq1 = q1 * DQuat::from_xyzw(w1.x, w1.y, w1.z, 0.0) * 0.5;
    if q0.dot(q1) < 0.0 {
        q1 = -q1;
        dq1 = -dq1;
    }
    let dq0 = q0 * DQuat::from_xyzw(w0.x, w0.y, w0.z, 0.0) * 0.5;
    let wxyz = |q: DQuat| [q.w, q.x, q.y, q.z];
    [wxyz(q0), wxyz(q1 - q0), wxyz(dq0 * d), wxyz(dq1 * d)]
}

/// The fractions of a segment the check evaluates at.
const CHECK_AT: [f64; 5] = [0.125, 0.25, 0.5, 0.75, 0.875];

/// Whether `track`'s tabulated numbers on `(a, b)` hold half the bound at the check
/// points: the error between them can be larger than at them, so the refinement aims
/// below the bound the final check holds the table to.
fn rotation_span_holds(track: &RotationChannel, a: f64, b: f64) -> bool {
    let mut row = vec![0f32; row_len(0, 1)];
    store_rotation(&mut row, 0, 0, &rotation_hermite_numbers(track, a, b));
    near_unit(&row, 0, 0)
        && CHECK_AT.iter().all(|u| {
            let t = a + (b - a) * u;
            let got = tabulated_rotation(&row, 0, 0, hermite_weights(*u));
            // NaN (a rotation the table cannot hold) fails too.
            !(t > a && t < b) || angle_between(got, track.evaluate(t)) <= 0.5 * ROTATION_BOUND
        })
}

/// `knots` with a segment halved, again and again (up to 12 times), wherever a rotation
/// track's components are not close enough to a cubic for the table: a turn of more than
/// about 0.3 rad in a segment, or a sharp change of angular velocity. What still misses
/// after that is evaluated exactly (the final check).
fn refine_for_rotations(knots: Vec<f64>, tracks: &[&RotationChannel], max_segments: usize) -> Vec<f64> {
    if tracks.is_empty() {
        return knots;
    }
    let mut out: Vec<f64> = Vec::with_capacity(knots.len());
    let mut pending: Vec<(f64, f64, u32)> = knots.windows(2).rev().map(|w| (w[0], w[1], 0)).collect();
    while let Some((a, b, depth)) = pending.pop() {
        let mid = 0.5 * (a + b);
        let split = depth < 12
            && mid > a
            && mid < b
            && out.len() + pending.len() < max_segments
            && !tracks.iter().all(|t| rotation_span_holds(t, a, b));
        if split {
            pending.push((mid, b, depth + 1));
            pending.push((a, mid, depth + 1));
        } else {
            out.push(a);
        }
    }
    out.extend(knots.last());
    out
}

/// Rotation track `r`'s rotation from its stored `f32` numbers in `row` (after `scalars`
/// channels) at weights `w`: the components' Hermite as the runtime computes it,
/// normalized in `f64`.
fn tabulated_rotation(row: &[f32], scalars: usize, r: usize, w: [f32; 3]) -> DQuat {
    let at = |j: usize, k: usize| row[rotation_slot(scalars, r, j, k)];
    let c = |k: usize| rotation_lanes::component(at(0, k), at(1, k), at(2, k), at(3, k), w) as f64;
    DQuat::from_xyzw(c(1), c(2), c(3), c(0)).normalize()
}

/// Whether track `r`'s tabulated components in `row` have a length squared within
/// [`rotation_lanes::TABLE_UNIT`] of 1 at every `u` in `[0, 1]`, so that the runtime's one
/// Newton step normalizes them. The bound covers the whole segment: the components are a
/// cubic Bezier curve with control points `P0 = p0`, `P1 = p0 + m0 / 3`, `P2 = p1 - m1 / 3`,
/// `P3 = p1`, so the length squared is a polynomial of degree 6 whose Bernstein
/// coefficients `b_k = sum over i + j = k of C(3, i) C(3, j) / C(6, k) Pi.Pj` bound it from
/// both sides (computed in `f64` from the stored `f32`; the runtime's rounding adds
/// about `1e-7`).
fn near_unit(row: &[f32], scalars: usize, r: usize) -> bool {
    let at = |j: usize| -> [f64; 4] { std::array::from_fn(|k| row[rotation_slot(scalars, r, j, k)] as f64) };
    let (p0, dp, m0, m1) = (at(0), at(1), at(2), at(3));
    let control: [[f64; 4]; 4] = [
        p0,
        std::array::from_fn(|k| p0[k] + m0[k] / 3.0),
        std::array::from_fn(|k| p0[k] + dp[k] - m1[k] / 3.0),
        std::array::from_fn(|k| p0[k] + dp[k]),
    ];
    let dot = |i: usize, j: usize| (0..4).map(|k| control[i][k] * control[j][k]).sum::<f64>();
    const CHOOSE3: [f64; 4] = [1.0, 3.0, 3.0, 1.0];
    const CHOOSE6: [f64; 7] = [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0];
    (0..7usize).all(|k| {
        let b: f64 = (k.saturating_sub(3)..=k.min(3))
            .map(|i| CHOOSE3[i] * CHOOSE3[k - i] * dot(i, k - i))
            .sum::<f64>()
            / CHOOSE6[k];
        (b - 1.0).abs() <= rotation_lanes::TABLE_UNIT
    })
}

/// Write track `r`'s numbers `h` (per Hermite number, `w x y z`) into `row`.
fn store_rotation(row: &mut [f32], scalars: usize, r: usize, h: &[[f64; 4]; 4]) {
    for (j, part) in h.iter().enumerate() {
        for (k, v) in part.iter().enumerate() {
            row[rotation_slot(scalars, r, j, k)] = *v as f32;
        }
    }
}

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
        let rotations = clip.rotations().to_vec();
        let mut exact: Vec<usize> = Vec::new();
        let mut exact_rotations: Vec<usize> = Vec::new();
        let (a, b) = range;
        let max_segments = TABLE_LIMIT_BYTES / (4 * row_len(n, rotations.len()).max(1));
        let mut knots: Vec<f64> = vec![a, b];
        // Merge a track's breakpoints into the knots; false when they would be too many.
        let merge = |points: Option<Vec<f64>>, knots: &mut Vec<f64>| -> bool {
            let Some(points) = points else { return false };
            let mut merged = Vec::with_capacity(knots.len() + points.len());
            merged.extend_from_slice(knots);
            merged.extend(points);
            merged.sort_by(f64::total_cmp);
            merged.dedup();
            if merged.len() > max_segments + 1 {
                return false;
            }
            *knots = merged;
            true
        };
        if a < b {
            for (c, ch) in channels.iter().enumerate() {
                // A formula, or weighted (Bezier) spans, which no cubic row holds: exact.
                let weighted = ch
                    .as_keyframe()
                    .is_some_and(|k| k.keys().iter().any(crate::Key::is_weighted));
                if matches!(ch, AnyChannel::Expression(_))
                    || weighted
                    || !merge(ch.breakpoints(a, b, max_segments), &mut knots)
                {
                    exact.push(c);
                }
            }
            for (r, track) in rotations.iter().enumerate() {
                if !merge(track.breakpoints(a, b, max_segments), &mut knots) {
                    exact_rotations.push(r);
                }
            }
        }
        knots.dedup();
        let tabulated: Vec<&RotationChannel> = rotations
            .iter()
            .enumerate()
            .filter(|(r, _)| !exact_rotations.contains(r))
            .map(|(_, t)| t)
            .collect();
        let knots = refine_for_rotations(knots, &tabulated, max_segments);
        let segments = knots.len().saturating_sub(1);
        let inv_len: Vec<f64> = knots.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        let row_len = row_len(n, rotations.len());
        let mut table = vec![0.0f32; segments * row_len];
        for (k, w) in knots.windows(2).enumerate() {
            let row = &mut table[k * row_len..(k + 1) * row_len];
            for (c, ch) in channels.iter().enumerate() {
                if exact.contains(&c) {
                    continue;
                }
                let h = hermite_numbers(ch, w[0], w[1]);
                for (j, v) in h.iter().enumerate() {
                    row[j * n + c] = *v as f32;
                }
            }
            for (r, track) in rotations.iter().enumerate() {
                if !exact_rotations.contains(&r) {
                    store_rotation(row, n, r, &rotation_hermite_numbers(track, w[0], w[1]));
                }
            }
            // Padding lanes of the last block: a unit quaternion standing still, so their
            // (discarded) lanes compute like the others.
            for r in rotations.len()..rotations.len().next_multiple_of(8) {
                store_rotation(row, n, r, &[[1.0, 0.0, 0.0, 0.0], [0.0; 4], [0.0; 4], [0.0; 4]]);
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
            rotations,
            exact,
            exact_rotations,
            folds: Folds::default(),
        };
        compiled.check();
        compiled.folds = Folds::new(range, compiled.plan_fold(0), compiled.plan_fold(1));
        compiled
    }

    /// How side `side` (0 before the range, 1 after) folds: into the mode most of the
    /// tabulated channels and tracks repeat the range with (`cycle` or `bounce` over key
    /// times exactly the range's ends); those that hold one value fold under either; the
    /// rest are evaluated exactly there. No fold when nothing would fold.
    fn plan_fold(&self, side: usize) -> SideFold {
        let range = Some(self.range);
        // The mode a channel's side asks for; `None` for one that holds a single value.
        let wants = |key_range: Option<(f64, f64)>, modes: (Extrapolation, Extrapolation)| -> Option<FoldMode> {
            let mode = if side == 0 { modes.0 } else { modes.1 };
            let linear = modes.0 == Extrapolation::Linear || modes.1 == Extrapolation::Linear;
            match key_range {
                None => None,
                Some((t0, t1)) if t0 == t1 && !linear => None,
                k if k == range => Some(FoldMode::of(mode)),
                _ => Some(FoldMode::None),
            }
        };
        let scalars: Vec<(usize, Option<FoldMode>)> = (0..self.channels.len())
            .filter(|c| !self.exact.contains(c))
            .map(|c| {
                let ch = &self.channels[c];
                (c, wants(ch.key_range(), ch.extrapolation()))
            })
            .collect();
        let tracks: Vec<(usize, Option<FoldMode>)> = (0..self.rotations.len())
            .filter(|r| !self.exact_rotations.contains(r))
            .map(|r| {
                let track = &self.rotations[r];
                let times = track.times();
                let key_range = times.first().map(|&t0| (t0, times[times.len() - 1]));
                (r, wants(key_range, track.extrapolation()))
            })
            .collect();
        let wanted = || scalars.iter().chain(&tracks).map(|(_, m)| *m);
        let count = |mode: FoldMode| wanted().filter(|&m| m == Some(mode)).count();
        let (cycle, bounce) = (count(FoldMode::Cycle), count(FoldMode::Bounce));
        // Fold when something repeats the range, or when everything holds one value.
        let holds = wanted().filter(Option::is_none).count();
        let moves = wanted().count() - holds;
        if cycle + bounce == 0 && (holds == 0 || moves > 0) {
            return SideFold::default();
        }
        let mode = if bounce > cycle {
            FoldMode::Bounce
        } else {
            FoldMode::Cycle
        };
        let misfits = |list: &[(usize, Option<FoldMode>)]| -> Vec<usize> {
            list.iter()
                .filter(|(_, m)| m.is_some_and(|m| m != mode))
                .map(|(i, _)| *i)
                .collect()
        };
        SideFold {
            mode,
            exact: misfits(&scalars),
            exact_rotations: misfits(&tracks),
        }
    }

    /// Hold every tabulated segment to the bound at its quarter points; a channel that
    /// misses anywhere (a knot a rounding away from its true place, a value too large for
    /// `f32`) is evaluated exactly from then on.
    fn check(&mut self) {
        let n = self.channels.len();
        let row_len = row_len(n, self.rotations.len());
        let mut failed: Vec<usize> = Vec::new();
        let mut failed_rotations: Vec<usize> = Vec::new();
        for k in 0..self.inv_len.len() {
            let (a, b) = (self.knots[k], self.knots[k + 1]);
            for u in CHECK_AT {
                let t = a + (b - a) * u;
                if !(t > a && t < b) {
                    continue;
                }
                let w = hermite_weights((t - a) * self.inv_len[k]);
                let row = &self.table[k * row_len..(k + 1) * row_len];
                for c in 0..n {
                    if self.exact.contains(&c) || failed.contains(&c) {
                        continue;
                    }
                    let got = hermite_value(row[c], row[n + c], row[2 * n + c], row[3 * n + c], w);
                    if !within_bound(got as f64, self.channels[c].evaluate(t)) {
                        failed.push(c);
                    }
                }
                for (r, track) in self.rotations.iter().enumerate() {
                    if self.exact_rotations.contains(&r) || failed_rotations.contains(&r) {
                        continue;
                    }
                    let got = tabulated_rotation(row, n, r, w);
                    let error = angle_between(got, track.evaluate(t));
                    // Half the bound at the check points, as the refinement aimed (the
                    // error between them is larger); NaN fails too; and a length the one
                    // Newton step of the runtime normalizes.
                    if error.is_nan() || error > 0.5 * ROTATION_BOUND || !near_unit(row, n, r) {
                        failed_rotations.push(r);
                    }
                }
            }
        }
        self.exact.extend(failed);
        self.exact.sort_unstable();
        self.exact_rotations.extend(failed_rotations);
        self.exact_rotations.sort_unstable();
    }
}
