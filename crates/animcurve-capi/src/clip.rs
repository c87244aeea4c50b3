//! Clips from C: load any file animcurve reads, name and evaluate its channels and
//! rotation tracks, and compile it into the read-only playback form.

use std::ffi::{c_char, CString};
use std::path::Path;
use std::sync::Arc;

use animcurve::compiled::{CompiledClip, CompiledInstance};
use animcurve::lookup::IndexBeyond;
use animcurve::{Clip, Playback, Pose};
use animcurve_io::gltf::ExternalBuffers;
use animcurve_io::registry;

use crate::channel::ac_channel;
use crate::{
    ac_status, c_text, check_out, exactly, free, guard, handle, handle_mut, items, items_mut, put, text, Failure,
    Outcome,
};

/// A clip: named scalar channels and rotation tracks over a time range. Read only, so
/// one clip may be evaluated by many threads and shared by many players.
pub struct ac_clip {
    pub(crate) inner: Arc<Clip>,
    names: Vec<CString>,
    rotation_names: Vec<CString>,
    marker_names: Vec<CString>,
}

impl ac_clip {
    fn new(clip: Clip) -> ac_clip {
        let c = |names: &[String]| -> Vec<CString> { names.iter().map(|n| c_text(n)).collect() };
        ac_clip {
            names: c(clip.names()),
            rotation_names: c(clip.rotation_names()),
            marker_names: clip.markers().iter().map(|m| c_text(&m.name)).collect(),
            inner: Arc::new(clip),
        }
    }
}

/// A clip's compiled playback form (`f32` values, OpenUSD-exact spans kept within
/// 1e-5) with one playing instance's context. The tables are shared by
/// [`ac_compiled_instance`]'s copies; each handle is one thread's at a time.
pub struct ac_compiled {
    pub(crate) tables: Arc<CompiledClip>,
    context: CompiledInstance,
}

fn boxed_clip(out: *mut *mut ac_clip, clip: Clip) -> Outcome {
    put(out, "out", Box::into_raw(Box::new(ac_clip::new(clip))))
}

/// Read the file at `path` (UTF-8) as a clip into `*out`: `.anim`, BVH, `.acz`, glTF
/// (`.gltf` with its buffers beside it, or `.glb`: its first animation), `.usda` or a
/// `.csv` table (a `time` column first), known by content, not by name. `walk.glb#Run` (a name) or `walk.glb#2` (an index) picks
/// another of a glTF's animations, when no file has that whole name (as the command line
/// reads clip paths).
#[no_mangle]
pub unsafe extern "C" fn ac_clip_load(path: *const c_char, out: *mut *mut ac_clip) -> ac_status {
    guard(|| {
        check_out(out, "out")?;
        let path = Path::new(text(path, "path")?);
        boxed_clip(out, registry::load_clip(path).map_err(Failure::format)?)
    })
}

/// Read a file's `len` bytes at `bytes` as a clip into `*out`; `name` (UTF-8) only names
/// it in messages. A `.gltf` whose buffers are separate files needs [`ac_clip_load`] or
/// [`ac_clip_from_gltf`].
#[no_mangle]
pub unsafe extern "C" fn ac_clip_from_bytes(
    name: *const c_char,
    bytes: *const u8,
    len: usize,
    out: *mut *mut ac_clip,
) -> ac_status {
    guard(|| {
        check_out(out, "out")?;
        let name = text(name, "name")?;
        let loaded = registry::parse(name, items(bytes, len, "bytes")?).map_err(Failure::format)?;
        boxed_clip(out, loaded.to_clip(name).map_err(Failure::format)?)
    })
}

/// Read a glTF from memory (an engine's own file system): its `len` bytes at `bytes`,
/// the animation named `animation` (or its index, as `"2"`; NULL: the first), and a
/// `.gltf`'s separate buffer files as `buffer_count` URIs `uris` (as the `.gltf` names
/// them) with their bytes `buffers` and lengths `buffer_lens`. `name` only names the file
/// in messages.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ac_clip_from_gltf(
    name: *const c_char,
    bytes: *const u8,
    len: usize,
    animation: *const c_char,
    buffer_count: usize,
    uris: *const *const c_char,
    buffers: *const *const u8,
    buffer_lens: *const usize,
    out: *mut *mut ac_clip,
) -> ac_status {
    guard(|| {
        check_out(out, "out")?;
        let name = text(name, "name")?;
        let animation = if animation.is_null() {
            None
        } else {
            Some(text(animation, "animation")?)
        };
        let uris = items(uris, buffer_count, "uris")?;
        let (buffers, lens) = (
            items(buffers, buffer_count, "buffers")?,
            items(buffer_lens, buffer_count, "buffer_lens")?,
        );
        let mut given = Vec::with_capacity(buffer_count);
        for (i, ((&uri, &data), &n)) in uris.iter().zip(buffers).zip(lens).enumerate() {
            let uri = text(uri, &format!("uris[{i}]"))?;
            given.push((uri.to_string(), items(data, n, &format!("buffers[{i}]"))?.to_vec()));
        }
        let bytes = items(bytes, len, "bytes")?;
        let file =
            animcurve_io::gltf::parse_with(name, bytes, ExternalBuffers::Given(&given)).map_err(Failure::format)?;
        let clip = registry::Loaded::Gltf(file)
            .clip_named(name, animation)
            .map_err(Failure::format)?;
        boxed_clip(out, clip)
    })
}

/// The names of the animations in a glTF's `len` bytes at `bytes` (`name` names the file in
/// messages): read from the document alone (no buffers needed).
fn animation_names(name: *const c_char, bytes: *const u8, len: usize) -> Result<Vec<String>, Failure> {
    let name = text(name, "name")?;
    animcurve_io::gltf::animation_names(name, items(bytes, len, "bytes")?).map_err(Failure::format)
}

/// The number of animations in a glTF's `len` bytes at `bytes` into `*out` (`name` only
/// names the file in messages); any other file is refused.
#[no_mangle]
pub unsafe extern "C" fn ac_gltf_animation_count(
    name: *const c_char,
    bytes: *const u8,
    len: usize,
    out: *mut usize,
) -> ac_status {
    guard(|| {
        check_out(out, "out")?;
        put(out, "out", animation_names(name, bytes, len)?.len())
    })
}

/// Animation `index`'s name in a glTF's bytes (what `#name` and [`ac_clip_from_gltf`]'s
/// `animation` pick; an unnamed one is `animation<index>`), as `snprintf` writes text:
/// at most `buf_len - 1` bytes of UTF-8 (cut between characters) and a NUL into `buf`
/// (NULL allowed when `buf_len` is 0), and the name's whole length in bytes, without the
/// NUL, into `*needed` (unless NULL): a `needed` of `buf_len` or more means it was cut.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ac_gltf_animation_name(
    name: *const c_char,
    bytes: *const u8,
    len: usize,
    index: usize,
    buf: *mut c_char,
    buf_len: usize,
    needed: *mut usize,
) -> ac_status {
    guard(|| {
        let room = items_mut(buf, buf_len, "buf")?;
        let names = animation_names(name, bytes, len)?;
        let found = IndexBeyond::at(&names, index, "animation").map_err(|e| Failure::of_argument("index", e))?;
        if let Some(last) = buf_len.checked_sub(1) {
            // Cut at a character's boundary: what is written is whole UTF-8.
            let mut kept = found.len().min(last);
            while !found.is_char_boundary(kept) {
                kept -= 1;
            }
            for (to, &from) in room.iter_mut().zip(&found.as_bytes()[..kept]) {
                *to = from as c_char;
            }
            room[kept] = 0;
        }
        if !needed.is_null() {
            put(needed, "needed", found.len())?;
        }
        Ok(())
    })
}

/// Free a clip (NULL is a no-op). Players and compiled forms made from it keep what they
/// need: they stay valid.
#[no_mangle]
pub unsafe extern "C" fn ac_clip_free(clip: *mut ac_clip) {
    free(clip)
}

/// The number of scalar channels into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_clip_channel_count(clip: *const ac_clip, out: *mut usize) -> ac_status {
    guard(|| put(out, "out", handle(clip, "clip")?.inner.len()))
}

/// The number of rotation tracks (quaternion channels) into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_clip_rotation_count(clip: *const ac_clip, out: *mut usize) -> ac_status {
    guard(|| put(out, "out", handle(clip, "clip")?.inner.rotation_count()))
}

fn name_at(names: &[CString], index: usize, what: &'static str, out: *mut *const c_char) -> Outcome {
    let name = IndexBeyond::at(names, index, what).map_err(|e| Failure::of_argument("index", e))?;
    put(out, "out", name.as_ptr())
}

/// Channel `index`'s name into `*out` (text owned by the clip, valid until its free).
#[no_mangle]
pub unsafe extern "C" fn ac_clip_channel_name(
    clip: *const ac_clip,
    index: usize,
    out: *mut *const c_char,
) -> ac_status {
    guard(|| name_at(&handle(clip, "clip")?.names, index, "channel", out))
}

/// Rotation track `index`'s name into `*out` (owned by the clip, as channel names are).
#[no_mangle]
pub unsafe extern "C" fn ac_clip_rotation_name(
    clip: *const ac_clip,
    index: usize,
    out: *mut *const c_char,
) -> ac_status {
    guard(|| name_at(&handle(clip, "clip")?.rotation_names, index, "rotation track", out))
}

/// The number of markers (named clip times, in time order) into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_clip_marker_count(clip: *const ac_clip, out: *mut usize) -> ac_status {
    guard(|| put(out, "out", handle(clip, "clip")?.inner.markers().len()))
}

/// Marker `index` (in time order): its name into `*name` (owned by the clip, as channel
/// names are) and its clip time into `*time`.
#[no_mangle]
pub unsafe extern "C" fn ac_clip_marker(
    clip: *const ac_clip,
    index: usize,
    name: *mut *const c_char,
    time: *mut f64,
) -> ac_status {
    guard(|| {
        let c = handle(clip, "clip")?;
        check_out(time, "time")?;
        let marker =
            IndexBeyond::at(c.inner.markers(), index, "marker").map_err(|e| Failure::of_argument("index", e))?;
        name_at(&c.marker_names, index, "marker", name)?;
        put(time, "time", marker.time)
    })
}

/// The index of the scalar channel named `name` into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_clip_index_of(clip: *const ac_clip, name: *const c_char, out: *mut usize) -> ac_status {
    guard(|| {
        let name = text(name, "name")?;
        let i = handle(clip, "clip")?
            .inner
            .scalar_named(name)
            .map_err(|e| Failure::of_argument("name", e))?;
        put(out, "out", i)
    })
}

/// The clip's time range into `*start` and `*end` (seconds).
#[no_mangle]
pub unsafe extern "C" fn ac_clip_range(clip: *const ac_clip, start: *mut f64, end: *mut f64) -> ac_status {
    guard(|| {
        check_out(start, "start")?;
        check_out(end, "end")?;
        let (a, b) = handle(clip, "clip")?.inner.range();
        put(start, "start", a)?;
        put(end, "end", b)
    })
}

/// A copy of scalar channel `index` into `*out` (edits to it leave the clip alone).
#[no_mangle]
pub unsafe extern "C" fn ac_clip_channel(clip: *const ac_clip, index: usize, out: *mut *mut ac_channel) -> ac_status {
    guard(|| {
        let ch = handle(clip, "clip")?
            .inner
            .channel_at(index)
            .map_err(|e| Failure::of_argument("index", e))?;
        put(out, "out", Box::into_raw(Box::new(ac_channel { inner: ch.clone() })))
    })
}

/// Write a pose's values: exactly one per scalar channel into `values` (`n_values`), and
/// `w x y z` per rotation track into `rotations` (`n_rotations` = 4 a track) unless it is
/// NULL.
pub(crate) fn write_pose(
    pose: &Pose,
    values: *mut f64,
    n_values: usize,
    rotations: *mut f64,
    n_rotations: usize,
) -> Outcome {
    exactly("n_values", pose.values.len(), n_values, "one a scalar channel")?;
    let values = items_mut(values, n_values, "values")?;
    if !rotations.is_null() {
        exactly(
            "n_rotations",
            4 * pose.rotations.len(),
            n_rotations,
            "four (w x y z) a rotation track",
        )?;
    }
    values.copy_from_slice(&pose.values);
    if !rotations.is_null() {
        let rotations = items_mut(rotations, n_rotations, "rotations")?;
        for (out, q) in rotations.chunks_exact_mut(4).zip(&pose.rotations) {
            out.copy_from_slice(&[q.w, q.x, q.y, q.z]);
        }
    }
    Ok(())
}

/// The clip at time `t`: one value per scalar channel into `values` (`n_values` must be
/// the channel count), and unless `rotations` is NULL each rotation track's unit
/// quaternion `w x y z` into it (`n_rotations` must be 4 times the track count).
#[no_mangle]
pub unsafe extern "C" fn ac_clip_evaluate(
    clip: *const ac_clip,
    t: f64,
    values: *mut f64,
    n_values: usize,
    rotations: *mut f64,
    n_rotations: usize,
) -> ac_status {
    guard(|| {
        let clip = &handle(clip, "clip")?.inner;
        let mut pose = Pose::for_clip(clip);
        clip.evaluate(t, &mut pose);
        write_pose(&pose, values, n_values, rotations, n_rotations)
    })
}

/// Compile the clip into its playback form into `*out`.
#[no_mangle]
pub unsafe extern "C" fn ac_clip_compile(clip: *const ac_clip, out: *mut *mut ac_compiled) -> ac_status {
    guard(|| {
        check_out(out, "out")?;
        let tables = Arc::new(CompiledClip::compile(&handle(clip, "clip")?.inner));
        let context = tables.instance();
        put(out, "out", Box::into_raw(Box::new(ac_compiled { tables, context })))
    })
}

/// Another instance of the same compiled clip into `*out`: shared tables, its own
/// context (one a thread, or one a character).
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_instance(compiled: *const ac_compiled, out: *mut *mut ac_compiled) -> ac_status {
    guard(|| {
        let tables = handle(compiled, "compiled")?.tables.clone();
        let context = tables.instance();
        put(out, "out", Box::into_raw(Box::new(ac_compiled { tables, context })))
    })
}

/// Free a compiled clip's handle (NULL is a no-op); the tables go with their last one.
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_free(compiled: *mut ac_compiled) {
    free(compiled)
}

/// The values in one compiled pose into `*out`: one per scalar channel, then four
/// (`w x y z`) per rotation track.
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_columns(compiled: *const ac_compiled, out: *mut usize) -> ac_status {
    guard(|| put(out, "out", handle(compiled, "compiled")?.tables.columns()))
}

/// The compiled pose at clip time `t` into `pose` (`n` must be
/// [`ac_compiled_columns`]'), moving this handle's context there.
#[no_mangle]
pub unsafe extern "C" fn ac_compiled_pose(compiled: *mut ac_compiled, t: f64, pose: *mut f32, n: usize) -> ac_status {
    guard(|| {
        let c = handle_mut(compiled, "compiled")?;
        exactly("n", c.tables.columns(), n, "the compiled clip's columns")?;
        let pose = items_mut(pose, n, "pose")?;
        c.tables
            .pose_at(t, &mut c.context, pose)
            .map_err(|e| Failure::argument(e.to_string()))
    })
}
