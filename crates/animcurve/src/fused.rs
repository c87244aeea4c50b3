//! A fused multiply-add with `mul_add`'s bits on every target, quick where the processor
//! has no fused instruction.
//!
//! The weighted solve is spelled in fused multiply-adds so that every build gives the same
//! bits (`channel/bezier`). WebAssembly has no fused instruction, and Rust's `mul_add` there
//! is a call into a software `fma` (about 13 ns in Node 20; a weighted sample makes about 14
//! of them). [`Fused::fused`] is `mul_add` on other targets, and on WebAssembly Boldo and
//! Melquiond's emulation (S. Boldo, G. Melquiond, "Emulation of FMA and correctly rounded
//! sums: proved algorithms using rounding to odd", IEEE Transactions on Computers 57(4),
//! 2008, algorithm 5): the exact product as two numbers (Dekker's), the exact sum of its
//! high part and the addend (Knuth's two-sum), their two low parts summed with rounding to
//! odd, and that added to the high sum with rounding to nearest. That is the correctly
//! rounded `a b + c` wherever nothing overflows or underflows (their theorem); outside
//! the range where that is sure ([`emulation_holds`]) the library's `fma` is called.

use crate::error_free::{two_product, two_sum};

/// A fused multiply-add that gives `f64::mul_add`'s bits on every target.
pub(crate) trait Fused {
    /// `self * b + c` rounded once.
    fn fused(self, b: f64, c: f64) -> f64;
}

impl Fused for f64 {
    #[inline(always)]
    fn fused(self, b: f64, c: f64) -> f64 {
        #[cfg(target_arch = "wasm32")]
        {
            emulated_fma(self, b, c)
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.mul_add(b, c)
        }
    }
}

/// `2^995`: Dekker's split multiplies by `2^27 + 1`, which must not overflow.
const SPLIT_MAX: f64 = f64::from_bits((1023 + 995) << 52);
/// `2^1000`: the product and the addend, far enough from overflow for the sums.
const SUM_MAX: f64 = f64::from_bits((1023 + 1000) << 52);
/// `2^-969`: a product at least this large has an exact error term (`2^-1022`, the least
/// normal number, times `2^53`); an addend this large keeps every sum's parts normal.
const NORMAL_MIN: f64 = f64::from_bits((1023 - 969) << 52);

/// Whether the emulation's theorem covers `a b + c` (with `p` the rounded product): finite
/// operands split without overflow, a product and an addend neither near overflow nor
/// near underflow (an addend of 0 is fine: the result is then the rounded product).
#[inline(always)]
fn emulation_holds(a: f64, b: f64, c: f64, p: f64) -> bool {
    let (a, b, c, p) = (a.abs(), b.abs(), c.abs(), p.abs());
    // (Each comparison fails for a NaN, so NaNs and infinities go to the library.)
    let normal = NORMAL_MIN..=SUM_MAX;
    (a <= SPLIT_MAX) & (b <= SPLIT_MAX) & normal.contains(&p) & (normal.contains(&c) | (c == 0.0))
}

/// `a b + c` rounded once, by arithmetic rounded at each step (see the module's notes);
/// the same bits as `a.mul_add(b, c)` for every input.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
#[inline(always)]
pub(crate) fn emulated_fma(a: f64, b: f64, c: f64) -> f64 {
    let (p, error) = two_product(a, b);
    if !emulation_holds(a, b, c, p) {
        return fma_out_of_range(a, b, c);
    }
    let (high, low) = two_sum(c, p);
    high + sum_rounded_to_odd(low, error)
}

/// The cases the emulation leaves: a zero factor (exactly `p + c`, whose zero signs are
/// the fused operation's), else the library's `fma`.
#[cold]
#[inline(never)]
fn fma_out_of_range(a: f64, b: f64, c: f64) -> f64 {
    if (a == 0.0 || b == 0.0) && a.is_finite() && b.is_finite() {
        return a * b + c;
    }
    a.mul_add(b, c)
}

/// `a + b` rounded to odd: the exact sum, else of the two numbers on either side of it the
/// one whose last bit is 1 (the rounded sum, or its neighbour towards the exact one).
#[inline(always)]
fn sum_rounded_to_odd(a: f64, b: f64) -> f64 {
    let (s, e) = two_sum(a, b);
    let bits = s.to_bits();
    // Without a branch (whether the sum is exact varies from call to call, so a branch on
    // it would be unpredictable): one step of the bit pattern where the sum is inexact and
    // even, away from zero where the error has the sum's sign, else towards it. (A sum
    // that rounds to 0 is exact, so `s` is not 0 where it steps; neighbouring numbers of
    // one sign have neighbouring bit patterns.)
    let step = ((e != 0.0) & (bits & 1 == 0)) as u64;
    let towards_zero = (bits ^ e.to_bits()) >> 63;
    f64::from_bits(bits.wrapping_add(step.wrapping_mul(1u64.wrapping_sub(towards_zero << 1))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The emulation against the processor's (or the C library's) fused operation, bit for
    /// bit (NaNs as NaNs).
    fn agrees(a: f64, b: f64, c: f64) -> Result<(), TestCaseError> {
        let (got, want) = (emulated_fma(a, b, c), a.mul_add(b, c));
        prop_assert!(
            got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
            "fma({a:e}, {b:e}, {c:e}): emulated {got:e} ({:#x}), fused {want:e} ({:#x})",
            got.to_bits(),
            want.to_bits()
        );
        Ok(())
    }

    /// A number with a random 53-bit significand, sign and an exponent in `exp`.
    fn number(exp: std::ops::Range<i32>) -> impl Strategy<Value = f64> {
        (any::<u64>(), exp, any::<bool>()).prop_map(|(m, e, neg)| {
            let x = (1.0 + (m >> 11) as f64 / (1u64 << 53) as f64) * 2f64.powi(e);
            if neg {
                -x
            } else {
                x
            }
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200_000))]

        /// Operands of the sizes the solve meets (and far beyond), the addend anywhere
        /// from much smaller than the product to much larger.
        #[test]
        fn random_operands(a in number(-60..60), b in number(-60..60), c in number(-130..130)) {
            agrees(a, b, c)?;
        }

        /// The hard cases: an addend that cancels the product's leading bits (the result
        /// is then the product's error, or a few bits of it), and one that puts the exact
        /// sum on or beside a halfway point between two numbers.
        #[test]
        fn cancelling_and_halfway_addends(a in number(-30..30), b in number(-30..30), ulps in -4i64..4, shift in 0u32..60) {
            let p = a * b;
            agrees(a, b, -p)?;
            let beside = f64::from_bits((p.to_bits() as i64 + ulps) as u64);
            agrees(a, b, -beside)?;
            // Half an ulp of the product, shifted down: sums near halfway points.
            let half = (p.abs() * f64::EPSILON / 2.0) / 2f64.powi(shift as i32);
            agrees(a, b, half)?;
            agrees(a, b, -half)?;
            agrees(a, b, beside + half)?;
        }

        /// Random bit patterns: every exponent, subnormal numbers, infinities and NaNs,
        /// which the library handles.
        #[test]
        fn any_bits(a in any::<u64>(), b in any::<u64>(), c in any::<u64>()) {
            agrees(f64::from_bits(a), f64::from_bits(b), f64::from_bits(c))?;
        }
    }

    /// The tests above compare the emulation itself, not the library's `fma` it falls back
    /// to: the numbers of a solve (and the random operands) are in its range.
    #[test]
    fn the_solves_numbers_are_emulated() {
        for (a, b, c) in [
            (1.5, 2.5, 0.3),
            (-3e-4, 7.25, 0.0),
            (0.1, 1e-6, -2e-7),
            (2f64.powi(59), 2f64.powi(-60), 2f64.powi(-129)),
        ] {
            assert!(emulation_holds(a, b, c, a * b), "{a:e} {b:e} {c:e}");
        }
        for (a, b, c) in [
            (0.0, 1.0, 1.0),
            (1e-200, 1e-200, 1.0),
            (f64::INFINITY, 1.0, 0.0),
            (1.0, 1.0, f64::NAN),
            (1.0, 1.0, 1e-310),
        ] {
            assert!(!emulation_holds(a, b, c, a * b), "{a:e} {b:e} {c:e}");
        }
    }

    #[test]
    fn zeros_infinities_and_limits() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            NORMAL_MIN,
            SPLIT_MAX,
            SUM_MAX,
            1.0 + f64::EPSILON,
            1.0 - f64::EPSILON / 2.0,
        ];
        for &a in &specials {
            for &b in &specials {
                for &c in &specials {
                    agrees(a, b, c).unwrap();
                }
            }
        }
    }

    /// Rounding to odd against integer arithmetic: two numbers of exponents -30 to 30 as
    /// multiples of `2^-83` (at most 115 bits in an `i128`), their exact sum, and that
    /// rounded to odd at 53 bits by hand.
    fn rounded_to_odd_by_integers(a: f64, b: f64) -> f64 {
        const SCALE: i32 = 83;
        let fixed = |x: f64| -> i128 {
            let (m, e) = (
                (x.to_bits() & ((1 << 52) - 1)) | (1 << 52),
                ((x.to_bits() >> 52) & 0x7ff) as i32 - 1075,
            );
            let m = (m as i128) << (e + SCALE);
            if x < 0.0 {
                -m
            } else {
                m
            }
        };
        let sum = fixed(a) + fixed(b);
        if sum == 0 {
            return 0.0;
        }
        let (negative, mut magnitude) = (sum < 0, sum.unsigned_abs());
        let bits = 128 - magnitude.leading_zeros() as i32;
        let drop = (bits - 53).max(0);
        let inexact = magnitude & ((1u128 << drop) - 1) != 0;
        magnitude >>= drop;
        if inexact {
            magnitude |= 1;
        }
        let x = magnitude as f64 * 2f64.powi(drop - SCALE);
        if negative {
            -x
        } else {
            x
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(100_000))]

        #[test]
        fn sums_rounded_to_odd(a in number(-30..30), b in number(-30..30)) {
            let (got, want) = (sum_rounded_to_odd(a, b), rounded_to_odd_by_integers(a, b));
            prop_assert_eq!(got.to_bits(), want.to_bits(), "{:e} + {:e}", a, b);
        }
    }

    /// The oracle itself: exact sums stay exact, and an inexact one is odd.
    #[test]
    fn the_integer_oracle_rounds_to_odd() {
        let (big, small) = (2f64.powi(23), 2f64.powi(-30));
        assert_eq!(rounded_to_odd_by_integers(1.0, small), 1.0 + small);
        // 2^23 + 2^-30 is not a number (54 bits): the odd one beside it is 2^23 + 2^-29.
        assert_eq!(rounded_to_odd_by_integers(big, small), big + 2.0 * small);
        // Below 2^23 the numbers are 2^-30 apart: of the two beside 2^23 - 1.5 2^-30, the
        // odd one is 2^23 - 2^-30.
        assert_eq!(rounded_to_odd_by_integers(big, -1.5 * small), big - small);
        assert_eq!(rounded_to_odd_by_integers(-big, 1.5 * small), small - big);
    }
}
