//! Compiling: cutting a clip at every channel's knots into the segment table of
//! [`CompiledClip`] (the runtime form, [`crate::runtime::compiled`]), checked against the
//! `f64` channels before it is handed out.

use glam::DQuat;

use crate::channel::Cursor;
use crate::clip::{AnyChannel, Clip};
use crate::extrapolation::Extrapolation;
use crate::extrapolation::Query;
use crate::offline::rotation_rows::{self, near_unit, tabulated_rotation, CHECK_AT, ROTATION_BOUND};
use crate::rotation::{angle_between, RotationChannel};
use crate::runtime::compiled::{
    hermite_weights, row_len, CompiledClip, GridCell, LineAlignedTable, RotationRows, RowLayout, GRID_CELLS_MAX,
    GRID_CELLS_PER_SEGMENT,
};
use crate::runtime::fold::{FoldMode, Folds, SideFold};
use crate::runtime::scalar_rows::{scalar_slot, tabulated_scalar};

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

/// Two values of a column the same to 1e-12 (relative, above 1): what a knot or a seam
/// needs to be played from either side of it.
fn agree(x: f64, y: f64) -> bool {
    (x - y).abs() <= 1e-12 * (1.0 + y.abs())
}

/// [`agree`] for rotations: within 1e-12 rad.
fn turns_agree(p: DQuat, q: DQuat) -> bool {
    angle_between(p, q) <= 1e-12
}

impl CompiledClip {
    /// Compile a clip: the only way to the playback form. The rotation tracks take the
    /// rows that read fewer bytes a sample, unless that table would be more than twice the
    /// other's ([`RotationRows`]; [`rotation_rows`](Self::rotation_rows) tells which).
    pub fn compile(clip: &Clip) -> CompiledClip {
        Self::compile_rows(clip, None)
    }

    /// [`compile`](Self::compile) with the rotation tracks tabulated as `rows` (say, cubic
    /// rows for the smaller table where memory matters more than the bytes read a sample).
    pub fn compile_as(clip: &Clip, rows: RotationRows) -> CompiledClip {
        Self::compile_rows(clip, Some(rows))
    }

    fn compile_rows(clip: &Clip, rows: Option<RotationRows>) -> CompiledClip {
        let range = clip.range();
        let n = clip.len();
        let channels = clip.channels().to_vec();
        let rotations = clip.rotations().to_vec();
        let mut exact: Vec<usize> = Vec::new();
        let mut exact_rotations: Vec<usize> = Vec::new();
        let (a, b) = range;
        // Cubic rows are the longer: the limit holds for either kind.
        let max_segments = TABLE_LIMIT_BYTES / (4 * row_len(n, rotations.len(), RotationRows::Cubic).max(1));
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
        let (rotation_rows, knots) = rotation_rows::choose(knots, &tabulated, n, rotations.len(), max_segments, rows);
        let segments = knots.len().saturating_sub(1);
        let inv_len: Vec<f64> = knots.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        let layout = RowLayout {
            scalars: n,
            rotations: rotations.len(),
            rows: rotation_rows,
        };
        let row_len = layout.len();
        let mut table = LineAlignedTable::zeros(segments * row_len);
        for (k, w) in knots.windows(2).enumerate() {
            let row = &mut table[k * row_len..(k + 1) * row_len];
            for (c, ch) in channels.iter().enumerate() {
                if exact.contains(&c) {
                    continue;
                }
                let h = hermite_numbers(ch, w[0], w[1]);
                for (j, v) in h.iter().enumerate() {
                    row[scalar_slot(c, j)] = *v as f32;
                }
            }
            for (r, track) in rotations.iter().enumerate() {
                if !exact_rotations.contains(&r) {
                    rotation_rows::tabulate(row, layout, r, track, (w[0], w[1]));
                }
            }
            for r in rotations.len()..layout.padded_rotations() {
                rotation_rows::pad(row, layout, r);
            }
        }
        let shortest = knots.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let wanted = if shortest > 0.0 {
            let per_shortest = (b - a) / shortest;
            // Knots a whole number of shortest segments apart (uniform ones: frames) get a
            // cell a segment, not one more for the division's rounding: then a cell is its
            // segment (`grid_direct`).
            let whole = per_shortest.round();
            if (per_shortest - whole).abs() <= 1e-9 * whole {
                whole
            } else {
                per_shortest.ceil()
            }
        } else {
            1.0
        };
        // A cell a segment at least, unless that passes the cap (more than a million
        // segments: a long raw channel): then cells hold several knots and the search scans.
        let most = (GRID_CELLS_PER_SEGMENT * segments.max(1)).min(GRID_CELLS_MAX);
        let cells = (wanted as usize).clamp(segments.max(1).min(most), most);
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
        // A cell's start may round to just before its knot: then it starts in the segment
        // before, which the neighbour test still finds.
        let grid_direct = grid_single
            && grid.iter().enumerate().all(|(j, cell)| {
                let k = cell.segment as usize;
                k == j || k + 1 == j
            });
        let mut compiled = CompiledClip {
            range,
            knots,
            inv_len,
            held: Vec::new(),
            knot_continuous: Vec::new(),
            seam_plays: [false; 2],
            grid,
            grid_scale,
            grid_single,
            grid_direct,
            table,
            channels,
            rotations,
            rotation_rows,
            row_len,
            exact,
            exact_rotations,
            folds: Folds::default(),
        };
        compiled.check();
        compiled.held = compiled.held_times();
        let last = compiled.knots.len().saturating_sub(1);
        compiled.knot_continuous = (0..=last)
            .map(|k| k > 0 && k < last && compiled.continuous_at(compiled.knots[k]))
            .collect();
        compiled.folds = Folds::new(range, compiled.plan_fold(0), compiled.plan_fold(1));
        compiled.seam_plays =
            [&compiled.folds.before, &compiled.folds.after].map(|side| compiled.seams_join(side.mode));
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
        let mut failed: Vec<usize> = Vec::new();
        let mut failed_rotations: Vec<usize> = Vec::new();
        for k in 0..self.inv_len.len() {
            let (a, b) = (self.knots[k], self.knots[k + 1]);
            let row = self.row(k);
            let times: Vec<f64> = CHECK_AT
                .iter()
                .map(|u| a + (b - a) * u)
                .filter(|&t| t > a && t < b)
                .collect();
            if times.is_empty() {
                continue;
            }
            // A length the runtime normalizes, anywhere in the segment (a bound over all of
            // it: once per segment, not per check point), and for a linear row a turn its
            // chord can follow.
            for r in 0..self.rotations.len() {
                if !self.exact_rotations.contains(&r)
                    && !failed_rotations.contains(&r)
                    && (!near_unit(row, self.layout(), r)
                        || !rotation_rows::follows_turn(&self.rotations[r], a, b, self.rotation_rows))
                {
                    failed_rotations.push(r);
                }
            }
            for t in times {
                let w = hermite_weights(self.fraction_in(k, t));
                for c in 0..n {
                    if self.exact.contains(&c) || failed.contains(&c) {
                        continue;
                    }
                    let got = tabulated_scalar(row, c, w);
                    if !within_bound(got as f64, self.channels[c].evaluate(t)) {
                        failed.push(c);
                    }
                }
                for (r, track) in self.rotations.iter().enumerate() {
                    if self.exact_rotations.contains(&r) || failed_rotations.contains(&r) {
                        continue;
                    }
                    let got = tabulated_rotation(row, self.layout(), r, w);
                    let error = angle_between(got, track.evaluate(t));
                    // Half the bound at the check points, as the refinement aimed (the
                    // error between them is larger); NaN fails too.
                    if error.is_nan() || error > 0.5 * ROTATION_BOUND {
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

    /// Whether every tabulated channel and track is continuous at `t`: its left limit
    /// agrees with its value ([`agree`]).
    fn continuous_at(&self, t: f64) -> bool {
        let mut cursor = Cursor::default();
        self.every_tabulated(
            |_, ch| agree(ch.sample(t, Query::ValueLeft, &mut cursor), ch.evaluate(t)),
            |_, track| turns_agree(track.evaluate_left(t), track.evaluate(t)),
        )
    }

    /// Whether the copies of a side folding as `mode` join continuously at their seams, for
    /// every tabulated column: a bounce's end to itself (continuous at the range's end), a
    /// cycle's end to its start too (the values at both ends agree). Times at a seam then
    /// play its value from the table (`CompiledClip::at_seam`).
    fn seams_join(&self, mode: FoldMode) -> bool {
        let (a, b) = self.range;
        // (A range of no length folds nothing: its sides' modes are `None`.)
        mode != FoldMode::None
            && self.continuous_at(b)
            && (mode == FoldMode::Bounce
                || self.every_tabulated(
                    |_, ch| agree(ch.evaluate(a), ch.evaluate(b)),
                    |_, track| turns_agree(track.evaluate(a), track.evaluate(b)),
                ))
    }

    /// Per segment, the times it plays ([`CompiledClip::held`]): from its first knot where
    /// a time on it plays from the row, else from the number after it.
    fn held_times(&self) -> Vec<[f64; 2]> {
        let from = |k: usize, start: f64| if self.plays_on_knot(k) { start } else { start.next_up() };
        self.knots
            .windows(2)
            .enumerate()
            .map(|(k, w)| [from(k, w[0]), w[1]])
            .collect()
    }

    /// Whether a time exactly on segment `k`'s first knot may play from its row at `u = 0`:
    /// every tabulated column's start within the bound of its exact value there. A row
    /// starts at the value on its knot (a key's value is its right limit, a jump's later
    /// key), so this holds; checked, so that a tabulation that ever did not would cost
    /// speed at that knot, not the bound.
    fn plays_on_knot(&self, k: usize) -> bool {
        let (t, row) = (self.knots[k], self.row(k));
        let w = hermite_weights(0.0);
        self.every_tabulated(
            |c, ch| {
                let got = tabulated_scalar(row, c, w);
                within_bound(got as f64, ch.evaluate(t))
            },
            |r, track| {
                angle_between(tabulated_rotation(row, self.layout(), r, w), track.evaluate(t)) <= 0.5 * ROTATION_BOUND
            },
        )
    }

    /// Whether `scalar` holds for every tabulated channel and `rotation` for every
    /// tabulated track (each with its index), those evaluated exactly left out.
    fn every_tabulated(
        &self,
        mut scalar: impl FnMut(usize, &AnyChannel) -> bool,
        mut rotation: impl FnMut(usize, &RotationChannel) -> bool,
    ) -> bool {
        let tabulated = |exact: &[usize], i: &usize| !exact.contains(i);
        (0..self.channels.len())
            .filter(|c| tabulated(&self.exact, c))
            .all(|c| scalar(c, &self.channels[c]))
            && (0..self.rotations.len())
                .filter(|r| tabulated(&self.exact_rotations, r))
                .all(|r| rotation(r, &self.rotations[r]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runtime::compiled::CompiledInstance;
    use crate::{Channel, Key, Playback};

    #[test]
    fn times_on_knots_play_their_segments_start() {
        // `a` keyed every 0.25 s over the 3 s range; `b` keyed over its first second and
        // cycled (copies inside the range); `c` jumps at 1.5 s, where its value is the later
        // key, 3.
        let a = Channel::from_keys((0..=12).map(|i| Key::new(i as f64 * 0.25, (i as f64).sin()))).unwrap();
        let b = Channel::from_keys([Key::new(0.0, 0.0), Key::new(0.5, 2.0), Key::new(1.0, 0.0)])
            .unwrap()
            .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle);
        let jump = [
            Key::new(0.0, 0.0),
            Key::new(1.5, 1.0),
            Key::new(1.5, 3.0),
            Key::new(3.0, 0.0),
        ];
        let c = Channel::from_keys(jump).unwrap();
        let mut clip = Clip::new((0.0, 3.0));
        for (name, channel) in [("a", &a), ("b", &b), ("c", &c)] {
            clip.push(name, channel.clone()).unwrap();
        }
        let compiled = CompiledClip::compile(&clip);
        assert_eq!(compiled.exact_channels(), 0);
        let (mut ctx, mut pose) = (CompiledInstance::default(), [0f32; 3]);
        let last = compiled.knots.len() - 1;
        for (k, &t) in compiled.knots.iter().enumerate() {
            // Every knot plays its segment's start but the range's end, where none starts.
            let (found, _) = compiled.locate(&mut ctx, t);
            assert_eq!(found.map(|(k, _)| k), (k < last).then_some(k), "t = {t}");
            compiled.pose_at(t, &mut ctx, &mut pose).unwrap();
            for (c, channel) in [&a, &b, &c].iter().enumerate() {
                let exact = channel.evaluate(t);
                assert!(
                    within_bound(pose[c] as f64, exact),
                    "t = {t}, channel {c}: {} vs {exact}",
                    pose[c]
                );
            }
        }
        assert_eq!(c.evaluate(1.5), 3.0);
        // A row whose start is not the value on its knot (here the jump's earlier key) sends
        // that knot to the exact path.
        let k = compiled.knots.iter().position(|&t| t == 1.5).unwrap();
        let mut broken = compiled.clone();
        // Channel 2's `p0` in the row (a row starts with every channel's `p0`).
        broken.table[k * broken.row_len + 2] = 1.0;
        assert!(compiled.plays_on_knot(k) && !broken.plays_on_knot(k));
        broken.held = broken.held_times();
        let mut ctx = CompiledInstance::default();
        assert_eq!(broken.locate(&mut ctx, 1.5).0, None, "the knot goes exact");
        assert_eq!(broken.locate(&mut ctx, 1.5f64.next_up()).0.map(|(k, _)| k), Some(k));
        broken.pose_at(1.5, &mut ctx, &mut pose).unwrap();
        assert_eq!(pose[2], 3.0, "the jump's later key, exactly");
    }

    #[test]
    fn a_folded_time_near_a_seam_goes_exact_across_a_segment_shorter_than_its_slack() {
        let clip = {
            let mut clip = Clip::new((0.0, 3.0));
            let keys = (0..=12).map(|i| Key::new(i as f64 * 0.25, (i as f64).sin()));
            clip.push("a", Channel::from_keys(keys).unwrap()).unwrap();
            clip
        };
        let mut compiled = CompiledClip::compile(&clip);
        assert!(!compiled.knot_continuous[0] && compiled.knot_continuous[1]);
        // A first segment one unit in the last place long: a time on knot 1 is within a
        // slack of 1e-12 of knot 0, the seam, as well as of its own continuous knot.
        compiled.knots[1] = f64::from_bits(compiled.knots[0].to_bits() + 1);
        let local = compiled.knots[1];
        assert!(!compiled.continuous_near(1, local, 1e-12));
        assert!(compiled.continuous_near(1, local, 0.0));
    }

    #[test]
    fn seams_of_copies_that_join_play_from_the_table() {
        // `closed` loops continuously over (0, 2) (its ends agree); `open` climbs from 0
        // to 1, so its cycle's copies jump at every seam, and its bounce's do not.
        let closed = Channel::from_keys([Key::new(0.0, 1.0), Key::new(1.0, 3.0), Key::new(2.0, 1.0)]).unwrap();
        let open = Channel::from_keys([Key::new(0.0, 0.0), Key::new(2.0, 1.0)]).unwrap();
        for mode in [Extrapolation::Cycle, Extrapolation::Bounce] {
            for (channel, joins) in [(&closed, true), (&open, mode == Extrapolation::Bounce)] {
                let channel = channel.clone().with_extrapolation(mode, mode);
                let mut clip = Clip::new((0.0, 2.0));
                clip.push("x", channel.clone()).unwrap();
                let compiled = CompiledClip::compile(&clip);
                assert_eq!(compiled.fold_modes(), (FoldMode::of(mode), FoldMode::of(mode)));
                assert_eq!(compiled.seam_plays, [joins; 2], "{mode:?}");
                // Seams of copies before and after the range, and a rounding past one.
                for t in [-4.0, -2.0, 4.0, 6.0, 10.0, 6.0 + 1e-15] {
                    let (found, _) = compiled.locate(&mut CompiledInstance::default(), t);
                    assert_eq!(found.is_some(), joins, "{mode:?} at {t}");
                    let mut pose = [0f32];
                    compiled
                        .pose_at(t, &mut CompiledInstance::default(), &mut pose)
                        .unwrap();
                    let exact = channel.evaluate(t);
                    assert!(
                        within_bound(pose[0] as f64, exact),
                        "{mode:?} at {t}: {} vs {exact}",
                        pose[0]
                    );
                }
            }
        }
    }

    #[test]
    fn the_grid_finds_the_segment_of_every_knot() {
        // Ranges and key spacings that are not round numbers, so some knots fall on a
        // grid cell's edge and the cell's product rounds them into a neighbour.
        let mut unit = crate::test_units::units(11);
        let (mut checked, mut direct) = (0, 0);
        for _ in 0..300 {
            let (a, length) = (10.0 * unit() - 5.0, 0.1 + 4.0 * unit());
            let keys = 2 + (unit() * 40.0) as usize;
            let times: Vec<f64> = (0..keys).map(|i| a + length * i as f64 / (keys - 1) as f64).collect();
            let channel = Channel::from_keys(times.iter().map(|&t| Key::new(t, t.sin()))).unwrap();
            let mut clip = Clip::new((a, a + length));
            clip.push("x", channel).unwrap();
            let compiled = CompiledClip::compile(&clip);
            direct += usize::from(compiled.grid_direct);
            let knots = &compiled.knots;
            for (k, &t) in knots[..knots.len() - 1].iter().enumerate() {
                let found = compiled.segment_from_grid(&mut CompiledInstance::default(), t);
                assert_eq!(found, Some(k), "knot {k} at {t} of the range ({a}, {})", a + length);
                // A rounding below the knot, and a time inside the segment: each found by
                // its own interval, not by the grid's cells.
                let inside = (t + (knots[k + 1] - t) * unit()).clamp(t, knots[k + 1].next_down());
                for (time, expected) in [(t.next_down(), k.checked_sub(1)), (inside, Some(k))] {
                    let found = compiled.segment_from_grid(&mut CompiledInstance::default(), time);
                    assert_eq!(
                        found, expected,
                        "{time} near knot {k} at {t} (direct {})",
                        compiled.grid_direct
                    );
                }
                checked += 1;
            }
        }
        assert!(checked > 3000, "{checked} knots");
        // Uniform knots: most grids are direct (a cell a segment), and were checked so.
        assert!(direct > 150, "{direct} direct grids of 300");
    }
}
