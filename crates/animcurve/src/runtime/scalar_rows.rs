//! The scalar channels' part of a compiled row: where each stored number sits, and the
//! kernels that make values of it: a pose's values (one instance or a batch of them), a
//! row blended over a pose, and two rows blended (a two-layer mixer). Each kernel is
//! written for AVX2 and has a scalar twin (the batch's is the general blend loop of
//! [`blend_group`](crate::runtime::table::blend_group)); both give the bits
//! [`hermite_value`] gives.
//!
//! A row holds the scalar channels eight to a group ([`SCALAR_GROUP`]): per group the
//! eight `p0`, then the eight `p1 - p0`, `m0`, `m1` (a last, partial group padded with
//! zeros). A group's numbers are two cache lines side by side, and a kernel reads a row
//! through one pointer. (Measured against four parts each `n` long, the layout before: the
//! 72-channel clip's batch 0.83-0.88x; the kernel no longer kept four pointers a pose, and the
//! compiler's own loop over those parts had gone four vectors at a time, leaving the last
//! eight of 72 channels to a four-wide loop.)

use crate::runtime::table::{hermite_value, hermite_weights, Weights};

/// Scalar channels a row groups together, one vector of each of their four numbers.
pub(crate) const SCALAR_GROUP: usize = 8;

/// Where a row holds stored number `j` (`p0`, `p1 - p0`, `m0`, `m1`) of scalar channel `c`.
#[inline(always)]
pub(crate) const fn scalar_slot(c: usize, j: usize) -> usize {
    4 * SCALAR_GROUP * (c / SCALAR_GROUP) + SCALAR_GROUP * j + c % SCALAR_GROUP
}

/// Numbers the scalar channels take at the start of a row: whole groups.
#[inline(always)]
pub(crate) const fn scalar_part_len(scalars: usize) -> usize {
    4 * scalars.next_multiple_of(SCALAR_GROUP)
}

/// Scalar channel `c`'s value from a row at weights `w`.
#[inline(always)]
pub(crate) fn tabulated_scalar(row: &[f32], c: usize, w: Weights) -> f32 {
    let at = |j| row[scalar_slot(c, j)];
    hermite_value(at(0), at(1), at(2), at(3), w)
}

/// The scalar part of a row ([`scalar_part_len`] numbers for `pose.len()` channels) into
/// `pose`, by the AVX2 kernel when `vector` (AVX2 and FMA present).
#[inline(always)]
pub(crate) fn scalar_values(row: &[f32], w: Weights, pose: &mut [f32], vector: bool) {
    let row = &row[..scalar_part_len(pose.len())];
    #[cfg(target_arch = "x86_64")]
    if vector {
        // SAFETY: AVX2 is present (`vector`) and `row` holds the groups of `pose.len()`.
        unsafe { avx2::values_at(row.as_ptr(), pose.len(), w, pose.as_mut_ptr()) };
        return;
    }
    let _ = vector;
    for (c, x) in pose.iter_mut().enumerate() {
        *x = tabulated_scalar(row, c, w);
    }
}

/// [`scalar_values`] for a batch of instances of a clip of scalar channels only (`n` a
/// pose, each table row `row` numbers, `found` each instance's segment or `NO_SEGMENT`,
/// blended in `order`): one pose after another with nothing but the row's and the pose's
/// places worked out between them. `false`, with nothing done, without AVX2.
pub(crate) fn batch_values(
    table: &[f32],
    row: usize,
    (found, order, weights): (&[u32], &[u16], &[Weights]),
    n: usize,
    poses: &mut [f32],
    vector: bool,
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if vector {
        // SAFETY: AVX2 is present (`vector`); the kernel checks every index it is given.
        unsafe { avx2::batch_values(table, row, (found, order, weights), n, poses) };
        return true;
    }
    let _ = (table, row, found, order, weights, n, poses, vector);
    false
}

/// Blend a row's values at fraction `u` of its segment into `pose`: `pose + weight (h -
/// below)`, `below` the pose's own value or, with a reference, the reference's; or, given
/// another row `top` (its row and fraction), the two rows' values `a`, `b` as `a + weight
/// (b - below)`, `below` `a` or the reference's. By the AVX2 kernel when `vector` (AVX2
/// and FMA present; the weights made in it), else the twin: the same bits.
#[inline(always)]
pub(crate) fn blend_values(
    row: &[f32],
    u: f64,
    top: Option<(&[f32], f64)>,
    (weight, reference): (f32, Option<&[f32]>),
    pose: &mut [f32],
    vector: bool,
) {
    let n = pose.len();
    let part = scalar_part_len(n);
    // Matches, not closures: this is inlined into code compiled for AVX2, where a closure
    // is a call of its own (measured: `Option::map_or` stayed out of line).
    let row = &row[..part];
    #[allow(clippy::manual_map)]
    let top = match top {
        Some((b, u_b)) => Some((&b[..part], u_b)),
        None => None,
    };
    #[allow(clippy::manual_map)]
    let reference = match reference {
        Some(r) => Some(&r[..n]),
        None => None,
    };
    #[cfg(target_arch = "x86_64")]
    if vector {
        let (top, u_top) = match top {
            Some((b, u_b)) => (b.as_ptr(), u_b),
            None => (std::ptr::null(), u),
        };
        let reference = match reference {
            Some(r) => r.as_ptr(),
            None => std::ptr::null(),
        };
        // SAFETY: AVX2 is present (`vector`); both rows hold the groups of `n` channels
        // and the reference (unless null) `n` values, sliced above.
        unsafe { avx2::blend_at(row.as_ptr(), u, (top, u_top), (weight, reference), n, pose.as_mut_ptr()) };
        return;
    }
    let _ = vector;
    let w = hermite_weights(u);
    let top = top.map(|(b, u_b)| (b, hermite_weights(u_b)));
    for (c, x) in pose.iter_mut().enumerate() {
        let h = tabulated_scalar(row, c, w);
        let (base, up) = match top {
            Some((b, w_b)) => (h, tabulated_scalar(b, c, w_b)),
            None => (*x, h),
        };
        let below = reference.map_or(base, |r| r[c]);
        *x = base + weight * (up - below);
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    //! The kernels. The helpers and the mixer's kernel carry no `target_feature` of their
    //! own but `#[inline(always)]`, which cannot go with one: a `target_feature` function
    //! the compiler declined to inline stayed a call of its own (measured: the two-layer
    //! mixer's blend out of line, 1.04-1.09x). They are called only where AVX2 is known
    //! to be present, from code compiled for it (the `target_feature` kernels here and the
    //! multiversioned callers' AVX2 copies), where they inline with their intrinsics.
    use super::{hermite_weights, scalar_part_len, Weights, SCALAR_GROUP};
    use std::arch::x86_64::*;

    const G: usize = SCALAR_GROUP;

    /// The weights of [`super::hermite_value`], one vector each.
    #[inline(always)]
    unsafe fn weights(w: Weights) -> [__m256; 3] {
        // SAFETY: AVX is present (the caller's).
        unsafe { [_mm256_set1_ps(w[0]), _mm256_set1_ps(w[1]), _mm256_set1_ps(w[2])] }
    }

    /// A group's eight values: the same `f32` products and sums in the same order as
    /// [`super::hermite_value`] (no fused multiply-add).
    ///
    /// # Safety
    /// `group` holds a whole group (`4 * G` numbers).
    #[inline(always)]
    unsafe fn group_values(group: *const f32, [w0, w1, w2]: [__m256; 3]) -> __m256 {
        // SAFETY: the group's four vectors are within it (the caller's).
        let (p0, dp, m0, m1) = unsafe {
            let at = |j: usize| group.add(G * j);
            (
                _mm256_loadu_ps(at(0)),
                _mm256_loadu_ps(at(1)),
                _mm256_loadu_ps(at(2)),
                _mm256_loadu_ps(at(3)),
            )
        };
        _mm256_add_ps(
            p0,
            _mm256_add_ps(
                _mm256_add_ps(_mm256_mul_ps(w0, dp), _mm256_mul_ps(w1, m0)),
                _mm256_mul_ps(w2, m1),
            ),
        )
    }

    /// [`super::scalar_values`] from the groups at `from` into the `n` values at `to`.
    ///
    /// # Safety
    /// AVX2 must be present; `from` holds `scalar_part_len(n)` numbers and `to` `n`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(super) unsafe fn values_at(from: *const f32, n: usize, w: Weights, to: *mut f32) {
        let w = weights(w);
        let whole = n / G;
        for g in 0..whole {
            // SAFETY: group `g < n / G` is within the row, its values within `to`'s `n`.
            unsafe { _mm256_storeu_ps(to.add(G * g), group_values(from.add(4 * G * g), w)) };
        }
        let rest = n % G;
        if rest > 0 {
            // The last values by a masked store, not through an array on the stack: that
            // array gave every call a realigned frame (measured: one pose a call of a clip
            // without scalars, which never gets here, read 1.02x).
            // SAFETY: the last group is within the row (padded); the store writes only the
            // `rest` values left in `to`.
            unsafe {
                let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
                let mask = _mm256_cmpgt_epi32(_mm256_set1_epi32(rest as i32), lanes);
                _mm256_maskstore_ps(to.add(G * whole), mask, group_values(from.add(4 * G * whole), w));
            }
        }
    }

    /// [`super::batch_values`].
    ///
    /// # Safety
    /// AVX2 must be present.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn batch_values(
        table: &[f32],
        row: usize,
        (found, order, weights): (&[u32], &[u16], &[Weights]),
        n: usize,
        poses: &mut [f32],
    ) {
        if n == 0 {
            return;
        }
        assert!(scalar_part_len(n) <= row);
        let segments = table.len() / row;
        let count = found.len().min(weights.len()).min(poses.len() / n);
        let (table, to) = (table.as_ptr(), poses.as_mut_ptr());
        for &j in order {
            let j = j as usize;
            assert!(j < count, "an instance out of the chunk");
            // SAFETY: `j < count`, within `found` and `weights`.
            let (k, w) = unsafe { (*found.get_unchecked(j) as usize, *weights.get_unchecked(j)) };
            // `NO_SEGMENT` is past every segment too.
            if k >= segments {
                continue;
            }
            // SAFETY: row `k` is within the table (`k < segments`) and pose `j` within
            // `poses` (`j < count`).
            unsafe { values_at(table.add(k * row), n, w, to.add(j * n)) };
        }
    }

    /// [`super::blend_values`] on the rows' and the pose's numbers; `top` (with its
    /// fraction `u_top`) and `reference` null for none.
    ///
    /// # Safety
    /// AVX2 must be present; `from` and the top row hold `scalar_part_len(n)` numbers, `to`
    /// `n` values and a reference (not null) `n`.
    #[inline(always)]
    pub(super) unsafe fn blend_at(
        from: *const f32,
        u: f64,
        (top, u_top): (*const f32, f64),
        (weight, reference): (f32, *const f32),
        n: usize,
        to: *mut f32,
    ) {
        let whole = n / G;
        let (w, w_top) = (weights(hermite_weights(u)), weights(hermite_weights(u_top)));
        let weight = _mm256_set1_ps(weight);
        for g in 0..whole {
            // SAFETY: group `g < n / G`: its numbers are within both rows, its eight values
            // within `to` and the reference.
            unsafe {
                let below = if reference.is_null() {
                    reference
                } else {
                    reference.add(G * g)
                };
                let value = blend_group(from.add(4 * G * g), w, (top, w_top), (weight, below), to.add(G * g), g);
                _mm256_storeu_ps(to.add(G * g), value);
            }
        }
        if !n.is_multiple_of(G) {
            // SAFETY: as this function's.
            unsafe { blend_rest(from, (w, top, w_top), (weight, reference), n, to) };
        }
    }

    /// Group `g`'s blend ([`blend_at`]'s), `pose` and `below` (unless null) its eight pose
    /// and reference values.
    ///
    /// # Safety
    /// AVX2 must be present; group `g` is within both rows (`group` its numbers in the
    /// first), `pose` and `below` hold eight values.
    #[inline(always)]
    unsafe fn blend_group(
        group: *const f32,
        w: [__m256; 3],
        (top, w_top): (*const f32, [__m256; 3]),
        (weight, below): (__m256, *const f32),
        pose: *const f32,
        g: usize,
    ) -> __m256 {
        // SAFETY: as this function's.
        unsafe {
            let h = group_values(group, w);
            let (base, up) = if top.is_null() {
                (_mm256_loadu_ps(pose), h)
            } else {
                (h, group_values(top.add(4 * G * g), w_top))
            };
            let below = if below.is_null() { base } else { _mm256_loadu_ps(below) };
            _mm256_add_ps(base, _mm256_mul_ps(weight, _mm256_sub_ps(up, below)))
        }
    }

    /// [`blend_at`]'s last, partial group, through whole vectors of eight (kept out of its
    /// loop, whose registers and frame it would otherwise take).
    ///
    /// # Safety
    /// As [`blend_at`]'s, `n % G > 0`.
    #[target_feature(enable = "avx2,fma")]
    #[inline(never)]
    #[cold]
    unsafe fn blend_rest(
        from: *const f32,
        (w, top, w_top): ([__m256; 3], *const f32, [__m256; 3]),
        (weight, reference): (__m256, *const f32),
        n: usize,
        to: *mut f32,
    ) {
        let (whole, rest) = (n / G, n % G);
        let (mut pose, mut reference_rest) = ([0f32; G], [0f32; G]);
        // SAFETY: `rest` values are left in `to` and the reference from group `whole` on;
        // the group itself is within both rows (padded).
        unsafe {
            std::ptr::copy_nonoverlapping(to.add(G * whole), pose.as_mut_ptr(), rest);
            let below = if reference.is_null() {
                reference
            } else {
                std::ptr::copy_nonoverlapping(reference.add(G * whole), reference_rest.as_mut_ptr(), rest);
                reference_rest.as_ptr()
            };
            let group = from.add(4 * G * whole);
            let value = blend_group(group, w, (top, w_top), (weight, below), pose.as_ptr(), whole);
            _mm256_storeu_ps(pose.as_mut_ptr(), value);
            std::ptr::copy_nonoverlapping(pose.as_ptr(), to.add(G * whole), rest);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runtime::rotation_lanes::vector_lanes;
    use crate::runtime::table::hermite_weights;

    /// A row of `n` channels, each number at its own slot through `scalar_slot` (the
    /// padding left zero), a NaN now and then.
    fn row(n: usize, units: &mut impl FnMut() -> f64) -> Vec<f32> {
        let mut row = vec![0f32; scalar_part_len(n)];
        for c in 0..n {
            for j in 0..4 {
                row[scalar_slot(c, j)] = (units() * 4.0 - 2.0) as f32;
            }
        }
        if n % 5 == 3 {
            row[scalar_slot(n / 2, 2)] = f32::NAN;
        }
        row
    }

    fn bits(x: &[f32]) -> Vec<u32> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn the_kernels_give_the_formulas_bits_and_write_only_the_pose() {
        if !vector_lanes() {
            eprintln!("skipped: no AVX2 and FMA on this processor, only the twins run");
            return;
        }
        let mut units = crate::test_units::units(11);
        for n in 0..=33 {
            let (a, b) = (row(n, &mut units), row(n, &mut units));
            let (u_a, u_b) = (units(), units());
            let (w_a, w_b) = (hermite_weights(u_a), hermite_weights(u_b));
            let below: Vec<f32> = (0..n).map(|_| units() as f32).collect();
            let reference: Vec<f32> = (0..n).map(|_| units() as f32 - 0.5).collect();
            let weight = 0.4f32;
            // Each formula written out per channel, from `hermite_value`'s bits.
            let h = |row: &[f32], w, c| tabulated_scalar(row, c, w);
            let values: Vec<f32> = (0..n).map(|c| h(&a, w_a, c)).collect();
            let over = |c: usize, r: Option<&[f32]>| below[c] + weight * (h(&a, w_a, c) - r.map_or(below[c], |r| r[c]));
            let two = |c: usize, r: Option<&[f32]>| {
                let (ha, hb) = (h(&a, w_a, c), h(&b, w_b, c));
                ha + weight * (hb - r.map_or(ha, |r| r[c]))
            };
            for vector in [false, true] {
                let check = |got: &[f32], expected: Vec<f32>, what: &str| {
                    assert_eq!(
                        bits(&got[..n]),
                        bits(&expected),
                        "{what}, {n} channels, vector {vector}"
                    );
                    assert!(
                        got[n..].iter().all(|&x| x == f32::MAX),
                        "{what} wrote past {n}, vector {vector}"
                    );
                };
                let fresh = || {
                    let mut pose = vec![f32::MAX; n + 9];
                    pose[..n].copy_from_slice(&below);
                    pose
                };
                let mut pose = fresh();
                scalar_values(&a, w_a, &mut pose[..n], vector);
                check(&pose, values.clone(), "values");
                for r in [None, Some(&reference[..])] {
                    let mut pose = fresh();
                    blend_values(&a, u_a, None, (weight, r), &mut pose[..n], vector);
                    check(&pose, (0..n).map(|c| over(c, r)).collect(), "over");
                    let mut pose = fresh();
                    blend_values(&a, u_a, Some((&b, u_b)), (weight, r), &mut pose[..n], vector);
                    check(&pose, (0..n).map(|c| two(c, r)).collect(), "two rows");
                }
            }
        }
    }
}
