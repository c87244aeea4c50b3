//! Exact remainders of a time by a period: what keeps the local time of a far copy as
//! exact as the time itself.

use crate::error_free::two_product;

/// `(q, r)` with `x = q * p + r`, `q` a whole number and `0 <= r < p`, `r` exact.
///
/// `fmod` is exact but slow (glibc walks the exponent difference bit by bit), so the
/// common case computes `q * p` exactly as a sum of two doubles (Dekker's product)
/// and subtracts it: `x - hi` is exact by Sterbenz's lemma since `hi` is within a
/// factor of two of `x`, and the true remainder is representable, so the last
/// subtraction is exact too. Huge quotients fall back to `%`.
#[inline]
pub fn exact_div_rem(x: f64, p: f64) -> (f64, f64) {
    exact_div_rem_with(x, p, 1.0 / p)
}

/// [`exact_div_rem`] with `1 / p` precomputed: the estimate of `q` may be off by one
/// through rounding, which the exact remainder detects and corrects.
#[inline(always)]
pub fn exact_div_rem_with(x: f64, p: f64, inv_p: f64) -> (f64, f64) {
    let ratio = x * inv_p;
    if !on_common_path(x, p, inv_p) {
        let r = x % p;
        return (((x - r) / p).round(), r);
    }
    // Truncation is floor here (ratio >= 0) and, unlike `floor()`, needs no libm
    // call on baseline x86-64.
    let mut q = ratio as i64 as f64;
    if q <= 0.0 {
        return if x < p { (0.0, x) } else { (1.0, x - p) };
    }
    let rem = |q: f64| {
        let (hi, lo) = two_product(q, p);
        (x - hi) - lo
    };
    let mut r = rem(q);
    if r < 0.0 {
        q -= 1.0;
        r = rem(q);
    } else if r >= p {
        q += 1.0;
        r = rem(q);
    }
    (q, r)
}

/// Whether [`exact_div_rem_with`] takes its fast path for `x / p`: the quotient below 2^52
/// (so `q` and `q p` stay exact integers) and no overflow or underflow on the way.
#[inline(always)]
pub(super) fn on_common_path(x: f64, p: f64, inv_p: f64) -> bool {
    x < 1e290 && x * inv_p < 4503599627370496.0 && p > 1e-290
}

/// [`two_product`] for a whole `a` below 2^26 and `b`'s [`split`](crate::error_free::split) known: such an `a` is its
/// own high half (`ah = a`, `al = 0`), so the terms with `al` vanish: the same product and
/// error in four operations.
#[inline(always)]
pub(super) fn two_product_split(a: f64, b: f64, (bh, bl): (f64, f64)) -> (f64, f64) {
    let p = a * b;
    (p, (a * bh - p) + a * bl)
}
