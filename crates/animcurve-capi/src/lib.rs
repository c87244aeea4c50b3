//! # animcurve-capi
//!
//! animcurve from C (and from anything that calls C: C++, C#, Zig, Lua's FFI...). The
//! header is `include/animcurve.h`, generated from this crate by cbindgen; the library is
//! `libanimcurve_c` (`.so`/`.dylib`/`.dll` and `.a`).
//!
//! **Shape.** Every object is an opaque handle made by an `ac_*_new`/`ac_*_load`/
//! `ac_clip_compile` call and given back to its `ac_*_free` (free accepts NULL). Every
//! call that can fail returns an [`ac_status`]; its message, which says where and what
//! was expected (the CLI's and Python's words), is [`ac_last_error`]'s until the next
//! failing call on the same thread. Results go through out-pointers, so a failed call
//! leaves them untouched. Words (tangent rules, extrapolation and play modes) are the
//! ones every other front end uses, given as UTF-8 C strings.
//!
//! **Safety at the border.** No Rust panic crosses it: each entry point catches one and
//! returns [`ac_status::AC_PANIC`]. NULL handles, NULL out-pointers, NULL arrays with a
//! non-zero length, buffers of the wrong size and words that are not UTF-8 are refused
//! with a message naming the argument. What C cannot check for us stays the caller's: a
//! handle must come from this library and not be used after its free, and an array's
//! length must be true.
//!
//! **Threads.** Evaluating a channel or a clip without a cursor reads it only: one handle
//! may be shared by many threads. A cursor, a player and a compiled clip's instance are
//! state: one thread at a time each (give each thread its own; they are cheap).
//!
//! The numbers are the core's, bit for bit: `tests/embedding` checks them against the CLI.

//!
//! # Safety
//!
//! Every entry point that takes a pointer is `unsafe` (for Rust callers of the rlib; C
//! has no such mark) under one contract, stated here once rather than on each: a handle
//! is NULL or a live one this library made (not freed, not used by two threads at once
//! where it is state); a string is NULL or NUL-terminated; an array is NULL (refused
//! unless its length is 0) or holds at least the length given; an out-pointer is NULL
//! (refused) or points to writable memory of its type.

// The C names are the ABI: `ac_channel`, not `AcChannel`.
#![allow(non_camel_case_types)]
// The crate's `# Safety` section covers every entry point (one contract for all).
#![allow(clippy::missing_safety_doc)]

mod channel;
mod clip;
mod mixer;
mod player;

pub use channel::*;
pub use clip::*;
pub use mixer::*;
pub use player::*;

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What a call did. `AC_OK` is 0; every other value is a failure whose message is
/// [`ac_last_error`]'s.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ac_status {
    /// Done.
    AC_OK = 0,
    /// An argument was refused: NULL, a bad word, a wrong length, a time or value that
    /// is not finite where one must be, an index past the end.
    AC_BAD_ARGUMENT = 1,
    /// A file could not be read (missing, unreadable).
    AC_FILE = 2,
    /// A file's content was refused (not a format animcurve reads, or malformed: the
    /// message gives the line and column).
    AC_FORMAT = 3,
    /// An edit was refused (it would break the channel: a key passing its neighbour, a
    /// third key at one time...). The channel is unchanged.
    AC_REFUSED = 4,
    /// A bug in animcurve: a panic was caught at the border. Please report the message.
    AC_PANIC = 5,
}

/// A failed call's status and message.
pub(crate) struct Failure {
    status: ac_status,
    message: String,
}

impl Failure {
    pub(crate) fn argument(message: impl Into<String>) -> Failure {
        Failure {
            status: ac_status::AC_BAD_ARGUMENT,
            message: message.into(),
        }
    }

    /// Argument `name` refused in the core's words (`index: expected a key index below 3, ...`).
    pub(crate) fn of_argument(name: &str, e: impl std::fmt::Display) -> Failure {
        Failure::argument(format!("{name}: {e}"))
    }

    pub(crate) fn refused(e: impl std::fmt::Display) -> Failure {
        Failure {
            status: ac_status::AC_REFUSED,
            message: e.to_string(),
        }
    }

    /// A channel's refusal: a bad index or number is the caller's argument; an edit that
    /// would break the channel is refused.
    pub(crate) fn edit(e: animcurve::ChannelError) -> Failure {
        use animcurve::ChannelError as E;
        match e {
            E::NoSuchKey { .. } | E::NotFinite { .. } | E::BadWeight { .. } => Failure::argument(e.to_string()),
            other => Failure::refused(other),
        }
    }

    pub(crate) fn format(e: animcurve_io::FormatError) -> Failure {
        let status = match e {
            animcurve_io::FormatError::NotFound { .. }
            | animcurve_io::FormatError::Read { .. }
            | animcurve_io::FormatError::Write { .. } => ac_status::AC_FILE,
            _ => ac_status::AC_FORMAT,
        };
        Failure {
            status,
            message: e.to_string(),
        }
    }
}

pub(crate) type Outcome = Result<(), Failure>;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// `text` as C text. Names and messages never hold NUL in practice; one that did is cut
/// there rather than lost.
pub(crate) fn c_text(text: &str) -> CString {
    CString::new(text.split('\0').next().unwrap_or_default()).unwrap_or_default()
}

fn remember(message: &str) {
    let text = c_text(message);
    LAST_ERROR.with(|e| *e.borrow_mut() = text);
}

/// Run one entry point's body: its failure or a caught panic becomes the status and the
/// thread's last message. Inlined, so the body is compiled into the entry point (a call
/// through the closure was 4 ns of a 9 ns `ac_channel_sample`, measured); the failures
/// are out of line.
#[inline(always)]
pub(crate) fn guard(body: impl FnOnce() -> Outcome) -> ac_status {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => ac_status::AC_OK,
        Ok(Err(failure)) => failed(failure),
        Err(panic) => panicked(panic),
    }
}

#[cold]
#[inline(never)]
fn failed(failure: Failure) -> ac_status {
    remember(&failure.message);
    failure.status
}

#[cold]
#[inline(never)]
fn panicked(panic: Box<dyn std::any::Any + Send>) -> ac_status {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".to_string());
    remember(&format!("animcurve panicked (a bug; please report it): {what}"));
    ac_status::AC_PANIC
}

#[cold]
fn no_handle(name: &str) -> Failure {
    Failure::argument(format!("{name}: expected a handle, found NULL"))
}

/// The handle behind `p`, or a refusal naming `name`.
pub(crate) fn handle<'a, T>(p: *const T, name: &str) -> Result<&'a T, Failure> {
    // SAFETY: the caller's promise (the header's): a non-NULL handle is live and ours.
    unsafe { p.as_ref() }.ok_or_else(|| no_handle(name))
}

/// The handle behind `p` for a change, or a refusal naming `name`.
pub(crate) fn handle_mut<'a, T>(p: *mut T, name: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: as `handle`, and the caller uses it from one thread at a time.
    unsafe { p.as_mut() }.ok_or_else(|| no_handle(name))
}

/// Write `value` through the out-pointer `out`, or refuse a NULL one naming `name`.
pub(crate) fn put<T>(out: *mut T, name: &str, value: T) -> Outcome {
    check_out(out, name)?;
    // SAFETY: non-NULL, and the caller's promise that it points to a `T`.
    unsafe { out.write(value) };
    Ok(())
}

/// Check an out-pointer before the work that would fill it (so a NULL one costs nothing).
pub(crate) fn check_out<T>(out: *mut T, name: &str) -> Outcome {
    if out.is_null() {
        return Err(Failure::argument(format!(
            "{name}: expected a pointer to write to, found NULL"
        )));
    }
    Ok(())
}

/// A UTF-8 word or path, or a refusal naming `name`.
pub(crate) fn text<'a>(p: *const c_char, name: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(Failure::argument(format!("{name}: expected a string, found NULL")));
    }
    // SAFETY: non-NULL, and the caller's promise of a NUL-terminated string.
    unsafe { CStr::from_ptr(p) }.to_str().map_err(|e| {
        Failure::argument(format!(
            "{name}: expected UTF-8 text, found an invalid byte at {}",
            e.valid_up_to()
        ))
    })
}

/// `n` items at `p` (NULL allowed when `n` is 0), or a refusal naming `name`.
pub(crate) fn items<'a, T>(p: *const T, n: usize, name: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Failure::argument(format!("{name}: expected {n} items, found NULL")));
    }
    // SAFETY: non-NULL, and the caller's promise of `n` items there.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// `n` writable items at `p` (NULL allowed when `n` is 0), or a refusal naming `name`.
pub(crate) fn items_mut<'a, T>(p: *mut T, n: usize, name: &str) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(Failure::argument(format!(
            "{name}: expected room for {n} items, found NULL"
        )));
    }
    // SAFETY: non-NULL, and the caller's promise of `n` writable items there.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A buffer that must hold exactly `expected` items.
pub(crate) fn exactly(name: &str, expected: usize, found: usize, what: &str) -> Outcome {
    if expected == found {
        Ok(())
    } else {
        Err(Failure::argument(format!(
            "{name}: expected {expected} items ({what}), found a length of {found}"
        )))
    }
}

/// A word parsed as `T` (its own message on failure), from argument `name`.
pub(crate) fn word<T: std::str::FromStr>(p: *const c_char, name: &str) -> Result<T, Failure>
where
    T::Err: std::fmt::Display,
{
    text(p, name)?
        .parse()
        .map_err(|e: T::Err| Failure::of_argument(name, e))
}

/// Free a boxed handle made by this library (NULL is a no-op).
pub(crate) fn free<T>(p: *mut T) {
    if !p.is_null() {
        // SAFETY: the caller's promise: `p` came from `Box::into_raw` here, freed once.
        drop(unsafe { Box::from_raw(p) });
    }
}

/// The message of the last call that failed on this thread ("" when none has). The text
/// stays valid until the next failing call on this thread.
#[no_mangle]
pub extern "C" fn ac_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// The library's version, e.g. "0.1.0" (static text).
#[no_mangle]
pub extern "C" fn ac_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// What an evaluation asks for: the value at t (the later key of a jump).
pub const AC_QUERY_VALUE: i32 = 0;
/// The limit from the left (the earlier key of a jump).
pub const AC_QUERY_VALUE_LEFT: i32 = 1;
/// The derivative, value per second.
pub const AC_QUERY_DERIVATIVE: i32 = 2;
/// The derivative from the left.
pub const AC_QUERY_DERIVATIVE_LEFT: i32 = 3;

/// An `AC_QUERY_*` number as the core's query.
pub(crate) fn query(q: i32) -> Result<animcurve::Query, Failure> {
    use animcurve::Query;
    Ok(match q {
        AC_QUERY_VALUE => Query::Value,
        AC_QUERY_VALUE_LEFT => Query::ValueLeft,
        AC_QUERY_DERIVATIVE => Query::Derivative,
        AC_QUERY_DERIVATIVE_LEFT => Query::DerivativeLeft,
        other => {
            return Err(Failure::argument(format!(
                "query: expected AC_QUERY_VALUE (0), AC_QUERY_VALUE_LEFT (1), AC_QUERY_DERIVATIVE (2) or AC_QUERY_DERIVATIVE_LEFT (3), found {other}"
            )))
        }
    })
}
