//! Asking for memory before it is read, where the hardware's own prefetch cannot guess it.

/// Ask for the cache lines `data` spans (into every level, for reading soon). Nothing on
/// targets other than x86-64.
#[inline(always)]
pub(crate) fn lines<T>(data: &[T]) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let base = data.as_ptr() as *const i8;
        for line in (0..std::mem::size_of_val(data)).step_by(64) {
            // SAFETY: a prefetch has no effect on memory and cannot fault; the addresses
            // are inside `data`.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(base.add(line)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = data;
}
