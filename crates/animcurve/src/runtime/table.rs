//! The compiled table's rows: the weights of a time in its segment, where each stored
//! number sits in a row (scalar channels, then rotation tracks in blocks of eight, cubic or
//! linear), and the blend of a row into a pose, compiled for AVX2 as well as the baseline.
//! [`crate::runtime::compiled`] finds the segment; this computes the values.

use crate::runtime::rotation_lanes::{self, BLOCK as ROTATION_BLOCK};
use crate::runtime::row_order::NO_SEGMENT;
use crate::runtime::scalar_rows::{self, scalar_part_len, scalar_values};

/// A segment's weights at one time: the three Hermite weights, then the fraction `u`
/// itself (for rotation tracks tabulated as [`RotationRows::Linear`]).
pub(crate) type Weights = [f32; 4];

/// Numbers starting on a cache line (the compiled table, the baked frames), so a row whose
/// parts are whole vectors of eight loads them without one straddling two lines.
/// (Measured: where the allocator had started the table 16 bytes into a line, half the
/// 32-byte loads of the 72-channel clip's rows were split, and its batch blend cost 1.2x.)
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct LineAlignedTable {
    lines: Vec<Line>,
    len: usize,
}

/// One cache line of numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
struct Line([f32; 16]);

impl LineAlignedTable {
    /// `len` zeros.
    pub(crate) fn zeros(len: usize) -> LineAlignedTable {
        LineAlignedTable {
            lines: vec![Line::default(); len.div_ceil(16)],
            len,
        }
    }
}

impl std::ops::Deref for LineAlignedTable {
    type Target = [f32];
    fn deref(&self) -> &[f32] {
        // SAFETY: `Line` is sixteen `f32` and nothing else (`repr(C)`, 64 bytes, its
        // alignment a multiple of theirs), so the lines are `16 * lines.len()` numbers in
        // a row, of which the first `len` are the table.
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr().cast::<f32>(), self.len) }
    }
}

impl std::ops::DerefMut for LineAlignedTable {
    fn deref_mut(&mut self) -> &mut [f32] {
        // SAFETY: as for `deref`, through the one mutable borrow of the lines.
        unsafe { std::slice::from_raw_parts_mut(self.lines.as_mut_ptr().cast::<f32>(), self.len) }
    }
}

/// The weights of the three stored changes at `u` in `[0, 1]`: the value is
/// `p0 + w[0] (p1 - p0) + w[1] m0 + w[2] m1` (the Hermite form with `p1` written as a
/// change); `w[3]` is `u`.
#[inline(always)]
pub(crate) fn hermite_weights(u: f64) -> Weights {
    let (u2, u3) = (u * u, u * u * u);
    [
        (3.0 * u2 - 2.0 * u3) as f32, // p1 - p0
        (u3 - 2.0 * u2 + u) as f32,   // m0 (slope x segment length)
        (u3 - u2) as f32,             // m1
        u as f32,
    ]
}

/// One channel's value from its four stored numbers: the same `f32` operations, in the
/// same order, as the vector loop in [`blend`].
#[inline(always)]
pub(crate) fn hermite_value(p0: f32, dp: f32, m0: f32, m1: f32, w: Weights) -> f32 {
    p0 + ((w[0] * dp + w[1] * m0) + w[2] * m1)
}

// Scalar channels open a row, eight to a group (`runtime/scalar_rows.rs`). Rotation
// tracks follow them ([`RowLayout`]). Cubic rows hold them eight to a block
// (`rotation_lanes::BLOCK`), component-major: for each of the four Hermite numbers, the eight `w`, the eight `x`, `y`, `z` (128 numbers; the eight in
// `rotation_lanes::lane_of`'s order), so the blend, the normalization and the
// interleaving into `w x y z` each work on eight tracks at once, one vector lane per
// track. Linear rows hold them in the pose's own order: every track's `w x y z` at the
// segment's start, then every track's change to its end (each padded to a whole pair of
// tracks), then the chords squared `|p1 - p0|^2`, eight to a vector in `lane_of`'s order.
// Their lerp needs no interleaving, and their normalization needs no length: it follows
// from the chord (`rotation_lanes::chord_scale`).

/// How a compiled clip tabulates its rotation tracks (every block of a table alike;
/// [`CompiledClip::compile`](crate::runtime::compiled::CompiledClip::compile) picks one,
/// [`CompiledClip::rotation_rows`](crate::runtime::compiled::CompiledClip::rotation_rows)
/// tells which).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RotationRows {
    /// Per component the Hermite cubic on the segment (value and velocity at both ends:
    /// four numbers), normalized: needs few segments, reads 64 bytes a track.
    #[default]
    Cubic,
    /// Per component the rotation at the segment's start and the change to its end (two
    /// numbers), lerped and normalized, on knots refined until that holds the bound:
    /// reads 36 bytes a track (with the chord squared that normalizes it). Chosen when
    /// that refinement holds every track with at most twice the cubic table's bytes
    /// (dense keys, as captures have, need no extra knots).
    Linear,
}

impl RotationRows {
    /// Numbers stored per component per segment.
    #[inline(always)]
    pub(crate) const fn numbers(self) -> usize {
        match self {
            RotationRows::Cubic => 4,
            RotationRows::Linear => 2,
        }
    }

    /// Numbers a cubic block of eight tracks takes in a row.
    #[inline(always)]
    pub(crate) const fn block_len(self) -> usize {
        4 * ROTATION_BLOCK * self.numbers()
    }
}

/// Where each stored number sits in a row of `scalars` channels and `rotations` tracks
/// tabulated as `rows` (see the notes above [`RotationRows`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct RowLayout {
    pub(crate) scalars: usize,
    pub(crate) rotations: usize,
    pub(crate) rows: RotationRows,
}

impl RowLayout {
    /// Numbers in a row.
    pub(crate) fn len(self) -> usize {
        scalar_part_len(self.scalars) + rotation_part_len(self.rotations, self.rows)
    }

    /// Where stored number `j` (`p0`, `p1 - p0`, then for cubic rows `m0`, `m1`) of
    /// component `k` (`w x y z`) of rotation track `r` is.
    #[inline(always)]
    pub(crate) fn slot(self, r: usize, j: usize, k: usize) -> usize {
        const B: usize = ROTATION_BLOCK;
        let start = scalar_part_len(self.scalars);
        match self.rows {
            RotationRows::Cubic => {
                start + self.rows.block_len() * (r / B) + 4 * B * j + B * k + rotation_lanes::lane_of(r % B)
            }
            RotationRows::Linear => start + linear_part_len(self.rotations) * j + 4 * r + k,
        }
    }

    /// Tracks the row has room for: a cubic row's blocks of eight, a linear row's pairs
    /// (the lanes past the last track are padding).
    pub(crate) fn padded_rotations(self) -> usize {
        match self.rows {
            RotationRows::Cubic => self.rotations.next_multiple_of(ROTATION_BLOCK),
            RotationRows::Linear => self.rotations.next_multiple_of(2),
        }
    }

    /// Where a linear row holds rotation track `r`'s chord squared `|p1 - p0|^2`.
    #[inline(always)]
    pub(crate) fn chord_slot(self, r: usize) -> usize {
        const B: usize = ROTATION_BLOCK;
        scalar_part_len(self.scalars)
            + 2 * linear_part_len(self.rotations)
            + B * (r / B)
            + rotation_lanes::lane_of(r % B)
    }
}

/// Numbers a linear row takes for one stored number of `rotations` tracks: four each, for
/// a whole number of pairs (a vector of eight).
#[inline(always)]
pub(crate) const fn linear_part_len(rotations: usize) -> usize {
    8 * rotations.div_ceil(2)
}

/// Numbers the rotation tracks take in a row.
#[inline(always)]
pub(crate) const fn rotation_part_len(rotations: usize, rows: RotationRows) -> usize {
    match rows {
        RotationRows::Cubic => rows.block_len() * rotations.div_ceil(ROTATION_BLOCK),
        RotationRows::Linear => 2 * linear_part_len(rotations) + ROTATION_BLOCK * rotations.div_ceil(ROTATION_BLOCK),
    }
}

/// Numbers in a row for `scalars` channels and `rotations` tracks.
pub(crate) fn row_len(scalars: usize, rotations: usize, rows: RotationRows) -> usize {
    RowLayout {
        scalars,
        rotations,
        rows,
    }
    .len()
}

/// [`blend`] for many instances in the order `order` (indices into `found`, each
/// instance's segment, into `weights` and into `poses`, one pose of `columns` values after
/// another; an instance without a segment is skipped), `rows` the row's length and how it
/// holds rotations, `scalars` the scalar channels: one run-time CPU dispatch for them all,
/// and the blend inlined into the loop.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
pub(crate) fn blend_group(
    table: &[f32],
    (row, rows): (usize, RotationRows),
    found: &[u32],
    order: &[u16],
    weights: &[Weights],
    (scalars, columns): (usize, usize),
    poses: &mut [f32],
) {
    // Whether the rotation kernels run here is known when this copy is compiled: one path
    // in it, no question asked per pose.
    let vector = multiversion::target::target_cfg_f!(all(target_feature = "avx2", target_feature = "fma"));
    if columns == scalars && scalar_rows::batch_values(table, row, (found, order, weights), scalars, poses, vector) {
        return;
    }
    // No prefetch of the next instance's row: a row is one run of lines, which the
    // hardware's stream prefetch follows (measured: asking for the row's lines, or its
    // first eight, cost 1.03-1.1x the batch of the 50-track clip, whose table is 445 KB).
    for &j in order {
        let j = j as usize;
        let k = found[j];
        if k == NO_SEGMENT {
            continue;
        }
        let k = k as usize;
        let pose = &mut poses[j * columns..(j + 1) * columns];
        blend_pose(&table[k * row..(k + 1) * row], weights[j], scalars, rows, pose, vector);
    }
}

/// [`hermite_weights`] for a group of instances at once (a vector loop).
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
pub(crate) fn group_weights(us: &[f64; 32], out: &mut [Weights; 32]) {
    for (w, &u) in out.iter_mut().zip(us) {
        *w = hermite_weights(u);
    }
}

/// A whole pose from one segment's row at the fraction `u` of the segment: the first
/// `scalars` values, then the rotation tracks; compiled for AVX2 as well as the baseline
/// and picked at run time (no fused multiply-adds for the scalars, so both give the bits
/// [`hermite_value`] gives). The weights are made here, in registers, rather than passed
/// through memory to the call.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
pub(crate) fn blend(row: &[f32], u: f64, scalars: usize, rows: RotationRows, pose: &mut [f32]) {
    let vector = multiversion::target::target_cfg_f!(all(target_feature = "avx2", target_feature = "fma"));
    blend_with(row, u, scalars, rows, pose, vector)
}

/// [`blend`] inlined into a caller compiled for the CPU features that `vector` says
/// (AVX2 and FMA, or not).
#[inline(always)]
pub(crate) fn blend_with(row: &[f32], u: f64, scalars: usize, rows: RotationRows, pose: &mut [f32], vector: bool) {
    blend_pose(row, hermite_weights(u), scalars, rows, pose, vector)
}

/// The body of [`blend`], inlined into each CPU-specific copy of its callers; `vector`
/// as [`rotation_blocks_with`] takes it.
#[inline(always)]
fn blend_pose(row: &[f32], w: Weights, scalars: usize, rows: RotationRows, pose: &mut [f32], vector: bool) {
    let (values, rotations) = pose.split_at_mut(scalars);
    let (numbers, blocks) = row.split_at(scalar_part_len(scalars));
    // A clip of rotations only skips the scalar kernel's set-up (measured: without the
    // test, one pose a call of the 50-track clip read 1.06x).
    if scalars > 0 {
        scalar_values(numbers, w, values, vector);
    }
    rotation_blocks_with(blocks, w, rows, rotations, vector);
}

/// The rotation tracks' part of a row (after the scalar channels) into `out`.
#[inline(always)]
pub(crate) fn rotation_blocks(blocks: &[f32], w: Weights, rows: RotationRows, out: &mut [f32]) {
    rotation_blocks_with(blocks, w, rows, out, rotation_lanes::vector_lanes())
}

/// [`rotation_blocks`] by the AVX2 kernels when `vector` (AVX2 and FMA present), else by
/// their scalar twins.
#[inline(always)]
fn rotation_blocks_with(blocks: &[f32], w: Weights, rows: RotationRows, out: &mut [f32], vector: bool) {
    if out.is_empty() {
        return;
    }
    // Plain loops, not closures: a closure is not compiled for the caller's CPU features,
    // and the kernels would no longer be inlined into it.
    match rows {
        RotationRows::Cubic => {
            let blocks = blocks
                .chunks_exact(rows.block_len())
                .zip(out.chunks_mut(4 * ROTATION_BLOCK));
            for (block, out) in blocks {
                rotation_lanes::hermite_block(block, w, out, vector);
            }
        }
        RotationRows::Linear => rotation_lanes::lerp_tracks(blocks, w[3], out, vector),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_starts_on_a_cache_line_and_holds_its_numbers() {
        for len in [0, 1, 15, 16, 17, 1000] {
            let mut table = LineAlignedTable::zeros(len);
            assert_eq!(table.len(), len);
            assert_eq!(table.as_ptr() as usize % 64, 0, "{len}");
            for (i, x) in table.iter_mut().enumerate() {
                *x = i as f32;
            }
            let copy = table.clone();
            assert!(copy.iter().enumerate().all(|(i, &x)| x == i as f32));
            assert_eq!(copy, table);
        }
    }
}
