//! The order a batch call blends its instances in: by table row, where the table is
//! too large for the core's cache. Instances at random phases of one clip are spread over
//! the whole table, so in the caller's order each instance's row is a fresh read from
//! beyond the core's cache (a 50-track table is 445 KB, and the poses being written push
//! it out). Blended by row, instances on one segment read its row once and then from the
//! cache, and the rows are read in ascending order, which the hardware's stream prefetch
//! follows. The poses are then written out of order, which costs where the rows would
//! have stayed in the cache anyway (measured, 1000 instances: a 27 KB table 1.18-1.26x,
//! 178 KB 1.03-1.08x; 312 KB 0.95x, 445 KB 0.87-0.95x), hence
//! [`rows_leave_the_cache`]. The order changes nothing a pose holds: each instance's blend
//! reads only its own row and fraction.

/// A located instance's segment, or this where it has none (the exact path fills it).
pub(crate) const NO_SEGMENT: u32 = u32::MAX;

/// Whether a table of `bytes` is worth reading by row: more than half the core's
/// second-level cache, so it does not stay there beside the poses being written.
pub(crate) fn rows_leave_the_cache(bytes: usize) -> bool {
    bytes > level_two_cache_bytes() / 2
}

/// The core's second-level cache, from `cpuid` leaf `0x8000_0006` (which AMD and Intel
/// both fill: its size in KiB in `ecx`'s upper half) on x86-64, read once; 256 KiB where
/// the processor does not say, or elsewhere.
fn level_two_cache_bytes() -> usize {
    const UNKNOWN: usize = 256 << 10;
    static BYTES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *BYTES.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            // (An `unsafe fn` in the oldest Rust this builds with, safe in newer ones:
            // `cpuid` is on every x86-64 processor.)
            #[allow(unused_unsafe)]
            let cpuid = |leaf| unsafe { std::arch::x86_64::__cpuid(leaf) };
            if cpuid(0x8000_0000).eax >= 0x8000_0006 {
                let kib = (cpuid(0x8000_0006).ecx >> 16) as usize;
                if kib > 0 {
                    return kib << 10;
                }
            }
        }
        UNKNOWN
    })
}

/// The most instances a batch orders at once (their indices fit `u16`).
pub(crate) const MAX_CHUNK: usize = 1024;

/// `0, 1, 2, ...`: the callers' order, with nothing written.
static IN_ORDER: [u16; MAX_CHUNK] = {
    let mut order = [0u16; MAX_CHUNK];
    let mut j = 0;
    while j < order.len() {
        order[j] = j as u16;
        j += 1;
    }
    order
};

/// The order a chunk of located instances (`found`, at most [`MAX_CHUNK`]) blends in: by
/// row ([`by_row`]) when `sort` asks for it and they are not in row order already, else
/// the callers' own. An instance without a segment is left out of a sorted order and
/// skipped by the blend in the callers'.
pub(crate) fn blend_order<'a>(found: &[u32], segments: usize, sort: bool, sorted: &'a mut [u16]) -> &'a [u16] {
    if !sort || in_row_order(found) {
        return &IN_ORDER[..found.len()];
    }
    let placed = by_row(found, segments, sorted);
    &sorted[..placed]
}

/// Whether the instances come by ascending segment (every instance at one time, or on
/// one segment): then no sort, whose counts would wait on each other, all in one bucket.
/// Neighbours compared side by side, in one vector pass; one without a segment passes
/// whatever follows it, so a descent across it goes unseen, which costs only speed (the
/// order changes no pose).
fn in_row_order(found: &[u32]) -> bool {
    found
        .windows(2)
        .fold(true, |ordered, w| ordered & ((w[0] <= w[1]) | (w[0] == NO_SEGMENT)))
}

/// Buckets of the counting sort: one segment each up to 256 segments; past that,
/// neighbouring segments share one (the reads stay in ascending order of buckets).
const BUCKETS: usize = 256;

/// Into `order`, the indices (into `found`) of the instances with a segment, by
/// ascending segment bucket and, within one, in their own order; returns how many (the
/// others are left to the exact path).
/// A counting sort: two passes over `found` and one over the buckets. `found` holds at
/// most `u16::MAX` instances and `order` at least as many as `found`.
fn by_row(found: &[u32], segments: usize, order: &mut [u16]) -> usize {
    debug_assert!(found.len() <= u16::MAX as usize && order.len() >= found.len());
    // `segments >> shift` fits the buckets: the segment index's bits beyond eight.
    let bits = usize::BITS - segments.saturating_sub(1).leading_zeros();
    let shift = bits.saturating_sub(BUCKETS.trailing_zeros());
    let mut starts = [0u16; BUCKETS + 1];
    for &k in found.iter().filter(|&&k| k != NO_SEGMENT) {
        starts[(k >> shift) as usize + 1] += 1;
    }
    for b in 1..=BUCKETS {
        starts[b] += starts[b - 1];
    }
    let placed = starts[BUCKETS] as usize;
    for (j, &k) in found.iter().enumerate() {
        if k != NO_SEGMENT {
            let next = &mut starts[(k >> shift) as usize];
            order[*next as usize] = j as u16;
            *next += 1;
        }
    }
    placed
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The second-level cache is what this machine's processor reports (Linux's
    /// `sysfs`, read independently), where it says.
    #[test]
    fn the_cache_size_is_the_processors() {
        let dir = "/sys/devices/system/cpu/cpu0/cache/index2";
        let read = |name: &str| std::fs::read_to_string(format!("{dir}/{name}"));
        let (Ok(level), Ok(size)) = (read("level"), read("size")) else {
            eprintln!("skipped: {dir} is not readable here");
            return;
        };
        if level.trim() != "2" {
            eprintln!("skipped: {dir} is not the second-level cache here");
            return;
        }
        let kib: usize = size.trim().trim_end_matches('K').parse().expect("a size in KiB");
        assert_eq!(level_two_cache_bytes(), kib << 10);
    }

    /// Instances already by segment blend in their own order; any descent sorts them.
    #[test]
    fn a_chunk_in_row_order_is_not_sorted() {
        let mut sorted = [0u16; 8];
        let found = [1, 1, 4, NO_SEGMENT, 7];
        assert_eq!(blend_order(&found, 8, true, &mut sorted), [0, 1, 2, 3, 4]);
        let found = [3, 1, NO_SEGMENT, 2];
        assert_eq!(blend_order(&found, 8, true, &mut sorted), [1, 3, 0]);
        assert_eq!(blend_order(&found, 8, false, &mut sorted), [0, 1, 2, 3]);
    }

    /// Against a stable sort by bucket (the independent order), for table sizes on both
    /// sides of the bucket count, with instances that have no segment.
    #[test]
    fn instances_come_by_ascending_row_bucket_and_in_their_own_order_within_one() {
        let mut units = crate::test_units::units(7);
        let mut next = move || (units() * (1u64 << 32) as f64) as usize;
        for segments in [1, 2, 255, 256, 257, 1000, 70_000] {
            let found: Vec<u32> = (0..1000)
                .map(|_| {
                    if next() % 9 == 0 {
                        NO_SEGMENT
                    } else {
                        (next() % segments) as u32
                    }
                })
                .collect();
            let mut order = vec![0u16; found.len()];
            let placed = by_row(&found, segments, &mut order);
            // The bucket a segment falls in: the same number of buckets whatever the size.
            let width = segments.div_ceil(BUCKETS).next_power_of_two();
            let mut expected: Vec<u16> = (0..found.len() as u16)
                .filter(|&j| found[j as usize] != NO_SEGMENT)
                .collect();
            expected.sort_by_key(|&j| found[j as usize] as usize / width);
            assert_eq!(&order[..placed], &expected[..], "{segments} segments");
        }
    }
}
