//! Error-free transformations: a product or a sum as its rounded result and the exact
//! error beside it, from rounded operations only (no fused instruction needed). The cycled
//! copies' exact remainders (`extrapolation/remainder.rs`) and WebAssembly's fused
//! multiply-add (`fused.rs`) are built on them.

/// `v` as `hi + lo` with halves of 26 bits each (Veltkamp's split), so that products of
/// halves are exact.
#[inline(always)]
pub(crate) fn split(v: f64) -> (f64, f64) {
    const SPLIT: f64 = 134217729.0; // 2^27 + 1
    let c = SPLIT * v;
    let hi = c - (c - v);
    (hi, v - hi)
}

/// `a * b` as `p + err` exactly, `p` the rounded product (Dekker and Veltkamp), where
/// nothing overflows or underflows on the way.
#[inline(always)]
pub(crate) fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    let err = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    (p, err)
}

/// The rounded sum and its error, `s + e == a + b` exactly (Knuth's two-sum).
#[inline(always)]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}
