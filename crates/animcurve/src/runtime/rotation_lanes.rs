//! Rotation tracks in vectors: the compiled form's cubic rows eight tracks at a time (one
//! vector lane per track, then interleaved into `w x y z`), its linear rows two tracks a
//! vector in the pose's own order (their scales eight at a time), and the baked form's
//! normalization after its lerp. Each has an AVX2 kernel and a scalar twin that does the
//! same `f32` operations in the same order, so both give the same bits (tested); the twin
//! runs where AVX2 and FMA are absent.
//!
//! **Fused multiply-adds.** Unlike the scalar channels' blend (whose bits are the course
//! system's and stay as they were), these use fused multiply-adds: a component is three of
//! them from its stored numbers, the length squared four, and the Newton steps fuse too.
//! That halves the kernel's arithmetic. The twin spells each one `f32::mul_add`, which is
//! the same correctly rounded operation on every target (one instruction where the
//! processor has it, the C library's `fmaf` where it has not), so kernel, twin and the
//! compile-time check ([`component`]) agree to the bit.
//!
//! **Normalizing.** What is blended is nearly unit already, and a square root and a
//! division cost more than the blend itself. Compiling holds every row of a table to a
//! length squared near 1 at every time of its segment (a bound over the whole curve, not a
//! sampling: `near_unit` in `offline/rotation_rows.rs`), so the runtime tests nothing:
//! - a cubic row (within [`TABLE_UNIT`]) takes one Newton step of `1 / sqrt(n)` from 1,
//!   `1.5 - n / 2`, one fused multiply-add with a relative error below `3/8 TABLE_UNIT^2`
//!   (`2.3e-8`, under half an `f32` ulp);
//! - a linear row needs no length at all. Its ends are unit (to the `f32` rounding, which
//!   compiling minimizes), so the lerp `p0 + u d` has the length squared
//!   `1 - u (1 - u) |d|^2`, and the row stores each track's chord squared `|d|^2`. The
//!   scale is the series `1 / sqrt(1 - y) = 1 + y / 2 + 3 y^2 / 8` ([`chord_scale`]: two
//!   fused multiply-adds on eight tracks at once), for `y` within [`CHORD_UNIT`] (its
//!   remainder below `2e-8`). So the lerp is done in the pose's own order, and the block
//!   has no length to sum and nothing to interleave.
//!
//! A baked lerp of two frames is short by about `th^2 / 8`, with no bound on `th`: when
//! every `n` of a block is within [`NEAR_UNIT`] of 1, its scale is two Newton steps
//! (relative error below `3e-9`); otherwise `1 / sqrt(n)` itself (a zero quaternion gives
//! NaN, as the `f64` path gives NaN for what has no rotation).
//!
//! The twin's `mul_add` is a call into the C library where the processor has no FMA (an
//! x86-64 without AVX2, WebAssembly): correct, and slower there.

use crate::runtime::compiled::Weights;
// The part lengths serve the AVX2 kernels (and the tests, and a link in the docs).
#[cfg_attr(not(target_arch = "x86_64"), allow(unused_imports))]
use crate::runtime::table::{linear_part_len, rotation_part_len};
use crate::runtime::table::{RotationRows, RowLayout};

/// Tracks per block.
pub(crate) const BLOCK: usize = 8;

/// The vector lane that holds track `i` (0-7) of a block: tracks 0, 2, 4, 6 in the low
/// half's lanes 0-3, tracks 1, 3, 5, 7 in the high half's. A 4x4 transpose inside each
/// 128-bit half then leaves `w x y z` of tracks 0 and 1 in the first vector, 2 and 3 in
/// the second, and so on: the pose's own order, with no shuffle across the halves (those
/// cost three cycles each on the one shuffle port).
#[inline(always)]
pub(crate) const fn lane_of(i: usize) -> usize {
    i / 2 + 4 * (i % 2)
}

/// How far from 1 a length squared may be for the Newton steps: the first leaves a
/// relative error of about `3/8 e^2`, the second squares it again.
pub(crate) const NEAR_UNIT: f32 = 1.0 / 64.0;

/// How far below 1 a linear row's chord may take the length squared, `u (1 - u) |d|^2`
/// (at most `|d|^2 / 4`, checked at compile time), for [`chord_scale`]'s series.
pub(crate) const CHORD_UNIT: f32 = 1.0 / 256.0;

/// How far from 1 the length squared of a linear row's ends may be (the `f32` rounding of
/// a unit quaternion is within it; compiling picks the nearest-unit rounding).
pub(crate) const END_UNIT: f64 = 1.0 / 8_388_608.0;

/// How far from 1 a compiled cubic row's length squared may be anywhere in a segment
/// (checked at compile time), so that one Newton step normalizes it.
pub(crate) const TABLE_UNIT: f64 = 1.0 / 4096.0;

/// `1 / sqrt(n)` by one Newton step from 1, for `n` within [`TABLE_UNIT`] of 1.
#[inline(always)]
fn table_unit_scale(n: f32) -> f32 {
    (-0.5f32).mul_add(n, 1.5)
}

/// `1 / sqrt(n)` by two Newton steps from 1, for `n` within [`NEAR_UNIT`] of 1.
#[inline(always)]
fn two_step_scale(n: f32) -> f32 {
    let half = 0.5 * n;
    let first = 1.5 - half;
    first * (-(half * first)).mul_add(first, 1.5)
}

/// The two coefficients of [`chord_scale`] at fraction `u`: `w / 2` and `3 w^2 / 8` for
/// `w = u (1 - u)` (the same `f32` operations for the kernel and its twin).
#[inline(always)]
pub(crate) fn chord_terms(u: f32) -> [f32; 2] {
    let half = 0.5 * (u * (1.0 - u));
    [half, 1.5 * (half * half)]
}

/// The scale that makes `p0 + u d` unit, from the chord squared `k = |d|^2` and
/// [`chord_terms`] of `u`: `1 + k (w / 2 + k 3 w^2 / 8)`, the series of
/// `1 / sqrt(1 - w k)` to the square.
#[inline(always)]
pub(crate) fn chord_scale(k: f32, terms: [f32; 2]) -> f32 {
    k.mul_add(k.mul_add(terms[1], terms[0]), 1.0)
}

/// Whether the AVX2 kernels can run here (the standard library caches the answer).
#[inline(always)]
pub(crate) fn vector_lanes() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The scales that make quaternions of lengths squared `n` unit (see the module notes).
#[inline(always)]
fn unit_scales(n: [f32; BLOCK], count: usize) -> [f32; BLOCK] {
    let near = n[..count].iter().all(|x| (x - 1.0).abs() <= NEAR_UNIT);
    let mut scale = [0f32; BLOCK];
    for (s, &x) in scale.iter_mut().zip(&n).take(count) {
        *s = if near { two_step_scale(x) } else { 1.0 / x.sqrt() };
    }
    scale
}

/// `w w + x x + y y + z z`, fused in that order.
#[inline(always)]
fn length_squared(q: [f32; 4]) -> f32 {
    q[3].mul_add(q[3], q[2].mul_add(q[2], q[1].mul_add(q[1], q[0] * q[0])))
}

/// One tabulated component from its four stored numbers at Hermite weights `w`:
/// `p0 + w0 dp + w1 m0 + w2 m1`, three fused multiply-adds in that order (the kernel's
/// lanes, the twin and the compile-time check all compute it so).
#[inline(always)]
pub(crate) fn component(p0: f32, dp: f32, m0: f32, m1: f32, w: Weights) -> f32 {
    w[2].mul_add(m1, w[1].mul_add(m0, w[0].mul_add(dp, p0)))
}

/// One component of a linear row from its two stored numbers at fraction `u`:
/// `p0 + u dp`, fused.
#[inline(always)]
pub(crate) fn linear_component(p0: f32, dp: f32, u: f32) -> f32 {
    u.mul_add(dp, p0)
}

/// Blend one block of a compiled row (for each Hermite number `p0, dp, m0, m1`, the
/// eight `w`, the eight `x`, `y`, `z`) at weights `w` into `out`, `w x y z` per track,
/// normalized by [`table_unit_scale`]; `out` holds up to eight tracks.
#[inline(always)]
pub(crate) fn hermite_block(block: &[f32], w: Weights, out: &mut [f32], vector: bool) {
    #[cfg(target_arch = "x86_64")]
    if vector {
        let block = &block[..16 * BLOCK];
        // SAFETY: AVX2 and FMA are present (`vector`), the block holds 128 numbers; the
        // kernel writes only `out`'s first `4 * count` numbers.
        unsafe { avx2::hermite_block(block, w, out) };
        return;
    }
    let _ = vector;
    // The twin: each track's components from its lanes, scaled as the kernel does.
    for (i, to) in out.chunks_exact_mut(4).enumerate().take(BLOCK) {
        let at = |j: usize, k: usize| block[4 * BLOCK * j + BLOCK * k + lane_of(i)];
        let quat: [f32; 4] = std::array::from_fn(|k| component(at(0, k), at(1, k), at(2, k), at(3, k), w));
        let s = table_unit_scale(length_squared(quat));
        for (x, c) in to.iter_mut().zip(quat) {
            *x = c * s;
        }
    }
}

/// Lerp the rotation part of a linear row (every track's `p0`, then every track's change
/// `d`, `w x y z` each and padded to a pair, then the chords squared eight to a vector;
/// [`linear_part_len`]) at fraction `u` into `out`, one quaternion per track, each
/// normalized by [`chord_scale`].
#[inline(always)]
pub(crate) fn lerp_tracks(part: &[f32], u: f32, out: &mut [f32], vector: bool) {
    let tracks = out.len() / 4;
    let layout = RowLayout {
        scalars: 0,
        rotations: tracks,
        rows: RotationRows::Linear,
    };
    let part = &part[..layout.len()];
    let terms = chord_terms(u);
    #[cfg(target_arch = "x86_64")]
    if vector {
        // SAFETY: AVX2 and FMA are present (`vector`), and `part` holds the numbers of
        // `out`'s tracks (sliced above).
        unsafe { avx2::lerp_tracks(part, u, terms, &mut out[..4 * tracks]) };
        return;
    }
    let _ = vector;
    for (i, to) in out.chunks_exact_mut(4).enumerate() {
        let scale = chord_scale(part[layout.chord_slot(i)], terms);
        for (k, x) in to.iter_mut().enumerate() {
            *x = linear_component(part[layout.slot(i, 0, k)], part[layout.slot(i, 1, k)], u) * scale;
        }
    }
}

/// Normalize the quaternions (`w x y z`, one after another) that fill `values`, a block
/// of eight at a time.
#[inline(always)]
pub(crate) fn normalize(values: &mut [f32], vector: bool) {
    let _ = vector;
    for block in values.chunks_mut(4 * BLOCK) {
        #[cfg(target_arch = "x86_64")]
        if vector && block.len() == 4 * BLOCK {
            // SAFETY: AVX2 and FMA are present (`vector`) and the block holds 32 numbers.
            unsafe { avx2::normalize_block(block) };
            continue;
        }
        let count = block.len() / 4;
        let mut q = [[0f32; 4]; BLOCK];
        for (quat, from) in q.iter_mut().zip(block.chunks_exact(4)) {
            quat.copy_from_slice(from);
        }
        write_normalized(&q, count, block);
    }
}

/// The first `count` quaternions of `q`, scaled to unit length, into `out`.
#[inline(always)]
fn write_normalized(q: &[[f32; 4]; BLOCK], count: usize, out: &mut [f32]) {
    let mut n = [1f32; BLOCK];
    for (x, quat) in n.iter_mut().zip(q).take(count) {
        *x = length_squared(*quat);
    }
    let scale = unit_scales(n, count);
    for (i, to) in out.chunks_exact_mut(4).enumerate().take(count) {
        for (k, x) in to.iter_mut().enumerate() {
            *x = q[i][k] * scale[i];
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{linear_part_len, rotation_part_len, RotationRows, Weights, BLOCK, NEAR_UNIT};
    use std::arch::x86_64::*;

    /// `w w + x x + y y + z z` of eight lanes, as `super::length_squared`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn length_squared(c: [__m256; 4]) -> __m256 {
        _mm256_fmadd_ps(
            c[3],
            c[3],
            _mm256_fmadd_ps(c[2], c[2], _mm256_fmadd_ps(c[1], c[1], _mm256_mul_ps(c[0], c[0]))),
        )
    }

    /// `c` times `scale`, lane by lane.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn scaled(c: [__m256; 4], scale: __m256) -> [__m256; 4] {
        [
            _mm256_mul_ps(c[0], scale),
            _mm256_mul_ps(c[1], scale),
            _mm256_mul_ps(c[2], scale),
            _mm256_mul_ps(c[3], scale),
        ]
    }

    /// `super::two_step_scale`, lane by lane.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn two_step_scale(n: __m256) -> __m256 {
        let three_halves = _mm256_set1_ps(1.5);
        let half = _mm256_mul_ps(_mm256_set1_ps(0.5), n);
        let first = _mm256_sub_ps(three_halves, half);
        let second = _mm256_fnmadd_ps(_mm256_mul_ps(half, first), first, three_halves);
        _mm256_mul_ps(first, second)
    }

    /// Four vectors of eight lanes, component-major (`w`, `x`, `y`, `z` of eight tracks),
    /// scaled to unit length as the scalar twin does.
    #[target_feature(enable = "avx2,fma")]
    unsafe fn normalized(c: [__m256; 4]) -> [__m256; 4] {
        // No closures in these kernels: a closure may not inherit the target feature.
        let n = length_squared(c);
        let sign = _mm256_set1_ps(-0.0);
        let distance = _mm256_andnot_ps(sign, _mm256_sub_ps(n, _mm256_set1_ps(1.0)));
        let near = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(distance, _mm256_set1_ps(NEAR_UNIT))) == 0xFF;
        let scale = if near {
            two_step_scale(n)
        } else {
            _mm256_div_ps(_mm256_set1_ps(1.0), _mm256_sqrt_ps(n))
        };
        scaled(c, scale)
    }

    /// Component-major lanes (in [`super::lane_of`]'s order) to `w x y z` per track,
    /// tracks 0 and 1 in the first vector: a 4x4 transpose inside each 128-bit half.
    /// It is its own inverse, so it also takes eight quaternions `w x y z` to lanes.
    #[target_feature(enable = "avx2,fma")]
    unsafe fn transposed(c: [__m256; 4]) -> [__m256; 4] {
        let ab_lo = _mm256_unpacklo_ps(c[0], c[1]); // a0 b0 a1 b1 | a4 b4 a5 b5
        let ab_hi = _mm256_unpackhi_ps(c[0], c[1]); // a2 b2 a3 b3 | a6 b6 a7 b7
        let cd_lo = _mm256_unpacklo_ps(c[2], c[3]);
        let cd_hi = _mm256_unpackhi_ps(c[2], c[3]);
        [
            _mm256_shuffle_ps::<0x44>(ab_lo, cd_lo), // a0 b0 c0 d0 | a4 b4 c4 d4
            _mm256_shuffle_ps::<0xEE>(ab_lo, cd_lo), // lanes 1 and 5
            _mm256_shuffle_ps::<0x44>(ab_hi, cd_hi), // lanes 2 and 6
            _mm256_shuffle_ps::<0xEE>(ab_hi, cd_hi), // lanes 3 and 7
        ]
    }

    /// [`super::hermite_block`] on eight tracks.
    ///
    /// Writes `out`'s first `min(len, 32)` numbers rounded down to whole quaternions (the
    /// last block of a clip: its padding lanes are computed and not stored).
    ///
    /// # Safety
    /// AVX2 and FMA must be present; `block` holds 128 numbers.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(super) unsafe fn hermite_block(block: &[f32], w: Weights, out: &mut [f32]) {
        debug_assert!(block.len() == 16 * BLOCK);
        let (w0, w1, w2) = (_mm256_set1_ps(w[0]), _mm256_set1_ps(w[1]), _mm256_set1_ps(w[2]));
        let mut c = [_mm256_setzero_ps(); 4];
        for (k, component) in c.iter_mut().enumerate() {
            // SAFETY: every load is inside the block's 128 numbers.
            let (p0, dp, m0, m1) = unsafe {
                let at = block.as_ptr().add(BLOCK * k);
                (
                    _mm256_loadu_ps(at),
                    _mm256_loadu_ps(at.add(4 * BLOCK)),
                    _mm256_loadu_ps(at.add(8 * BLOCK)),
                    _mm256_loadu_ps(at.add(12 * BLOCK)),
                )
            };
            // super::component: p0 + w0 dp + w1 m0 + w2 m1, fused in that order.
            *component = _mm256_fmadd_ps(w2, m1, _mm256_fmadd_ps(w1, m0, _mm256_fmadd_ps(w0, dp, p0)));
        }
        // super::table_unit_scale: 1.5 - n / 2, fused.
        let scale = _mm256_fnmadd_ps(_mm256_set1_ps(0.5), length_squared(c), _mm256_set1_ps(1.5));
        store_tracks(transposed(scaled(c, scale)), out);
    }

    /// Pair `pair` of a linear row's tracks at fraction `u`, scaled: `super::linear_component`
    /// lane by lane, then `scale`.
    ///
    /// # Safety
    /// AVX2 and FMA must be present; `at` points at a rotation part whose halves are `half`
    /// numbers long and hold the pair.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn lerped_pair(at: *const f32, half: usize, pair: usize, u: __m256, scale: __m256) -> __m256 {
        // SAFETY: the caller's contract.
        let (p0, d) = unsafe {
            (
                _mm256_loadu_ps(at.add(8 * pair)),
                _mm256_loadu_ps(at.add(half + 8 * pair)),
            )
        };
        _mm256_mul_ps(_mm256_fmadd_ps(u, d, p0), scale)
    }

    /// [`super::lerp_tracks`]: eight tracks' scales at once from their chords, then a
    /// pair of tracks a vector.
    ///
    /// # Safety
    /// AVX2 and FMA must be present; `out` holds whole quaternions and `part` the numbers
    /// of as many tracks.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(super) unsafe fn lerp_tracks(part: &[f32], u: f32, terms: [f32; 2], out: &mut [f32]) {
        let tracks = out.len() / 4;
        let half = linear_part_len(tracks);
        debug_assert!(out.len().is_multiple_of(4) && part.len() == rotation_part_len(tracks, RotationRows::Linear));
        let (at, to) = (part.as_ptr(), out.as_mut_ptr());
        let (square, linear, one) = (_mm256_set1_ps(terms[1]), _mm256_set1_ps(terms[0]), _mm256_set1_ps(1.0));
        let u = _mm256_set1_ps(u);
        let pairs = tracks.div_ceil(2);
        // SAFETY: pair `p` (`p < pairs`) reads numbers `8 p..8 p + 8` of each half and
        // writes numbers `8 p..` of `out`, whole when `8 p + 8 <= out.len()`, else (an odd
        // last track) the first four; group `g` reads its eight chords after both halves.
        unsafe {
            for g in 0..tracks.div_ceil(BLOCK) {
                let chords = _mm256_loadu_ps(at.add(2 * half + BLOCK * g));
                // super::chord_scale, eight tracks at once.
                let scale = _mm256_fmadd_ps(chords, _mm256_fmadd_ps(chords, square, linear), one);
                // Pair `v` of the group is tracks `2 v` and `2 v + 1`, whose scales are lane
                // `v` of each half (`super::lane_of`): in-lane broadcasts.
                let spread = [
                    _mm256_permute_ps::<0x00>(scale),
                    _mm256_permute_ps::<0x55>(scale),
                    _mm256_permute_ps::<0xAA>(scale),
                    _mm256_permute_ps::<0xFF>(scale),
                ];
                let first = 4 * g;
                if 8 * (first + 4) <= out.len() {
                    for (v, scale) in spread.into_iter().enumerate() {
                        let q = lerped_pair(at, half, first + v, u, scale);
                        _mm256_storeu_ps(to.add(8 * (first + v)), q);
                    }
                    continue;
                }
                for (v, scale) in spread.into_iter().enumerate().take(pairs - first) {
                    let (pair, q) = (first + v, lerped_pair(at, half, first + v, u, scale));
                    if 8 * pair + 8 <= out.len() {
                        _mm256_storeu_ps(to.add(8 * pair), q);
                    } else {
                        _mm_storeu_ps(to.add(8 * pair), _mm256_castps256_ps128(q));
                    }
                }
            }
        }
    }

    /// Eight tracks' `w x y z` (two to a vector) into `out`: its first `min(len, 32)`
    /// numbers rounded down to whole quaternions (a clip's last block stores only its
    /// tracks, not the padding lanes).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn store_tracks(o: [__m256; 4], out: &mut [f32]) {
        // SAFETY: AVX2 is present (the caller's contract); each vector is stored whole
        // only when its eight numbers are inside `out` (all four for a whole block: one
        // test), else through a mask of the whole quaternions that are.
        unsafe {
            if out.len() >= 4 * BLOCK {
                for (j, v) in o.into_iter().enumerate() {
                    _mm256_storeu_ps(out.as_mut_ptr().add(8 * j), v);
                }
                return;
            }
            let wanted = 4 * (out.len() / 4);
            for (j, v) in o.into_iter().enumerate() {
                let at = out.as_mut_ptr().add(8 * j);
                if 8 * j + 8 <= wanted {
                    _mm256_storeu_ps(at, v);
                } else if 8 * j < wanted {
                    let first_four = _mm256_setr_epi32(-1, -1, -1, -1, 0, 0, 0, 0);
                    _mm256_maskstore_ps(at, first_four, v);
                }
            }
        }
    }

    /// [`super::normalize`] on eight quaternions `w x y z`.
    ///
    /// # Safety
    /// AVX2 and FMA must be present; `block` holds 32 numbers.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn normalize_block(block: &mut [f32]) {
        debug_assert!(block.len() == 4 * BLOCK);
        // SAFETY: every load and store is inside the block's 32 numbers; AVX2 and FMA are present.
        unsafe {
            let at = block.as_ptr();
            let loaded = [
                _mm256_loadu_ps(at),
                _mm256_loadu_ps(at.add(8)),
                _mm256_loadu_ps(at.add(16)),
                _mm256_loadu_ps(at.add(24)),
            ];
            let o = transposed(normalized(transposed(loaded)));
            for (j, v) in o.into_iter().enumerate() {
                _mm256_storeu_ps(block.as_mut_ptr().add(8 * j), v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic numbers in `[-1, 1)`.
    fn numbers(seed: u64, count: usize) -> Vec<f32> {
        let mut x = seed;
        (0..count)
            .map(|_| {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((x >> 40) as f32 / (1u64 << 23) as f32) * 2.0 - 1.0
            })
            .collect()
    }

    #[test]
    fn the_kernels_and_their_twins_give_the_same_bits() {
        if !vector_lanes() {
            eprintln!("skipped: no avx2 here, only the scalar twins run");
            return;
        }
        for seed in 0..200 {
            // Near unit (the Newton path) and far from it (the square root), NaN now and then.
            let mut block = numbers(seed, 128);
            if seed % 2 == 0 {
                for i in 0..8 {
                    let base = [1.0, 0.0, 0.0, 0.0];
                    for k in 0..4 {
                        block[8 * k + i] = base[k] + 0.01 * block[8 * k + i];
                    }
                }
            }
            if seed % 37 == 0 {
                block[3] = f32::NAN;
            }
            let w = [0.3, -0.1, 0.05, 0.4];
            let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            // The cubic kernel against its twin, whole and for a last block of fewer tracks
            // (the same numbers, and nothing written past them).
            let (mut fast, mut twin) = ([0f32; 32], [0f32; 32]);
            hermite_block(&block, w, &mut fast, true);
            hermite_block(&block, w, &mut twin, false);
            assert_eq!(bits(&fast), bits(&twin), "cubic, seed {seed}");
            for count in 1..BLOCK {
                let mut wide = [f32::MAX; 4 * BLOCK];
                hermite_block(&block, w, &mut wide[..4 * count], true);
                assert_eq!(
                    bits(&wide[..4 * count]),
                    bits(&twin[..4 * count]),
                    "seed {seed}, {count} tracks"
                );
                assert!(
                    wide[4 * count..].iter().all(|&x| x == f32::MAX),
                    "cubic, {count} tracks"
                );
            }
            // Linear parts of any number of tracks (whole groups of eight, a part group, an
            // odd last track), near unit or not: the same bits, nothing written past them.
            for tracks in [1, 2, 3, 7, 8, 9, 16, 21] {
                let half = linear_part_len(tracks);
                let mut part = numbers(seed + 500, rotation_part_len(tracks, RotationRows::Linear));
                if seed % 2 == 0 {
                    for (i, x) in part[..half].iter_mut().enumerate() {
                        *x = if i % 4 == 0 { 1.0 } else { 0.01 * *x };
                    }
                }
                if seed % 37 == 0 {
                    part[half + 1] = f32::NAN;
                }
                let (mut fast, mut twin) = (vec![f32::MAX; 4 * tracks + 8], vec![f32::MAX; 4 * tracks + 8]);
                lerp_tracks(&part, w[3], &mut fast[..4 * tracks], true);
                lerp_tracks(&part, w[3], &mut twin[..4 * tracks], false);
                assert_eq!(bits(&fast), bits(&twin), "linear, seed {seed}, {tracks} tracks");
                assert!(
                    fast[4 * tracks..].iter().all(|&x| x == f32::MAX),
                    "linear, {tracks} tracks"
                );
            }
            let mut quats = numbers(seed + 1000, 32);
            let mut copy = quats.clone();
            normalize(&mut quats, true);
            normalize(&mut copy, false);
            assert_eq!(
                quats.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                copy.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                "seed {seed}"
            );
        }
    }

    #[test]
    fn normalizing_gives_unit_quaternions_either_way() {
        for scale in [1.0f32, 1.001, 0.999, 0.5, 3.0] {
            let mut q: Vec<f32> = (0..40).map(|i| [0.5f32, 0.5, -0.5, 0.5][i % 4] * scale).collect();
            normalize(&mut q, vector_lanes());
            for quat in q.chunks_exact(4) {
                let n = length_squared([quat[0], quat[1], quat[2], quat[3]]);
                assert!((n - 1.0).abs() < 4e-7, "{scale}: {n}");
            }
        }
        let mut zero = [0f32; 4];
        normalize(&mut zero, false);
        assert!(zero.iter().all(|x| x.is_nan()));
    }
}
