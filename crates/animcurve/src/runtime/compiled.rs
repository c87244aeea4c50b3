//! The compiled playback form of a clip: read-only, compact, fast to sample.
//!
//! [`CompiledClip::compile`] (the offline side, [`crate::offline::compile`]) is the only way in. It cuts the clip's play range at every
//! time where any channel has a key (or a sample, or a key of a cycled copy): between two
//! such *knots* every channel is a single cubic, which its values and slopes at the two
//! ends give exactly (the Hermite form). The table stores, segment by segment, those four
//! numbers for every channel as `f32`, channel after channel (structure of arrays). So a
//! time needs one segment search and one set of Hermite weights for the whole clip, and
//! each channel is then four multiply-adds on contiguous data, eight channels at a time.
//! Each instance owns a [`CompiledInstance`]: the segment it was last on and the copy of
//! the range it last played in, 24 bytes (whatever the number of channels). It plays through [`Playback`](crate::runtime::Playback).
//!
//! What the table cannot hold exactly is evaluated on the channels themselves, in `f64`:
//! times outside the play range (except copies of it, folded in: [`fold`](crate::runtime::fold)),
//! times exactly on a knot (so keys, jumps and seams have the contract's values), NaN and
//! infinities, expression channels, and any channel whose tabulated segments fail the
//! check made at compile time. Everything else is within
//! `1e-5` relative plus `1e-6` absolute of the `f64` channels (a property test checks it).
//!
//! ```
//! use animcurve::{Channel, Clip, Key, Extrapolation::Cycle, compiled::CompiledClip};
//! let mut clip = Clip::new((0.0, 1.0));
//! clip.push("x", Channel::from_keys([Key::new(0.0, 0.0), Key::new(0.5, 1.0), Key::new(1.0, 0.0)])
//!     .unwrap().with_extrapolation(Cycle, Cycle)).unwrap();
//! let compiled = CompiledClip::compile(&clip);
//! use animcurve::runtime::Playback;
//! let mut instance = compiled.instance();
//! let mut pose = vec![0.0f32; compiled.len()];
//! compiled.pose_at(10.25, &mut instance, &mut pose).unwrap();
//! assert!((pose[0] as f64 - clip.channels()[0].evaluate(10.25)).abs() < 1e-6);
//! compiled.pose_at(0.3, &mut instance, &mut pose).unwrap();
//! assert!((pose[0] as f64 - clip.channels()[0].evaluate(0.3)).abs() < 1e-6);
//! ```

use crate::clip::AnyChannel;
use crate::rotation::RotationChannel;
pub use crate::runtime::fold::FoldMode;
use crate::runtime::fold::{CopyMap, Folds, Place};
use crate::runtime::row_order::{blend_order, rows_leave_the_cache, MAX_CHUNK, NO_SEGMENT};
pub use crate::runtime::table::RotationRows;
pub(crate) use crate::runtime::table::{
    blend, blend_group, blend_with, group_weights, hermite_weights, rotation_blocks, row_len, LineAlignedTable,
    RowLayout, Weights,
};
use crate::runtime::{write_rotation, PlaybackError};

/// A clip compiled for playback. Build it with [`CompiledClip::compile`].
#[derive(Clone, Debug)]
pub struct CompiledClip {
    pub(crate) range: (f64, f64),
    /// Sorted knot times, the play range's ends included; segment `k` is the half-open
    /// interval `[knots[k], knots[k + 1])`.
    pub(crate) knots: Vec<f64>,
    /// `1 / (knots[k + 1] - knots[k])`.
    pub(crate) inv_len: Vec<f64>,
    /// Per segment, the times it plays, `[from, end)`: `end` its second knot, `from` its
    /// first where a time exactly on that knot plays from its row (at `u = 0`, within the
    /// bound of every tabulated column; checked at compile time, as a row starts at the
    /// value on its knot), else the number after it, so a time on that knot takes the
    /// exact path. Side by side, what a time is tested against is one load.
    pub(crate) held: Vec<[f64; 2]>,
    /// Per knot, whether every tabulated column is continuous there (its left limit is its
    /// value), so a folded time a rounding away from it may play either side; false at the
    /// play range's ends, the copies' seams.
    pub(crate) knot_continuous: Vec<bool>,
    /// Per side (before, after the range), whether a folded time at or a rounding away
    /// from a seam of its copies plays the seam's value from the table (every tabulated
    /// column continuous across the seam): see [`at_seam`](Self::at_seam).
    pub(crate) seam_plays: [bool; 2],
    /// A uniform grid over the play range, cells no longer than the shortest segment (within
    /// a cap), so a random time costs a multiply, one cell and one comparison.
    pub(crate) grid: Vec<GridCell>,
    pub(crate) grid_scale: f64,
    /// No grid cell holds more than one knot (the grid was not capped), so the cell and
    /// its split name the segment without a scan.
    pub(crate) grid_single: bool,
    /// Cell `j` starts in segment `j` or, by a rounding, the one before (uniform knots: a
    /// cell a segment), so the cell names the segment without a load of the grid, the
    /// neighbour test finishing a rounding's.
    pub(crate) grid_direct: bool,
    /// Per segment a row of [`row_len`](Self::row_len) numbers: the channels' `p0`,
    /// `p1 - p0`, `m0`, `m1`, eight channels to a group
    /// ([`scalar_slot`](crate::runtime::scalar_rows::scalar_slot)); then the rotation
    /// tracks' numbers ([`RowLayout::slot`]). Storing the change rather than `p1`
    /// keeps the `f32` rounding proportional to how much the curve moves in the segment,
    /// not to how large its values are.
    pub(crate) table: LineAlignedTable,
    /// The channels, for what the table does not hold.
    pub(crate) channels: Vec<AnyChannel>,
    /// The rotation tracks: their components are table columns after the channels.
    pub(crate) rotations: Vec<RotationChannel>,
    /// How the rotation tracks' blocks are tabulated.
    pub(crate) rotation_rows: RotationRows,
    /// Numbers in one segment's row, `layout().len()` (kept, not recomputed per pose).
    pub(crate) row_len: usize,
    /// Channels always evaluated exactly (formulas, too many knots, failed the check).
    pub(crate) exact: Vec<usize>,
    /// Rotation tracks always evaluated exactly.
    pub(crate) exact_rotations: Vec<usize>,
    /// How times beyond the play range fold into it (and what each side evaluates exactly).
    pub(crate) folds: Folds,
}

/// One cell of the segment grid: the segment holding the cell's start, and the next knot
/// if it falls inside the cell (`+inf` otherwise): past it, the following segment.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GridCell {
    pub(crate) split: f64,
    pub(crate) segment: u32,
}

/// The grid has at most this many cells per segment (and per clip): beyond it, cells may
/// hold several knots and a short scan finishes the search.
pub(crate) const GRID_CELLS_PER_SEGMENT: usize = 16;
pub(crate) const GRID_CELLS_MAX: usize = 1 << 20;

/// One instance's playback state for a [`CompiledClip`]: the segment it was last on and,
/// once it has played beyond the range, the copy it was in (24 bytes in all). The clip
/// itself stays shared and read-only. Any instance works with any clip: a segment index
/// is checked against the clip's own knots before use, and a copy is taken only from the
/// clip that made it (its key names the clip's folds).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CompiledInstance {
    /// The segment it last played (`runtime/locate.rs` reads and moves it).
    pub(crate) segment: u32,
    /// The last copy's [`CopyMap`], its fields side by side (the offset as bits, so the
    /// instance stays `Eq`).
    copy_mirrored: bool,
    copy_key: u64,
    copy_offset: u64,
}

/// The former name of [`CompiledInstance`].
#[deprecated(
    since = "0.2.0",
    note = "renamed `CompiledInstance`: every playback form calls its per-instance state an instance"
)]
pub type CompiledContext = CompiledInstance;

impl CompiledInstance {
    #[inline(always)]
    pub(crate) fn copy(&self) -> CopyMap {
        CopyMap {
            key: self.copy_key,
            mirrored: self.copy_mirrored,
            offset: f64::from_bits(self.copy_offset),
        }
    }

    pub(crate) fn set_copy(&mut self, map: CopyMap) {
        (self.copy_key, self.copy_mirrored, self.copy_offset) = (map.key, map.mirrored, map.offset.to_bits());
    }

    /// Bytes this context holds.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<Self>()
    }
}

impl CompiledClip {
    /// Number of scalar channels.
    pub fn len(&self) -> usize {
        self.channels.len()
    }

    /// True without channels or rotation tracks.
    pub fn is_empty(&self) -> bool {
        self.channels.is_empty() && self.rotations.is_empty()
    }

    /// Number of rotation tracks.
    pub fn rotation_count(&self) -> usize {
        self.rotations.len()
    }

    /// Values in a pose: one per scalar channel, then four (`w x y z`) per rotation track.
    pub fn columns(&self) -> usize {
        self.channels.len() + 4 * self.rotations.len()
    }

    /// Where each number sits in one segment's row of the table.
    pub(crate) fn layout(&self) -> RowLayout {
        RowLayout {
            scalars: self.channels.len(),
            rotations: self.rotations.len(),
            rows: self.rotation_rows,
        }
    }

    /// Numbers in one segment's row of the table.
    #[inline(always)]
    pub(crate) fn row_len(&self) -> usize {
        debug_assert_eq!(self.row_len, self.layout().len());
        self.row_len
    }

    /// Segment `k`'s row of the table.
    #[inline(always)]
    pub(crate) fn row(&self, k: usize) -> &[f32] {
        let len = self.row_len();
        &self.table[k * len..(k + 1) * len]
    }

    /// Where time `local` lies in segment `k`, as a fraction `u` of it.
    #[inline(always)]
    pub(crate) fn fraction_in(&self, k: usize, local: f64) -> f64 {
        (local - self.knots[k]) * self.inv_len[k]
    }

    /// The clip's play range.
    pub fn range(&self) -> (f64, f64) {
        self.range
    }

    /// Bytes of the shared table and knots (the channels kept for exact evaluation are the
    /// clip's own and not counted).
    pub fn bytes(&self) -> usize {
        4 * self.table.len()
            + 8 * (self.knots.len() + self.inv_len.len())
            + 16 * self.held.len()
            + self.knot_continuous.len()
            + std::mem::size_of::<GridCell>() * self.grid.len()
            + 8 * (self.exact.len() + self.exact_rotations.len())
    }

    /// How many channels are always evaluated exactly rather than from the table.
    pub fn exact_channels(&self) -> usize {
        self.exact.len()
    }

    /// Number of segments (table rows).
    pub fn segments(&self) -> usize {
        self.inv_len.len()
    }

    /// How the table holds the rotation tracks (chosen at compile time).
    pub fn rotation_rows(&self) -> RotationRows {
        self.rotation_rows
    }

    /// How many rotation tracks are always evaluated exactly rather than from the table.
    pub fn exact_rotations(&self) -> usize {
        self.exact_rotations.len()
    }

    /// How a time before the play range (`before`) and after it plays: folded into the
    /// range from a cycled or mirrored copy, or (`FoldMode::None`) exactly, channel by
    /// channel. See [`fold`](crate::runtime::fold).
    pub fn fold_modes(&self) -> (FoldMode, FoldMode) {
        (self.folds.before.mode, self.folds.after.mode)
    }

    /// How many scalar channels and rotation tracks a side's copies evaluate exactly
    /// because they do not repeat the range there (`before`, then `after`).
    pub fn exact_on_folds(&self) -> [(usize, usize); 2] {
        [&self.folds.before, &self.folds.after].map(|s| (s.exact.len(), s.exact_rotations.len()))
    }

    /// A fresh per-instance context.
    #[deprecated(since = "0.2.0", note = "use `Playback::instance`")]
    pub fn context(&self) -> CompiledInstance {
        CompiledInstance::default()
    }

    /// Fill `pose` (one `f32` per channel, at most [`len`](Self::len) are written) for clip
    /// time `t`, using and updating `ctx`.
    #[deprecated(
        since = "0.2.0",
        note = "use `Playback::pose_at(t, instance, pose)`, the one shape of every playback form"
    )]
    pub fn sample(&self, ctx: &mut CompiledInstance, t: f64, pose: &mut [f32]) {
        self.sample_into(ctx, t, pose)
    }

    /// [`sample_into`](Self::sample_into) out of line, for [`pose_at`](Playback::pose_at)'s
    /// other cases (copies, exact columns, the exact path): its common case then keeps a
    /// small frame.
    #[inline(never)]
    fn sample_off_the_table(&self, ctx: &mut CompiledInstance, t: f64, pose: &mut [f32]) {
        self.sample_into(ctx, t, pose)
    }

    #[inline(always)]
    fn sample_into(&self, ctx: &mut CompiledInstance, t: f64, pose: &mut [f32]) {
        let n = self.columns();
        if pose.len() < n {
            // A short pose: the exact path fills what fits.
            self.finish(None, 0.0, t, Place::Inside, pose);
            return;
        }
        let (found, place) = self.locate(ctx, t);
        let u = found.map_or(0.0, |(k, local)| self.fraction_in(k, local));
        self.finish(found.map(|(k, _)| k), u, t, place, &mut pose[..n]);
    }

    /// Fill one pose per instance: `poses` holds `times.len()` rows of `len()` values, and
    /// `contexts` one context per time. The same numbers as [`sample`](Self::sample) per
    /// instance; done in chunks, first every instance's segment and weights (independent
    /// searches the processor overlaps), then the rows (in the table's order where the
    /// table is too large for the cache).
    #[deprecated(since = "0.2.0", note = "use `Playback::poses_at(times, instances, poses)`")]
    pub fn sample_many(&self, contexts: &mut [CompiledInstance], times: &[f64], poses: &mut [f32]) {
        self.sample_many_into(contexts, times, poses)
    }

    fn sample_many_into(&self, contexts: &mut [CompiledInstance], times: &[f64], poses: &mut [f32]) {
        let n = self.columns();
        if n == 0 {
            return;
        }
        let count = contexts.len().min(times.len()).min(poses.len() / n);
        self.sample_many_by(&mut contexts[..count], times, poses, rows_leave_the_cache(self.bytes()));
    }

    /// [`sample_many_into`](Self::sample_many_into) for `contexts.len()` instances (`times`
    /// and `poses` at least as long), blending by table row or not (`by_row`).
    fn sample_many_by(&self, contexts: &mut [CompiledInstance], times: &[f64], poses: &mut [f32], by_row: bool) {
        // The chunk's arrays are written before they are read, but Rust zeroes them first:
        // a small call gets small arrays.
        match contexts.len() {
            0..=32 => self.sample_chunks::<32>(contexts, times, poses, by_row),
            33..=256 => self.sample_chunks::<256>(contexts, times, poses, by_row),
            _ => self.sample_chunks::<MAX_CHUNK>(contexts, times, poses, by_row),
        }
    }

    /// [`sample_many`](Self::sample_many) over chunks of `CHUNK` instances (at most 1024,
    /// a multiple of 32): each chunk's segments and fractions first (independent searches
    /// the processor overlaps), then its blends (`by_row`: by table row, see
    /// [`row_order`](crate::runtime::row_order)), then what the exact path fills.
    fn sample_chunks<const CHUNK: usize>(
        &self,
        contexts: &mut [CompiledInstance],
        times: &[f64],
        poses: &mut [f32],
        by_row: bool,
    ) {
        const { assert!(CHUNK <= MAX_CHUNK && CHUNK.is_multiple_of(32)) };
        let n = self.columns();
        let mut found = [NO_SEGMENT; CHUNK];
        let mut places = [Place::Inside; CHUNK];
        let mut us = [0f64; CHUNK];
        let mut weights = [[0f32; 4]; CHUNK];
        let mut sorted = [0u16; CHUNK];
        let mut sequential = true;
        // Whether either side's copies leave columns to the exact pass: a chunk with a
        // time in a copy runs that pass if so (the pass asks each pose's own side),
        // rather than each time asking its side here (four instructions a pose in copies).
        let copies_exact = self.folds.exact_at(Place::Before) || self.folds.exact_at(Place::After);
        for (chunk, (contexts, poses)) in contexts.chunks_mut(CHUNK).zip(poses.chunks_mut(CHUNK * n)).enumerate() {
            let first = chunk * CHUNK;
            let mut exact_left = self.has_exact();
            for (j, context) in contexts.iter_mut().enumerate() {
                let (i, t) = (first + j, times[first + j]);
                let (hit, local) = if self.inside(t) {
                    places[j] = Place::Inside;
                    // Instances that played on from their last time hit their context; when
                    // the one before did not (times jumped), go straight to the grid.
                    let hit = if sequential {
                        let hit = self.segment_from_context(context, t);
                        sequential = hit.is_some();
                        match hit {
                            Some(k) => Some(k),
                            None => self.segment_from_grid(context, t),
                        }
                    } else {
                        let hit = self.segment_from_grid(context, t);
                        // Try the context again now and then, in case playback settled.
                        sequential = i % 16 == 0;
                        hit
                    };
                    (hit, t)
                } else {
                    let (hit, place) = self.locate_in_copy(context, t);
                    places[j] = place;
                    exact_left |= copies_exact;
                    (hit.map(|(k, _)| k), hit.map_or(t, |(_, local)| local))
                };
                found[j] = match hit {
                    Some(k) => {
                        us[j] = self.fraction_in(k, local);
                        k as u32
                    }
                    None => {
                        exact_left = true;
                        NO_SEGMENT
                    }
                };
            }
            let m = contexts.len();
            for (us, weights) in us
                .chunks_exact(32)
                .zip(weights.chunks_exact_mut(32))
                .take(m.div_ceil(32))
            {
                group_weights(
                    us.try_into().expect("32 fractions"),
                    weights.try_into().expect("32 weights"),
                );
            }
            let order = blend_order(&found[..m], self.segments(), by_row, &mut sorted);
            let rows = (self.row_len(), self.rotation_rows);
            blend_group(&self.table, rows, &found[..m], order, &weights, (self.len(), n), poses);
            // Most chunks have nothing left for the channels: skip the pass.
            if exact_left {
                for (j, pose) in poses.chunks_exact_mut(n).take(m).enumerate() {
                    let segment = (found[j] != NO_SEGMENT).then_some(found[j] as usize);
                    self.finish_exact(segment, times[first + j], places[j], pose);
                }
            }
        }
    }

    /// A pose from its segment and the fraction `u` of it (or the exact path without a
    /// segment).
    #[inline]
    fn finish(&self, segment: Option<usize>, u: f64, t: f64, place: Place, pose: &mut [f32]) {
        if let Some(k) = segment {
            blend(self.row(k), u, self.len(), self.rotation_rows, pose);
        }
        self.finish_exact(segment, t, place, pose);
    }

    /// What the table left to the channels: the always-exact ones after a blend (and, in a
    /// folded copy, the ones that do not repeat there), or the whole pose without a segment.
    #[inline]
    fn finish_exact(&self, segment: Option<usize>, t: f64, place: Place, pose: &mut [f32]) {
        let n = self.channels.len();
        match segment {
            Some(_) => {
                if self.has_exact() {
                    self.exact_into(&self.exact, &self.exact_rotations, t, pose);
                }
                if let Some(side) = self.folds.side(place).filter(|s| s.has_exact()) {
                    self.exact_into(&side.exact, &side.exact_rotations, t, pose);
                }
            }
            None => {
                for (ch, out) in self.channels.iter().zip(pose.iter_mut()) {
                    *out = ch.evaluate(t) as f32;
                }
                // A short pose (the deprecated `sample`) gets what fits.
                let rest = pose.get_mut(n..).unwrap_or_default();
                for (track, out) in self.rotations.iter().zip(rest.chunks_exact_mut(4)) {
                    write_rotation(track.evaluate(t), out);
                }
            }
        }
    }
}

/// A pose a call for a time beyond the range: from the table where its copy plays every
/// column from there, away from the copy's seams; the others go on to the general path
/// from here (which locates them again, to the same segment), so `pose_at` calls this
/// last and keeps nothing of its own across the call (measured: 12 instructions a pose
/// fewer than returning to `pose_at` for the general path). Not the general path, whose
/// tests of the pose, the exact columns and the seams made a copy's pose 1.38x one in the
/// range; and a function of its own, compiled for AVX2 with the blend inlined, so that the
/// range's poses keep their small frame and a copy's pays one call, as theirs does
/// (measured, one pose a call against one in the range: this, 1.21x; inlined into
/// `pose_at`, 1.13x, but the rotation clip's poses in the range then read 1.02x; a plain
/// call, the blend a call of its own, 1.26x).
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
fn pose_in_copy(clip: &CompiledClip, t: f64, instance: &mut CompiledInstance, pose: &mut [f32]) {
    let vector = multiversion::target::target_cfg_f!(all(target_feature = "avx2", target_feature = "fma"));
    match clip.segment_in_copy(instance, t) {
        Some((Some(k), local, place)) if !clip.folds.exact_at(place) => {
            let u = clip.fraction_in(k, local);
            blend_with(clip.row(k), u, clip.len(), clip.rotation_rows, pose, vector);
        }
        _ => clip.sample_off_the_table(instance, t, pose),
    }
}

impl CompiledClip {
    /// The listed channels and tracks at `t`, exactly, into their places in `pose` (out of
    /// line: most poses have none).
    #[inline(never)]
    fn exact_into(&self, channels: &[usize], tracks: &[usize], t: f64, pose: &mut [f32]) {
        let n = self.channels.len();
        for &c in channels {
            pose[c] = self.channels[c].evaluate(t) as f32;
        }
        for &r in tracks {
            write_rotation(self.rotations[r].evaluate(t), &mut pose[n + 4 * r..n + 4 * r + 4]);
        }
    }
}

impl crate::runtime::Playback for CompiledClip {
    type Instance = CompiledInstance;
    type Value = f32;

    fn channels(&self) -> usize {
        self.columns()
    }

    fn instance(&self) -> CompiledInstance {
        CompiledInstance::default()
    }

    fn pose_at(&self, t: f64, instance: &mut CompiledInstance, pose: &mut [f32]) -> Result<(), PlaybackError> {
        PlaybackError::check("the pose", self.columns(), pose.len())?;
        // The common case first: inside the range, every column from the table. The blend
        // alone, without the tests for copies and exact columns that `locate` and `finish`
        // make (measured: 0.96x one pose a call; the same test inside `sample_into`, after
        // its short-pose test, read 1.06-1.08x of this).
        // A copy's time has a short path of its own (`pose_in_copy`).
        if !self.has_exact() {
            if self.inside(t) {
                if let Some(k) = self.segment(instance, t) {
                    let u = self.fraction_in(k, t);
                    blend(self.row(k), u, self.len(), self.rotation_rows, pose);
                    return Ok(());
                }
            } else {
                pose_in_copy(self, t, instance, pose);
                return Ok(());
            }
        }
        self.sample_off_the_table(instance, t, pose);
        Ok(())
    }

    fn poses_at(
        &self,
        times: &[f64],
        instances: &mut [CompiledInstance],
        poses: &mut [f32],
    ) -> Result<(), PlaybackError> {
        PlaybackError::check_batch(self.columns(), times.len(), instances.len(), poses.len())?;
        self.sample_many_into(instances, times, poses);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::extrapolation::Extrapolation::{Bounce, Cycle};
    use crate::runtime::Playback;
    use crate::test_units::units;
    use crate::{Channel, Clip, Key};
    use glam::DQuat;

    /// A batch gives the poses one call per instance gives, bit for bit, whether it blends
    /// by row or in the instances' order, over chunks of every size: times inside the
    /// range, in copies before and after it, on knots, and NaN.
    #[test]
    fn a_batch_by_row_gives_the_poses_of_one_call_each() {
        let mut next = units(3);
        let mut clip = Clip::new((0.0, 4.0));
        let keys = (0..40).map(|k| Key::new(k as f64 * 0.1, next() * 2.0 - 1.0));
        let channel = Channel::from_keys(keys).unwrap().with_extrapolation(Bounce, Cycle);
        clip.push("x", channel).unwrap();
        for j in 0..12 {
            let times: Vec<f64> = (0..=120).map(|k| k as f64 / 30.0).collect();
            let values = times
                .iter()
                .map(|_| DQuat::from_xyzw(next() - 0.5, next() - 0.5, next() - 0.5, 1.0).normalize())
                .collect();
            let track = RotationChannel::new(times, values)
                .unwrap()
                .with_extrapolation(Cycle, Cycle);
            clip.push_rotation(format!("j{j}.rotation"), track).unwrap();
        }
        let compiled = CompiledClip::compile(&clip);
        let n = compiled.columns();
        for count in [5, 200, 2500] {
            let times: Vec<f64> = (0..count)
                .map(|i| match i % 10 {
                    0 => (i / 10 % 121) as f64 / 30.0,
                    1 => -7.0 * next(),
                    2 => 4.0 + 9.0 * next(),
                    3 if i % 1000 == 3 => f64::NAN,
                    _ => 4.0 * next(),
                })
                .collect();
            let mut one = vec![0f32; count * n];
            let mut instance = compiled.instance();
            for (t, pose) in times.iter().zip(one.chunks_exact_mut(n)) {
                compiled.pose_at(*t, &mut instance, pose).unwrap();
            }
            for by_row in [false, true] {
                let mut batch = vec![0f32; count * n];
                let mut instances = vec![compiled.instance(); count];
                compiled.sample_many_by(&mut instances, &times, &mut batch, by_row);
                for (i, (a, b)) in one.chunks_exact(n).zip(batch.chunks_exact(n)).enumerate() {
                    let same = a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());
                    assert!(same, "{count} instances, by row {by_row}: pose {i} at t = {}", times[i]);
                }
            }
        }
    }
}
