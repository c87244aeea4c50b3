//! Rotation tracks eight at a time, one vector lane per track: the compiled form's blend
//! of a block of tabulated components, the baked form's normalization after its lerp, and
//! the one normalization both use. Each has an AVX2 kernel and a scalar twin that does the
//! same `f32` operations in the same order (no fused multiply-adds), so both give the same
//! bits (tested); the twin runs where AVX2 is absent and for a last block of fewer than
//! eight tracks.
//!
//! **Normalizing.** What is blended is nearly unit already (a compiled table is within
//! `1e-5` rad of unit quaternions; a baked lerp of two nearby frames is short by about
//! `th^2 / 8`), and a square root and a division cost more than the blend itself. So when
//! every length squared `n` of a block is within [`NEAR_UNIT`] of 1, the scale is two
//! Newton steps of `1 / sqrt(n)` from 1 (multiplies and adds; relative error below `3e-9`);
//! otherwise it is `1 / sqrt(n)` itself (a zero quaternion gives NaN, as the `f64` path
//! gives NaN for what has no rotation).

/// Tracks per block.
pub(crate) const BLOCK: usize = 8;

/// How far from 1 a length squared may be for the Newton steps: the first leaves a
/// relative error of about `3/8 e^2`, the second squares it again.
pub(crate) const NEAR_UNIT: f32 = 1.0 / 64.0;

/// Whether the AVX2 kernels can run here (the standard library caches the answer).
#[inline(always)]
pub(crate) fn vector_lanes() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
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
        *s = if near {
            let half = 0.5 * x;
            let first = 1.5 - half;
            first * (1.5 - (half * first) * first)
        } else {
            1.0 / x.sqrt()
        };
    }
    scale
}

/// `((w w + x x) + y y) + z z`.
#[inline(always)]
fn length_squared(q: [f32; 4]) -> f32 {
    ((q[0] * q[0] + q[1] * q[1]) + q[2] * q[2]) + q[3] * q[3]
}

/// Blend one block of a compiled row (for each Hermite number `p0, dp, m0, m1`, the
/// eight `w`, the eight `x`, `y`, `z`) at weights `w` into `out`, `w x y z` per track,
/// normalized; `out` holds up to eight tracks.
#[inline(always)]
pub(crate) fn hermite_block(block: &[f32], w: [f32; 3], out: &mut [f32], vector: bool) {
    #[cfg(target_arch = "x86_64")]
    if vector {
        let block = &block[..16 * BLOCK];
        if out.len() == 4 * BLOCK {
            // SAFETY: AVX2 is present (`vector`), the block holds 128 numbers and `out` 32.
            unsafe { avx2::hermite_block(block, w, out) };
        } else {
            // The last block of a clip: its padding lanes are computed and dropped.
            let mut full = [0f32; 4 * BLOCK];
            // SAFETY: as above, into a full block.
            unsafe { avx2::hermite_block(block, w, &mut full) };
            let n = out.len();
            out.copy_from_slice(&full[..n]);
        }
        return;
    }
    let _ = vector;
    let count = out.len() / 4;
    let mut q = [[0f32; 4]; BLOCK];
    for (i, quat) in q.iter_mut().enumerate().take(count) {
        for (k, c) in quat.iter_mut().enumerate() {
            let at = |j: usize| block[4 * BLOCK * j + BLOCK * k + i];
            *c = crate::runtime::compiled::hermite_value(at(0), at(1), at(2), at(3), w);
        }
    }
    write_normalized(&q, count, out);
}

/// Normalize the quaternions (`w x y z`, one after another) that fill `values`, a block
/// of eight at a time.
#[inline(always)]
pub(crate) fn normalize(values: &mut [f32], vector: bool) {
    let _ = vector;
    for block in values.chunks_mut(4 * BLOCK) {
        #[cfg(target_arch = "x86_64")]
        if vector && block.len() == 4 * BLOCK {
            // SAFETY: AVX2 is present (`vector`) and the block holds 32 numbers.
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
    use super::{BLOCK, NEAR_UNIT};
    use std::arch::x86_64::*;

    /// Four vectors of eight lanes, component-major (`w`, `x`, `y`, `z` of eight tracks),
    /// scaled to unit length as the scalar twin does.
    #[target_feature(enable = "avx2")]
    unsafe fn normalized(c: [__m256; 4]) -> [__m256; 4] {
        // No closures in these kernels: a closure may not inherit the target feature.
        let n = _mm256_add_ps(
            _mm256_add_ps(
                _mm256_add_ps(_mm256_mul_ps(c[0], c[0]), _mm256_mul_ps(c[1], c[1])),
                _mm256_mul_ps(c[2], c[2]),
            ),
            _mm256_mul_ps(c[3], c[3]),
        );
        let sign = _mm256_set1_ps(-0.0);
        let distance = _mm256_andnot_ps(sign, _mm256_sub_ps(n, _mm256_set1_ps(1.0)));
        let near = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(distance, _mm256_set1_ps(NEAR_UNIT))) == 0xFF;
        let scale = if near {
            let three_halves = _mm256_set1_ps(1.5);
            let half = _mm256_mul_ps(_mm256_set1_ps(0.5), n);
            let first = _mm256_sub_ps(three_halves, half);
            let second = _mm256_sub_ps(three_halves, _mm256_mul_ps(_mm256_mul_ps(half, first), first));
            _mm256_mul_ps(first, second)
        } else {
            _mm256_div_ps(_mm256_set1_ps(1.0), _mm256_sqrt_ps(n))
        };
        [
            _mm256_mul_ps(c[0], scale),
            _mm256_mul_ps(c[1], scale),
            _mm256_mul_ps(c[2], scale),
            _mm256_mul_ps(c[3], scale),
        ]
    }

    /// Component-major lanes to `w x y z` per track: `[q0|q1], [q2|q3], [q4|q5], [q6|q7]`.
    #[target_feature(enable = "avx2")]
    unsafe fn interleaved(c: [__m256; 4]) -> [__m256; 4] {
        let wx_lo = _mm256_unpacklo_ps(c[0], c[1]); // w0 x0 w1 x1 | w4 x4 w5 x5
        let wx_hi = _mm256_unpackhi_ps(c[0], c[1]); // w2 x2 w3 x3 | w6 x6 w7 x7
        let yz_lo = _mm256_unpacklo_ps(c[2], c[3]);
        let yz_hi = _mm256_unpackhi_ps(c[2], c[3]);
        let q04 = _mm256_shuffle_ps::<0x44>(wx_lo, yz_lo); // q0 | q4
        let q15 = _mm256_shuffle_ps::<0xEE>(wx_lo, yz_lo); // q1 | q5
        let q26 = _mm256_shuffle_ps::<0x44>(wx_hi, yz_hi);
        let q37 = _mm256_shuffle_ps::<0xEE>(wx_hi, yz_hi);
        [
            _mm256_permute2f128_ps::<0x20>(q04, q15),
            _mm256_permute2f128_ps::<0x20>(q26, q37),
            _mm256_permute2f128_ps::<0x31>(q04, q15),
            _mm256_permute2f128_ps::<0x31>(q26, q37),
        ]
    }

    /// The inverse of [`interleaved`].
    #[target_feature(enable = "avx2")]
    unsafe fn component_major(o: [__m256; 4]) -> [__m256; 4] {
        let q04 = _mm256_permute2f128_ps::<0x20>(o[0], o[2]);
        let q15 = _mm256_permute2f128_ps::<0x31>(o[0], o[2]);
        let q26 = _mm256_permute2f128_ps::<0x20>(o[1], o[3]);
        let q37 = _mm256_permute2f128_ps::<0x31>(o[1], o[3]);
        // q04 = w0 x0 y0 z0 | w4 x4 y4 z4, q15 = w1 x1 y1 z1 | w5 ...
        let a = _mm256_unpacklo_ps(q04, q15); // w0 w1 x0 x1 | w4 w5 x4 x5
        let b = _mm256_unpackhi_ps(q04, q15); // y0 y1 z0 z1 | y4 y5 z4 z5
        let c = _mm256_unpacklo_ps(q26, q37); // w2 w3 x2 x3 | w6 w7 x6 x7
        let d = _mm256_unpackhi_ps(q26, q37);
        let (a, b, c, d) = (
            _mm256_castps_pd(a),
            _mm256_castps_pd(b),
            _mm256_castps_pd(c),
            _mm256_castps_pd(d),
        );
        // w0 w1 w2 w3 | w4 w5 w6 w7 and so on.
        [
            _mm256_castpd_ps(_mm256_unpacklo_pd(a, c)),
            _mm256_castpd_ps(_mm256_unpackhi_pd(a, c)),
            _mm256_castpd_ps(_mm256_unpacklo_pd(b, d)),
            _mm256_castpd_ps(_mm256_unpackhi_pd(b, d)),
        ]
    }

    /// [`super::hermite_block`] on eight tracks.
    ///
    /// # Safety
    /// AVX2 must be present; `block` holds 128 numbers and `out` 32.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn hermite_block(block: &[f32], w: [f32; 3], out: &mut [f32]) {
        debug_assert!(block.len() == 16 * BLOCK && out.len() == 4 * BLOCK);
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
            // hermite_value: p0 + ((w0 dp + w1 m0) + w2 m1).
            *component = _mm256_add_ps(
                p0,
                _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(w0, dp), _mm256_mul_ps(w1, m0)),
                    _mm256_mul_ps(w2, m1),
                ),
            );
        }
        // SAFETY: AVX2 is present (the caller's contract); `out` holds 32 numbers.
        unsafe {
            let o = interleaved(normalized(c));
            for (j, v) in o.into_iter().enumerate() {
                _mm256_storeu_ps(out.as_mut_ptr().add(8 * j), v);
            }
        }
    }

    /// [`super::normalize`] on eight quaternions `w x y z`.
    ///
    /// # Safety
    /// AVX2 must be present; `block` holds 32 numbers.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn normalize_block(block: &mut [f32]) {
        debug_assert!(block.len() == 4 * BLOCK);
        // SAFETY: every load and store is inside the block's 32 numbers; AVX2 is present.
        unsafe {
            let at = block.as_ptr();
            let loaded = [
                _mm256_loadu_ps(at),
                _mm256_loadu_ps(at.add(8)),
                _mm256_loadu_ps(at.add(16)),
                _mm256_loadu_ps(at.add(24)),
            ];
            let o = interleaved(normalized(component_major(loaded)));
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
            let w = [0.3, -0.1, 0.05];
            let (mut fast, mut twin) = ([0f32; 32], [0f32; 32]);
            hermite_block(&block, w, &mut fast, true);
            hermite_block(&block, w, &mut twin, false);
            assert_eq!(fast.map(f32::to_bits), twin.map(f32::to_bits), "seed {seed}");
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
