//! Players from C: one instance of a shared clip with its own time, speed and play mode;
//! its pose, the markers a step crosses, and the root's motion.

use std::ffi::{c_char, c_void, CString};

use animcurve::{PlayMode, Player, Pose, RootMotion};

use crate::clip::{ac_clip, write_pose};
use crate::{ac_status, c_text, check_out, free, guard, handle, handle_mut, items, items_mut, put, word, Failure};

/// One instance playing a clip (the clip is shared, not copied; freeing the clip's
/// handle leaves the player valid).
pub struct ac_player {
    inner: Player,
    pose: Pose,
    marker_names: Vec<CString>,
}

/// Called once per marker a step crosses, in order: the marker's name (valid during the
/// call), its clip time and the player position where play crossed it; `user` is the
/// caller's pointer, passed through.
pub type ac_event_fn = Option<extern "C" fn(user: *mut c_void, name: *const c_char, time: f64, position: f64)>;

/// A player of `clip` at its start into `*out`, with `speed` (clip seconds per second;
/// negative plays backwards) and a play mode by word: "once", "loop", "pingpong".
#[no_mangle]
pub unsafe extern "C" fn ac_player_new(
    clip: *const ac_clip,
    speed: f64,
    mode: *const c_char,
    out: *mut *mut ac_player,
) -> ac_status {
    guard(|| {
        check_out(out, "out")?;
        let mode: PlayMode = word(mode, "mode")?;
        let speed = animcurve::finite_speed(speed).map_err(|e| Failure::of_argument("speed", e))?;
        let clip = handle(clip, "clip")?.inner.clone();
        let marker_names = clip.markers().iter().map(|m| c_text(&m.name)).collect();
        let pose = Pose::for_clip(&clip);
        let inner = Player::new(clip).with_speed(speed).with_mode(mode);
        put(
            out,
            "out",
            Box::into_raw(Box::new(ac_player {
                inner,
                pose,
                marker_names,
            })),
        )
    })
}

/// Free a player (NULL is a no-op).
#[no_mangle]
pub unsafe extern "C" fn ac_player_free(player: *mut ac_player) {
    free(player)
}

/// Move forward by `dt` seconds of wall time (times the speed).
#[no_mangle]
pub unsafe extern "C" fn ac_player_advance(player: *mut ac_player, dt: f64) -> ac_status {
    guard(|| {
        handle_mut(player, "player")?.inner.advance(dt);
        Ok(())
    })
}

/// Jump to `position` (clip seconds, before the play mode maps it).
#[no_mangle]
pub unsafe extern "C" fn ac_player_seek(player: *mut ac_player, position: f64) -> ac_status {
    guard(|| {
        handle_mut(player, "player")?.inner.seek(position);
        Ok(())
    })
}

/// The clip time shown now (the position mapped by the play mode) into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_player_clip_time(player: *const ac_player, out: *mut f64) -> ac_status {
    guard(|| put(out, "out", handle(player, "player")?.inner.clip_time()))
}

/// The pose now, as [`ac_clip_evaluate`](crate::ac_clip_evaluate) writes one (the player
/// keeps a cursor per channel: steady play does not search).
#[no_mangle]
pub unsafe extern "C" fn ac_player_pose(
    player: *mut ac_player,
    values: *mut f64,
    n_values: usize,
    rotations: *mut f64,
    n_rotations: usize,
) -> ac_status {
    guard(|| {
        let p = handle_mut(player, "player")?;
        p.inner.evaluate(&mut p.pose);
        write_pose(&p.pose, values, n_values, rotations, n_rotations)
    })
}

/// Move by `dt` and call `each` (may be NULL) for every marker crossed, in order: each
/// once, across loop wraps, ping-pong turns and backwards play. How many into
/// `*count_out` (may be NULL). A step crossing more than a million is refused and the
/// player does not move.
#[no_mangle]
pub unsafe extern "C" fn ac_player_advance_with_events(
    player: *mut ac_player,
    dt: f64,
    each: ac_event_fn,
    user: *mut c_void,
    count_out: *mut usize,
) -> ac_status {
    guard(|| {
        let p = handle_mut(player, "player")?;
        // Collected first and reported after the move: a callback that reads the player
        // sees it where the step left it.
        let mut events = Vec::new();
        p.inner
            .advance_with_events(dt, animcurve::limits::MAX_EVENTS_PER_STEP, |e| events.push(e))
            .map_err(|e| Failure::of_argument("dt", e))?;
        if let Some(each) = each {
            for e in &events {
                each(user, p.marker_names[e.marker].as_ptr(), e.time, e.position);
            }
        }
        if !count_out.is_null() {
            put(count_out, "count_out", events.len())?;
        }
        Ok(())
    })
}

/// Move by `dt` and write how far the root moved into `delta` (4 numbers: the change of
/// the x, y and z translation channels and of the heading channel). `channels` holds 4
/// channel indices in that order, -1 for one the root does not have. A loop adds the
/// range's net change once per wrap, so a walk cycle keeps walking.
#[no_mangle]
pub unsafe extern "C" fn ac_player_advance_with_root(
    player: *mut ac_player,
    dt: f64,
    channels: *const i64,
    delta: *mut f64,
) -> ac_status {
    guard(|| {
        let p = handle_mut(player, "player")?;
        let channels = items(channels, 4, "channels")?;
        let delta = items_mut(delta, 4, "delta")?;
        let count = p.inner.clip().len();
        let mut index = [None; 4];
        for (slot, &c) in index.iter_mut().zip(channels) {
            *slot = match c {
                -1 => None,
                c if c >= 0 && (c as u64) < count as u64 => Some(c as usize),
                c => {
                    return Err(Failure::argument(format!(
                        "channels: expected channel indices below {count} or -1, found {c}"
                    )))
                }
            };
        }
        let root = RootMotion {
            translation: [index[0], index[1], index[2]],
            heading: index[3],
        };
        let d = p.inner.advance_with_root(dt, &root);
        delta.copy_from_slice(&[d.translation[0], d.translation[1], d.translation[2], d.heading]);
        Ok(())
    })
}
