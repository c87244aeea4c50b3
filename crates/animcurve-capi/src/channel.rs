//! Channels from C: build and edit keyframe channels, read their keys, evaluate them (at
//! one time, over an array, or with a cursor for sequential play).

use std::ffi::{c_char, CString};
use std::sync::OnceLock;

use animcurve::{AnyChannel, Channel, Cursor, Extrapolation, Key, TangentRule};

use crate::{ac_status, check_out, free, guard, handle, handle_mut, items, items_mut, put, query, word, Failure};

/// A channel: a keyframe channel (editable), or a raw, expression or compressed channel
/// taken from a clip (evaluated only).
pub struct ac_channel {
    pub(crate) inner: AnyChannel,
}

impl ac_channel {
    fn keyframe_mut(&mut self) -> Result<&mut Channel, Failure> {
        self.inner
            .keyframe_mut()
            .map_err(|e| Failure::of_argument("channel", e))
    }

    fn keyframe(&self) -> Result<&Channel, Failure> {
        self.inner.keyframe().map_err(|e| Failure::of_argument("channel", e))
    }
}

/// Apply `change` to the keyframe channel behind `channel`; its refusals as
/// [`Failure::edit`] (the channel unchanged).
fn edit<T>(
    channel: *mut ac_channel,
    change: impl FnOnce(&mut Channel) -> Result<T, animcurve::ChannelError>,
) -> Result<T, Failure> {
    change(handle_mut(channel, "channel")?.keyframe_mut()?).map_err(Failure::edit)
}

/// A cursor: what a channel remembers between sequential evaluations (the span it was
/// in), so steady play does not search. One cursor per channel and thread.
pub struct ac_cursor {
    inner: Cursor,
}

/// Which side of a key a handle is on.
pub const AC_SIDE_IN: i32 = 0;
/// The outgoing side.
pub const AC_SIDE_OUT: i32 = 1;

/// One key as the channel holds it.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ac_key {
    /// Seconds.
    pub time: f64,
    /// The value at `time`.
    pub value: f64,
    /// Incoming and outgoing slopes (value per second), as the rules made them.
    pub tangent_in: f64,
    pub tangent_out: f64,
    /// The handles' lengths in seconds, where `has_weight_in` / `has_weight_out` is 1
    /// (else the Hermite's third of the span, and the field is 0).
    pub weight_in: f64,
    pub weight_out: f64,
    pub has_weight_in: i32,
    pub has_weight_out: i32,
    /// The rules' words ("smooth", "flat", "fixed", "auto_ease"...): static text.
    pub rule_in: *const c_char,
    pub rule_out: *const c_char,
}

/// A rule's word as static C text.
fn rule_word(rule: TangentRule) -> *const c_char {
    static WORDS: OnceLock<Vec<CString>> = OnceLock::new();
    let words = WORDS.get_or_init(|| {
        TangentRule::ALL
            .iter()
            .map(|r| CString::new(r.name()).expect("rule words have no NUL"))
            .collect()
    });
    let i = TangentRule::ALL
        .iter()
        .position(|&r| r == rule)
        .expect("every rule is in ALL");
    words[i].as_ptr()
}

/// A new keyframe channel with no keys (constant extrapolation both ways, OpenUSD's
/// `keep_ratio` anti-regression), into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_new(out: *mut *mut ac_channel) -> ac_status {
    guard(|| {
        put(
            out,
            "out",
            Box::into_raw(Box::new(ac_channel {
                inner: AnyChannel::Keyframe(Channel::new()),
            })),
        )
    })
}

/// A copy of `channel` into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_clone(channel: *const ac_channel, out: *mut *mut ac_channel) -> ac_status {
    guard(|| {
        let inner = handle(channel, "channel")?.inner.clone();
        put(out, "out", Box::into_raw(Box::new(ac_channel { inner })))
    })
}

/// Free a channel (NULL is a no-op).
#[no_mangle]
pub unsafe extern "C" fn ac_channel_free(channel: *mut ac_channel) {
    free(channel)
}

/// Insert a key with `smooth` rules in time order; its index into `*index_out` (which may
/// be NULL). A key at an existing key's time makes a jump; a third is refused.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_insert_key(
    channel: *mut ac_channel,
    time: f64,
    value: f64,
    index_out: *mut usize,
) -> ac_status {
    guard(|| {
        let i = edit(channel, |ch| ch.insert_key(Key::new(time, value)))?;
        if !index_out.is_null() {
            put(index_out, "index_out", i)?;
        }
        Ok(())
    })
}

/// Remove key `index`.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_remove_key(channel: *mut ac_channel, index: usize) -> ac_status {
    guard(|| edit(channel, |ch| ch.remove_key(index)).map(drop))
}

/// Move key `index` to `time`, re-sorting; its new index into `*index_out` (may be NULL).
#[no_mangle]
pub unsafe extern "C" fn ac_channel_move_key(
    channel: *mut ac_channel,
    index: usize,
    time: f64,
    index_out: *mut usize,
) -> ac_status {
    guard(|| {
        let i = edit(channel, |ch| ch.move_key(index, time))?;
        if !index_out.is_null() {
            put(index_out, "index_out", i)?;
        }
        Ok(())
    })
}

/// Change key `index`'s value.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_set_value(channel: *mut ac_channel, index: usize, value: f64) -> ac_status {
    guard(|| edit(channel, |ch| ch.set_value(index, value)))
}

/// Change key `index`'s rules, by word: "flat", "linear", "smooth", "step" (outgoing
/// only), "clamped", "mean", "auto_ease", "continuous", "plateau", "blender_auto",
/// "blender_auto_clamped" (see docs/semantics.md).
#[no_mangle]
pub unsafe extern "C" fn ac_channel_set_rules(
    channel: *mut ac_channel,
    index: usize,
    rule_in: *const c_char,
    rule_out: *const c_char,
) -> ac_status {
    guard(|| {
        let (a, b): (TangentRule, TangentRule) = (word(rule_in, "rule_in")?, word(rule_out, "rule_out")?);
        edit(channel, |ch| ch.set_rules(index, a, b))
    })
}

/// Set key `index`'s slopes (value per second); its rules become `fixed`.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_set_tangents(
    channel: *mut ac_channel,
    index: usize,
    tangent_in: f64,
    tangent_out: f64,
) -> ac_status {
    guard(|| edit(channel, |ch| ch.set_tangents(index, tangent_in, tangent_out)))
}

/// Set one side (`AC_SIDE_IN` or `AC_SIDE_OUT`) of key `index` as an animator's handle:
/// a `fixed` slope and, where `weight` is not NULL, a length in seconds (a weighted
/// Bezier side); NULL is the Hermite's third of the span. The channel's anti-regression
/// mode then fixes a length that would fold the curve back.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_set_handle(
    channel: *mut ac_channel,
    index: usize,
    side: i32,
    slope: f64,
    weight: *const f64,
) -> ac_status {
    guard(|| {
        let incoming = match side {
            AC_SIDE_IN => true,
            AC_SIDE_OUT => false,
            other => {
                return Err(Failure::argument(format!(
                    "side: expected AC_SIDE_IN (0) or AC_SIDE_OUT (1), found {other}"
                )))
            }
        };
        // SAFETY: NULL or the caller's one number.
        let weight = unsafe { weight.as_ref() }.copied();
        edit(channel, |ch| ch.set_handle(index, incoming, slope, weight))
    })
}

/// Set the extrapolation before the first key and after the last, by word: "constant",
/// "linear", "cycle", "cycle_offset", "bounce".
#[no_mangle]
pub unsafe extern "C" fn ac_channel_set_extrapolation(
    channel: *mut ac_channel,
    before: *const c_char,
    after: *const c_char,
) -> ac_status {
    guard(|| {
        let (b, a): (Extrapolation, Extrapolation) = (word(before, "before")?, word(after, "after")?);
        handle_mut(channel, "channel")?.keyframe_mut()?.set_extrapolation(b, a);
        Ok(())
    })
}

/// Set the anti-regression mode, by word: "none", "contain", "keep_ratio" (the default,
/// OpenUSD's), "keep_start" (Maya's).
#[no_mangle]
pub unsafe extern "C" fn ac_channel_set_anti_regression(channel: *mut ac_channel, mode: *const c_char) -> ac_status {
    guard(|| {
        let mode = word(mode, "mode")?;
        handle_mut(channel, "channel")?
            .keyframe_mut()?
            .set_anti_regression(mode);
        Ok(())
    })
}

/// Whether rules that look at neighbours look across a cycled channel's seam (1) or not
/// (0, the default).
#[no_mangle]
pub unsafe extern "C" fn ac_channel_set_loop_tangents(channel: *mut ac_channel, on: i32) -> ac_status {
    guard(|| {
        handle_mut(channel, "channel")?
            .keyframe_mut()?
            .set_loop_tangents(on != 0);
        Ok(())
    })
}

/// The number of keys into `*out` (a keyframe channel; refused for other kinds).
#[no_mangle]
pub unsafe extern "C" fn ac_channel_key_count(channel: *const ac_channel, out: *mut usize) -> ac_status {
    guard(|| put(out, "out", handle(channel, "channel")?.keyframe()?.len()))
}

/// Key `index` into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_key(channel: *const ac_channel, index: usize, out: *mut ac_key) -> ac_status {
    guard(|| {
        let k = handle(channel, "channel")?
            .keyframe()?
            .key_at(index)
            .map_err(|e| Failure::of_argument("index", e))?;
        put(
            out,
            "out",
            ac_key {
                time: k.time,
                value: k.value,
                tangent_in: k.tangent_in,
                tangent_out: k.tangent_out,
                weight_in: k.weight_in.unwrap_or(0.0),
                weight_out: k.weight_out.unwrap_or(0.0),
                has_weight_in: k.weight_in.is_some().into(),
                has_weight_out: k.weight_out.is_some().into(),
                rule_in: rule_word(k.rule_in),
                rule_out: rule_word(k.rule_out),
            },
        )
    })
}

/// The first and last key times into `*start` and `*end` (refused for a channel with no
/// keys or no key range).
#[no_mangle]
pub unsafe extern "C" fn ac_channel_key_range(channel: *const ac_channel, start: *mut f64, end: *mut f64) -> ac_status {
    guard(|| {
        check_out(start, "start")?;
        check_out(end, "end")?;
        let (a, b) = handle(channel, "channel")?
            .inner
            .key_range()
            .ok_or_else(|| Failure::argument("channel: it has no keys, so no key range"))?;
        put(start, "start", a)?;
        put(end, "end", b)
    })
}

/// Evaluate `query` (an `AC_QUERY_*`) at time `t` into `*out`. Any time is answered
/// (extrapolation outside the keys; NaN for a NaN time); a channel with no keys is 0.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_evaluate(
    channel: *const ac_channel,
    query_kind: i32,
    t: f64,
    out: *mut f64,
) -> ac_status {
    guard(|| {
        let q = query(query_kind)?;
        let ch = handle(channel, "channel")?;
        put(out, "out", ch.inner.sample_once(t, q))
    })
}

/// Evaluate `query` at `n` times into `out` (room for `n`): the batch path, fastest for
/// times in order (frames of play), any order accepted.
#[no_mangle]
pub unsafe extern "C" fn ac_channel_evaluate_many(
    channel: *const ac_channel,
    query_kind: i32,
    times: *const f64,
    n: usize,
    out: *mut f64,
) -> ac_status {
    guard(|| {
        let q = query(query_kind)?;
        let ch = handle(channel, "channel")?;
        let (ts, out) = (items(times, n, "times")?, items_mut(out, n, "out")?);
        ch.inner.sample_many(ts, q, out, &mut Cursor::default());
        Ok(())
    })
}

/// A new cursor into `*out`, for [`ac_channel_sample`].
#[no_mangle]
pub unsafe extern "C" fn ac_cursor_new(out: *mut *mut ac_cursor) -> ac_status {
    guard(|| {
        put(
            out,
            "out",
            Box::into_raw(Box::new(ac_cursor {
                inner: Cursor::default(),
            })),
        )
    })
}

/// Free a cursor (NULL is a no-op).
#[no_mangle]
pub unsafe extern "C" fn ac_cursor_free(cursor: *mut ac_cursor) {
    free(cursor)
}

/// Evaluate `query` at `t` into `*out`, remembering where in `cursor`: one call a frame
/// in steady play costs a few nanoseconds. The same numbers as [`ac_channel_evaluate`]
/// whatever the cursor holds (a cursor used on another channel is only slower).
#[no_mangle]
pub unsafe extern "C" fn ac_channel_sample(
    channel: *const ac_channel,
    cursor: *mut ac_cursor,
    query_kind: i32,
    t: f64,
    out: *mut f64,
) -> ac_status {
    guard(|| {
        let q = query(query_kind)?;
        let ch = handle(channel, "channel")?;
        let cursor = handle_mut(cursor, "cursor")?;
        put(out, "out", ch.inner.sample(t, q, &mut cursor.inner))
    })
}
