//! Sizes the library refuses to go past, so that a tiny file or one bad argument cannot
//! ask for gigabytes. Every size that comes from a file or an argument is checked here
//! before anything is allocated; the errors name the limit.

/// The most samples one channel may hold or be resampled to: 2^24 (16,777,216), 38 hours
/// at 120 fps. Raw and compressed channels, fitting at a rate and resampling all check it.
pub const MAX_SAMPLES: usize = 1 << 24;

/// The most values (frames x channels) one baked clip may hold: 2^26 (67,108,864),
/// 256 MiB of `f32`.
pub const MAX_BAKED_VALUES: usize = 1 << 26;

/// The most markers one player step reports, the front ends' limit for
/// [`Player::advance_with_events`](crate::Player::advance_with_events): a larger step (over
/// millions of loops of a clip full of markers) is refused and the player does not move.
pub const MAX_EVENTS_PER_STEP: u64 = 1_000_000;

/// How many samples a span of `seconds` takes at one every `period` seconds
/// sample (`floor(seconds / period) + 1`), refused past [`MAX_SAMPLES`] or when the
/// numbers cannot give a count (not finite, period not positive).
pub fn samples_over(seconds: f64, period: f64) -> Result<usize, TooManySamples> {
    let count = (seconds / period + 1e-9).floor() + 1.0;
    if !(period.is_finite() && period > 0.0 && seconds.is_finite() && count.is_finite()) || count > MAX_SAMPLES as f64 {
        return Err(TooManySamples { seconds, period, count });
    }
    Ok(count.max(1.0) as usize)
}

/// A resampling that would need more samples than [`MAX_SAMPLES`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "{} s at one sample every {} s needs {} samples; the limit is {MAX_SAMPLES} a channel",
    format_f64(*.seconds), format_f64(*.period), format_f64(.count.floor())
)]
pub struct TooManySamples {
    /// The span's length.
    pub seconds: f64,
    /// Seconds per sample.
    pub period: f64,
    /// The samples it would take.
    pub count: f64,
}

/// An empty vector with room for a table of `rows` times x `columns` values a time, or an
/// error if this machine cannot give that much: the front ends' many-times calls (Python's
/// arrays, JavaScript's typed arrays) ask for one, and a request past the memory there is
/// is refused (Python's `MemoryError`, a thrown `Error`) instead of aborting the process.
pub fn reserve_table<T>(rows: usize, columns: usize) -> Result<Vec<T>, TableTooLarge> {
    let refused = TableTooLarge {
        rows,
        columns,
        value_bytes: std::mem::size_of::<T>(),
    };
    let len = rows.checked_mul(columns).ok_or(refused)?;
    let mut table = Vec::new();
    table.try_reserve_exact(len).map_err(|_| refused)?;
    Ok(table)
}

/// A table [`reserve_table`] could not allocate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "{rows} times x {columns} values a time ({:.1} GiB) cannot be allocated",
    *.rows as f64 * *.columns as f64 * *.value_bytes as f64 / (1u64 << 30) as f64
)]
pub struct TableTooLarge {
    /// Times asked for.
    pub rows: usize,
    /// Values at each time.
    pub columns: usize,
    /// Bytes of one value.
    pub value_bytes: usize,
}

use crate::format::format_f64;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_floor_plus_one_and_refused_past_the_limit() {
        assert_eq!(samples_over(1.0, 0.25), Ok(5));
        assert_eq!(samples_over(0.0, 0.1), Ok(1));
        assert!(samples_over(1e12, 0.01).is_err());
        assert!(samples_over(1.0, 1e-300).is_err());
        assert!(samples_over(f64::NAN, 0.1).is_err());
        assert!(samples_over(1.0, 0.0).is_err());
        let e = samples_over(1e10, 1.0).unwrap_err().to_string();
        assert!(e.contains("the limit is 16777216"), "{e}");
    }

    #[test]
    fn a_table_past_memory_is_refused_not_aborted() {
        let small: Vec<f64> = reserve_table(3, 4).unwrap();
        assert!(small.is_empty() && small.capacity() >= 12);
        // A product past usize, and one whose bytes pass isize::MAX (no allocator gives it,
        // whatever the machine's overcommit policy).
        let e = reserve_table::<f64>(usize::MAX / 2, 3).unwrap_err();
        assert_eq!((e.rows, e.columns, e.value_bytes), (usize::MAX / 2, 3, 8));
        let e = reserve_table::<f64>(usize::MAX / 16, 1).unwrap_err();
        assert_eq!(e.rows, usize::MAX / 16);
        let e = TableTooLarge {
            rows: 10_000_000,
            columns: 4000,
            value_bytes: 8,
        }
        .to_string();
        assert_eq!(e, "10000000 times x 4000 values a time (298.0 GiB) cannot be allocated");
    }
}
