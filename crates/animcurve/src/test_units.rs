//! Deterministic numbers for the unit tests, so every run checks the same cases.

/// Uniform numbers in `[0, 1)` from `seed` (a 64-bit linear congruential generator,
/// Knuth's MMIX constants; the top 53 bits).
pub(crate) fn units(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}
