//! The AVX2 kernels of the rows and the kept groups, each with a scalar twin that gives
//! the same bits (tested): row steps, blends, the kept cubic, four channels at a time.

use super::kept::{KeptGroup, KeptState};
use super::rows::{Blend, RowState};
use std::arch::x86_64::*;

/// `Blend::apply` four lanes at a time, each value written to `frame[outs[lane]]`. An
/// index below 2^51 in magnitude converts to `f64` exactly by adding it to the bits of
/// 2^52 + 2^51 and subtracting that number, the same value `as f64` gives; then the same
/// multiply and adds, in the same order.
///
/// # Safety
/// avx2 must be present; `min`, `step` and the lane arrays must have one length, a
/// multiple of 4, and `outs` no more; every index must be below 2^51 in magnitude.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn write(st: &RowState, min: &[f64], step: &[f64], mode: Blend, outs: &[usize], frame: &mut [f64]) {
    let n = outs.len();
    let bias = _mm256_set1_epi64x(0x4338_0000_0000_0000);
    let bias_value = _mm256_set1_pd(6_755_399_441_055_744.0);
    let exact = |q: __m256i| _mm256_sub_pd(_mm256_castsi256_pd(_mm256_add_epi64(q, bias)), bias_value);
    let mut c = 0;
    while c < n {
        // SAFETY: c + 4 <= the padded length of every lane array (the caller's contract).
        let v = unsafe {
            let lo = _mm256_loadu_pd(min.as_ptr().add(c));
            let scale = _mm256_loadu_pd(step.as_ptr().add(c));
            let q = _mm256_loadu_si256(st.q.as_ptr().add(c) as *const __m256i);
            let b = _mm256_add_pd(lo, _mm256_mul_pd(scale, exact(q)));
            match mode {
                Blend::On => b,
                Blend::Between(u) => {
                    let p = _mm256_loadu_si256(st.prev.as_ptr().add(c) as *const __m256i);
                    lerp4(_mm256_add_pd(lo, _mm256_mul_pd(scale, exact(p))), b, u)
                }
                Blend::Equal(u) => lerp4(b, b, u),
            }
        };
        put4(v, outs, c, frame);
        c += 4;
    }
}

/// `super::lerp` four lanes at a time: `a + u (b - a)`.
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) fn lerp4(a: __m256d, b: __m256d, u: f64) -> __m256d {
    _mm256_add_pd(a, _mm256_mul_pd(_mm256_set1_pd(u), _mm256_sub_pd(b, a)))
}

/// Write four lanes of `v` to `frame[outs[c..]]` (fewer at the end), straight from
/// the register.
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) fn put4(v: __m256d, outs: &[usize], c: usize, frame: &mut [f64]) {
    // Four channels in a row of the clip (lanes are in clip order): one store.
    if let (Some(&first), Some(&last)) = (outs.get(c), outs.get(c + 3)) {
        if last == first + 3 {
            if let Some(slots) = frame.get_mut(first..first + 4) {
                // SAFETY: four f64 slots in bounds.
                unsafe { _mm256_storeu_pd(slots.as_mut_ptr(), v) };
                return;
            }
        }
    }
    let mut put = |k: usize, value: f64| {
        if let Some(slot) = outs.get(c + k).and_then(|&o| frame.get_mut(o)) {
            *slot = value;
        }
    };
    let (low, high) = (_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v));
    put(0, _mm_cvtsd_f64(low));
    put(1, _mm_cvtsd_f64(_mm_unpackhi_pd(low, low)));
    put(2, _mm_cvtsd_f64(high));
    put(3, _mm_cvtsd_f64(_mm_unpackhi_pd(high, high)));
}

/// `KeptGroup::write` for every group, four lanes at a time (the same operations in
/// the same order).
///
/// # Safety
/// avx2 must be present; each state's lane arrays must have its group's channel count
/// padded to a multiple of 4.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn write_kept(groups: &[KeptGroup], states: &[KeptState], frame: &mut [f64]) {
    for (g, st) in groups.iter().zip(states) {
        let outs = &g.rows.out;
        // SAFETY (every load below): c + 4 <= the padded length of every lane array.
        let load = |a: &[f64], c: usize| unsafe { _mm256_loadu_pd(a.as_ptr().add(c)) };
        let cubic = |[a, b, cc, d]: [f64; 4], c: usize| {
            let ab = _mm256_add_pd(
                _mm256_mul_pd(_mm256_set1_pd(a), load(&st.v0, c)),
                _mm256_mul_pd(_mm256_set1_pd(b), load(&st.slope0, c)),
            );
            let abc = _mm256_add_pd(ab, _mm256_mul_pd(_mm256_set1_pd(cc), load(&st.v1, c)));
            _mm256_add_pd(abc, _mm256_mul_pd(_mm256_set1_pd(d), load(&st.slope1, c)))
        };
        match st.second {
            None => {
                for c in (0..outs.len()).step_by(4) {
                    put4(cubic(st.first, c), outs, c, frame);
                }
            }
            Some((w, u)) => {
                for c in (0..outs.len()).step_by(4) {
                    put4(lerp4(cubic(st.first, c), cubic(w, c), u), outs, c, frame);
                }
            }
        }
    }
}

/// `step_row_scalar` four lanes at a time: read the four fields (one 8-byte read when they
/// fit in it, else one each), shift each into place, sign-extend with the lane's sign bit
/// (`(x ^ m) - m`), then the same integer update.
///
/// # Safety
/// avx2 must be present; the lane arrays must have one length, a multiple of 4; every
/// `row + offset` must leave 8 readable bytes in `data` at its byte.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn step_row(data: &[u8], st: &mut RowState) {
    let n = st.q.len();
    let base = data.as_ptr() as *const i64;
    let row = _mm256_set1_epi64x(st.row as i64);
    let seven = _mm256_set1_epi64x(7);
    let (q, prev) = (st.q.as_mut_ptr(), st.prev.as_mut_ptr());
    let (offset, shift, sign) = (st.offset.as_ptr(), st.shift.as_ptr(), st.sign.as_ptr());
    let (rel, mask) = (st.rel.as_ptr(), st.mask.as_ptr());
    let mut c = 0;
    while c < n {
        // SAFETY: c + 4 <= n for every array (the caller's contract).
        unsafe {
            let load = |p: *const u64| _mm256_loadu_si256(p.add(c) as *const __m256i);
            let read = |bit: u64| {
                (base as *const u8)
                    .add((bit >> 3) as usize)
                    .cast::<i64>()
                    .read_unaligned()
            };
            let m = load(sign);
            let field = if st.whole[c / 4] {
                // The chunk's four fields are adjacent: one read, each lane shifts its own.
                let bit = st.row + *offset.add(c);
                let word = _mm256_set1_epi64x(read(bit));
                let at = _mm256_add_epi64(load(rel), _mm256_set1_epi64x((bit & 7) as i64));
                _mm256_and_si256(_mm256_srlv_epi64(word, at), load(mask))
            } else {
                // Four scalar loads: faster than a gather on the cores measured.
                let pos = _mm256_add_epi64(row, load(offset));
                let at = |k: usize| read(st.row + *offset.add(c + k));
                let word = _mm256_set_epi64x(at(3), at(2), at(1), at(0));
                let sh = load(shift);
                let up = _mm256_sllv_epi64(word, _mm256_sub_epi64(sh, _mm256_and_si256(pos, seven)));
                _mm256_srlv_epi64(up, sh)
            };
            let residual = _mm256_sub_epi64(_mm256_xor_si256(field, m), m);
            let now = _mm256_loadu_si256(q.add(c) as *const __m256i);
            let before = _mm256_loadu_si256(prev.add(c) as *const __m256i);
            let next = _mm256_add_epi64(_mm256_sub_epi64(_mm256_add_epi64(now, now), before), residual);
            _mm256_storeu_si256(q.add(c) as *mut __m256i, next);
            _mm256_storeu_si256(prev.add(c) as *mut __m256i, now);
        }
        c += 4;
    }
}
