//! Blending from C: layers of compiled clips over one instance (the core's
//! `CompiledMixer`): override and additive layers with weights, masks and reference
//! poses, written as one `f32` pose. The engine gives each layer its clip time (its own
//! players, its own sync), as the Python `CompiledMixer.sample` does.

use std::sync::Arc;

use animcurve::clip::mixer::Blend;
use animcurve::compiled::CompiledInstance;
use animcurve::compiled_mixer::CompiledMixer;

use crate::clip::ac_compiled;
use crate::{ac_status, check_out, exactly, free, guard, handle, handle_mut, items, items_mut, put, word, Failure};

/// Layers of compiled clips with one pose layout (its layout clip's: scalar channels,
/// then `w x y z` per rotation track) and one instance per layer. State: one thread at a
/// time.
pub struct ac_compiled_mixer {
    inner: CompiledMixer,
    instances: Vec<CompiledInstance>,
}

/// A mixer writing poses in `layout`'s columns ([`ac_compiled_columns`](crate::ac_compiled_columns)),
/// no layers yet, into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_mixer_new(
    layout: *const ac_compiled,
    out: *mut *mut ac_compiled_mixer,
) -> ac_status {
    guard(|| {
        check_out(out, "out")?;
        let inner = CompiledMixer::new(&handle(layout, "layout")?.tables);
        put(
            out,
            "out",
            Box::into_raw(Box::new(ac_compiled_mixer {
                inner,
                instances: Vec::new(),
            })),
        )
    })
}

/// Free a mixer (NULL is a no-op); its layers' clips stay the caller's.
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_mixer_free(mixer: *mut ac_compiled_mixer) {
    free(mixer)
}

/// Put `clip` on top at weight 1, blending by word ("override" or "additive"); its layer
/// index into `*index_out` (may be NULL). A clip of another pose layout is refused.
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_mixer_add_layer(
    mixer: *mut ac_compiled_mixer,
    clip: *const ac_compiled,
    blend: *const std::ffi::c_char,
    index_out: *mut usize,
) -> ac_status {
    guard(|| {
        let blend: Blend = word(blend, "blend")?;
        let tables = Arc::clone(&handle(clip, "clip")?.tables);
        let m = handle_mut(mixer, "mixer")?;
        let i = m
            .inner
            .add_layer(tables, blend)
            .map_err(|e| Failure::of_argument("clip", e))?;
        m.instances = m.inner.instances();
        if !index_out.is_null() {
            put(index_out, "index_out", i)?;
        }
        Ok(())
    })
}

/// The number of layers into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_mixer_layer_count(mixer: *const ac_compiled_mixer, out: *mut usize) -> ac_status {
    guard(|| put(out, "out", handle(mixer, "mixer")?.inner.len()))
}

/// Layer `layer`'s weight, 0 to 1.
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_mixer_set_weight(
    mixer: *mut ac_compiled_mixer,
    layer: usize,
    weight: f64,
) -> ac_status {
    guard(|| {
        handle_mut(mixer, "mixer")?
            .inner
            .set_weight(layer, weight)
            .map_err(|e| Failure::of_argument("weight", e))
    })
}

/// Layer `layer`'s mask: a factor (0 to 1) on its weight per scalar channel
/// (`n_channels` of them) and per rotation track (`n_rotations`), the layout's counts.
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_mixer_set_mask(
    mixer: *mut ac_compiled_mixer,
    layer: usize,
    channels: *const f64,
    n_channels: usize,
    rotations: *const f64,
    n_rotations: usize,
) -> ac_status {
    guard(|| {
        let channels = items(channels, n_channels, "channels")?;
        let rotations = items(rotations, n_rotations, "rotations")?;
        handle_mut(mixer, "mixer")?
            .inner
            .set_mask(layer, channels, rotations)
            .map_err(|e| Failure::of_argument("mask", e))
    })
}

/// An additive layer's reference pose: its own clip at clip time `t` (the range start
/// until set).
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_mixer_set_reference_time(
    mixer: *mut ac_compiled_mixer,
    layer: usize,
    t: f64,
) -> ac_status {
    guard(|| {
        handle_mut(mixer, "mixer")?
            .inner
            .set_reference_time(layer, t)
            .map_err(|e| Failure::of_argument("t", e))
    })
}

/// The blended pose with layer `k` at clip time `times[k]` (`n_times` must be the layer
/// count) into `pose` (`n` must be the layout's columns).
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_mixer_pose(
    mixer: *mut ac_compiled_mixer,
    times: *const f64,
    n_times: usize,
    pose: *mut f32,
    n: usize,
) -> ac_status {
    guard(|| {
        let m = handle_mut(mixer, "mixer")?;
        exactly("n_times", m.inner.len(), n_times, "the mixer's layers")?;
        exactly("n", m.inner.columns(), n, "the layout's columns")?;
        let times = items(times, n_times, "times")?;
        let pose = items_mut(pose, n, "pose")?;
        m.inner
            .pose_at(times, &mut m.instances, pose)
            .map_err(|e| Failure::argument(e.to_string()))
    })
}
