//! # animcurve-js
//!
//! The WebAssembly core of the `animcurve` npm package: channels (build, edit, evaluate),
//! clips (read from a file's bytes, evaluate, compile), players (loops, events, root
//! motion), blending compiled clips (`CompiledMixer`). The same Rust as the command line, so the same numbers bit for bit
//! (WebAssembly has no fused multiply-add instruction: the weighted spans' `mul_add` is
//! the exact software one, slower but equal; expression channels' `sin` and `exp` are
//! the one exception, see docs/semantics.md). Names follow JavaScript (`insertKey`,
//! `clipTime`); words (rules, modes, queries) are every front end's.
//!
//! Errors are thrown as `Error`s whose messages say where and what was expected, the
//! CLI's and Python's words.
#![warn(missing_docs)]

use std::sync::Arc;

use animcurve::compiled::{CompiledClip as RsCompiled, CompiledInstance};
use animcurve::{
    AnyChannel, Channel as RsChannel, Clip as RsClip, Cursor as RsCursor, Key as RsKey, PlayMode, Playback,
    Player as RsPlayer, Pose, Query, RootMotion,
};
use wasm_bindgen::prelude::*;

mod mixer;
pub use mixer::CompiledMixer;

fn js(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

/// A refusal of argument `name`, in the core's words.
fn argument(name: &str, e: impl std::fmt::Display) -> JsError {
    JsError::new(&format!("{name}: {e}"))
}

/// A word argument `name` parsed as `T`; a refusal names the argument.
fn word<T: std::str::FromStr>(name: &str, text: &str) -> Result<T, JsError>
where
    T::Err: std::fmt::Display,
{
    text.parse().map_err(|e: T::Err| argument(name, e))
}

fn query(q: Option<String>) -> Result<Query, JsError> {
    q.map_or(Ok(Query::Value), |q| word("query", &q))
}

/// The package's version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The files a `.gltf`'s bytes name for its buffers (as the `.gltf` spells them), to read
/// and give to [`Clip::from_gltf`]; empty for any other file.
#[wasm_bindgen(js_name = externalBufferUris)]
pub fn external_buffer_uris(bytes: &[u8]) -> Vec<String> {
    animcurve_io::gltf::external_buffer_uris(bytes)
}

/// The names of a glTF's animations, in order: what `load('walk.glb#Run')` and the last
/// argument of [`Clip::from_bytes`] pick (an unnamed one is `animation<i>`). Read from the
/// document alone (no buffer files needed); any other file is refused. `name` only names
/// the file in messages.
#[wasm_bindgen(js_name = animationNames)]
pub fn animation_names(name: &str, bytes: &[u8]) -> Result<Vec<String>, JsError> {
    animcurve_io::gltf::animation_names(name, bytes).map_err(js)
}

// Keys and markers are plain objects (they print as their fields in Node and the
// console), typed for TypeScript here.
#[wasm_bindgen(typescript_custom_section)]
const PLAIN_TYPES: &str = r#"
/** One key as its channel holds it: slopes in value per second, handle lengths in seconds (absent: the Hermite's third), the rules' words. */
export interface Key { time: number; value: number; tangentIn: number; tangentOut: number; weightIn?: number; weightOut?: number; ruleIn: string; ruleOut: string; }
/** A marker: its name and clip time; for a crossing, the player position where play crossed it. */
export interface Marker { name: string; time: number; position: number; }
"#;

/// A plain JavaScript object with these fields.
fn object(fields: &[(&str, JsValue)]) -> JsValue {
    let o = js_sys::Object::new();
    for (name, value) in fields {
        js_sys::Reflect::set(&o, &JsValue::from_str(name), value).expect("a new object takes any field");
    }
    o.into()
}

fn marker(name: &str, time: f64, position: f64) -> JsValue {
    object(&[
        ("name", name.into()),
        ("time", time.into()),
        ("position", position.into()),
    ])
}

/// What a channel remembers between evaluations in time order, so steady play does not
/// search. One per channel; any cursor gives the same numbers on any channel.
#[wasm_bindgen]
#[derive(Default)]
pub struct Cursor {
    inner: RsCursor,
}

#[wasm_bindgen]
impl Cursor {
    /// A cursor that remembers nothing yet.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Cursor {
        Cursor::default()
    }
}

/// A channel: keys with tangent rules (editable), or a raw, expression or compressed
/// channel taken from a clip.
#[wasm_bindgen]
pub struct Channel {
    inner: AnyChannel,
}

impl Channel {
    fn keyframe_mut(&mut self) -> Result<&mut RsChannel, JsError> {
        self.inner.keyframe_mut().map_err(js)
    }

    fn keyframe(&self) -> Result<&RsChannel, JsError> {
        self.inner.keyframe().map_err(js)
    }
}

#[wasm_bindgen]
impl Channel {
    /// A keyframe channel with no keys (constant extrapolation, `keep_ratio` anti-regression).
    #[wasm_bindgen(constructor)]
    pub fn new() -> Channel {
        Channel {
            inner: AnyChannel::Keyframe(RsChannel::new()),
        }
    }

    /// "keyframe", "raw", "expression" or "compressed".
    #[wasm_bindgen(getter)]
    pub fn kind(&self) -> String {
        self.inner.kind().to_string()
    }

    /// Insert a key with `smooth` rules in time order; returns its index.
    #[wasm_bindgen(js_name = insertKey)]
    pub fn insert_key(&mut self, time: f64, value: f64) -> Result<usize, JsError> {
        self.keyframe_mut()?.insert_key(RsKey::new(time, value)).map_err(js)
    }

    /// Remove key `index`.
    #[wasm_bindgen(js_name = removeKey)]
    pub fn remove_key(&mut self, index: usize) -> Result<(), JsError> {
        self.keyframe_mut()?.remove_key(index).map(drop).map_err(js)
    }

    /// Move key `index` to `time`, re-sorting; returns its new index.
    #[wasm_bindgen(js_name = moveKey)]
    pub fn move_key(&mut self, index: usize, time: f64) -> Result<usize, JsError> {
        self.keyframe_mut()?.move_key(index, time).map_err(js)
    }

    /// Change key `index`'s value.
    #[wasm_bindgen(js_name = setValue)]
    pub fn set_value(&mut self, index: usize, value: f64) -> Result<(), JsError> {
        self.keyframe_mut()?.set_value(index, value).map_err(js)
    }

    /// Change key `index`'s rules by word ("flat", "linear", "smooth", "step", "clamped",
    /// "mean", "auto_ease", "continuous", "plateau", "blender_auto", "blender_auto_clamped").
    #[wasm_bindgen(js_name = setRules)]
    pub fn set_rules(&mut self, index: usize, rule_in: &str, rule_out: &str) -> Result<(), JsError> {
        let (a, b) = (word("ruleIn", rule_in)?, word("ruleOut", rule_out)?);
        self.keyframe_mut()?.set_rules(index, a, b).map_err(js)
    }

    /// Set key `index`'s slopes (value per second); its rules become `fixed`.
    #[wasm_bindgen(js_name = setTangents)]
    pub fn set_tangents(&mut self, index: usize, tangent_in: f64, tangent_out: f64) -> Result<(), JsError> {
        self.keyframe_mut()?
            .set_tangents(index, tangent_in, tangent_out)
            .map_err(js)
    }

    /// Set one side ("in" or "out") of key `index` as an animator's handle: a `fixed`
    /// slope and a length in seconds (a weighted Bezier side), or no length (undefined:
    /// the Hermite's third). The anti-regression mode fixes a length that would fold the
    /// curve back.
    #[wasm_bindgen(js_name = setHandle)]
    pub fn set_handle(&mut self, index: usize, side: &str, slope: f64, weight: Option<f64>) -> Result<(), JsError> {
        let incoming = match side {
            "in" => true,
            "out" => false,
            other => {
                return Err(JsError::new(&format!(
                    "side: expected \"in\" or \"out\", found '{other}'"
                )))
            }
        };
        self.keyframe_mut()?
            .set_handle(index, incoming, slope, weight)
            .map_err(js)
    }

    /// Set the extrapolation before the first key and after the last ("constant",
    /// "linear", "cycle", "cycle_offset", "bounce").
    #[wasm_bindgen(js_name = setExtrapolation)]
    pub fn set_extrapolation(&mut self, before: &str, after: &str) -> Result<(), JsError> {
        let (b, a) = (word("before", before)?, word("after", after)?);
        self.keyframe_mut()?.set_extrapolation(b, a);
        Ok(())
    }

    /// Set the anti-regression mode ("none", "contain", "keep_ratio", "keep_start").
    #[wasm_bindgen(js_name = setAntiRegression)]
    pub fn set_anti_regression(&mut self, mode: &str) -> Result<(), JsError> {
        let mode = word("mode", mode)?;
        self.keyframe_mut()?.set_anti_regression(mode);
        Ok(())
    }

    /// Whether rules that look at neighbours look across a cycled channel's seam.
    #[wasm_bindgen(js_name = setLoopTangents)]
    pub fn set_loop_tangents(&mut self, on: bool) -> Result<(), JsError> {
        self.keyframe_mut()?.set_loop_tangents(on);
        Ok(())
    }

    /// The number of keys.
    #[wasm_bindgen(getter, js_name = keyCount)]
    pub fn key_count(&self) -> Result<usize, JsError> {
        Ok(self.keyframe()?.len())
    }

    /// Key `index`.
    #[wasm_bindgen(unchecked_return_type = "Key")]
    pub fn key(&self, index: usize) -> Result<JsValue, JsError> {
        let k = self.keyframe()?.key_at(index).map_err(|e| argument("index", e))?;
        let length = |w: Option<f64>| w.map_or(JsValue::UNDEFINED, JsValue::from);
        Ok(object(&[
            ("time", k.time.into()),
            ("value", k.value.into()),
            ("tangentIn", k.tangent_in.into()),
            ("tangentOut", k.tangent_out.into()),
            ("weightIn", length(k.weight_in)),
            ("weightOut", length(k.weight_out)),
            ("ruleIn", k.rule_in.name().into()),
            ("ruleOut", k.rule_out.name().into()),
        ]))
    }

    /// `[first, last]` key times, or undefined for a channel with no keys.
    #[wasm_bindgen(getter, js_name = keyRange)]
    pub fn key_range(&self) -> Option<Vec<f64>> {
        self.inner.key_range().map(|(a, b)| vec![a, b])
    }

    /// The value at time `t`: any time, extrapolated outside the keys (NaN for NaN).
    /// (Each query is a method of its own, not a word, and none throws: a call that may
    /// throw returns its result through an array JavaScript allocates, which was most of
    /// a call's cost.)
    pub fn evaluate(&self, t: f64) -> f64 {
        self.inner.sample_once(t, Query::Value)
    }

    /// The limit from the left at `t` (the earlier key of a jump).
    #[wasm_bindgen(js_name = evaluateLeft)]
    pub fn evaluate_left(&self, t: f64) -> f64 {
        self.inner.sample_once(t, Query::ValueLeft)
    }

    /// The derivative at `t`, value per second.
    pub fn derivative(&self, t: f64) -> f64 {
        self.inner.sample_once(t, Query::Derivative)
    }

    /// The derivative from the left at `t`.
    #[wasm_bindgen(js_name = derivativeLeft)]
    pub fn derivative_left(&self, t: f64) -> f64 {
        self.inner.sample_once(t, Query::DerivativeLeft)
    }

    /// The query ("value", the default; "value_left", "derivative", "derivative_left") at
    /// every time of `times`, as a `Float64Array`: fastest for times in order (frames of
    /// play).
    #[wasm_bindgen(js_name = evaluateMany)]
    pub fn evaluate_many(&self, times: &[f64], query_word: Option<String>) -> Result<Vec<f64>, JsError> {
        let q = query(query_word)?;
        let mut out = vec![0.0; times.len()];
        self.inner.sample_many(times, q, &mut out, &mut RsCursor::default());
        Ok(out)
    }

    /// The value at `t`, remembering where in `cursor` (one call a frame in steady play).
    pub fn sample(&self, cursor: &mut Cursor, t: f64) -> f64 {
        self.inner.sample(t, Query::Value, &mut cursor.inner)
    }

    /// A copy (edits to it leave this one alone).
    #[wasm_bindgen(js_name = clone)]
    pub fn duplicate(&self) -> Channel {
        Channel {
            inner: self.inner.clone(),
        }
    }
}

impl Default for Channel {
    fn default() -> Channel {
        Channel::new()
    }
}

/// A clip: named scalar channels and rotation tracks over a time range.
#[wasm_bindgen]
pub struct Clip {
    inner: Arc<RsClip>,
}

#[wasm_bindgen]
impl Clip {
    /// A clip from a file's bytes, recognized by content: `.anim`, BVH, `.acz`, glTF
    /// (`.glb`, or `.gltf` with embedded buffers; see [`from_gltf`](Self::from_gltf) for
    /// separate ones), `.usda` or a `.csv` table. `name` only names the file in messages;
    /// `animation` picks a glTF's animation by name or index (`"2"`; omitted: the first).
    #[wasm_bindgen(js_name = fromBytes)]
    pub fn from_bytes(name: &str, bytes: &[u8], animation: Option<String>) -> Result<Clip, JsError> {
        let loaded = animcurve_io::registry::parse(name, bytes).map_err(js)?;
        Ok(Clip {
            inner: Arc::new(loaded.clip_named(name, animation.as_deref()).map_err(js)?),
        })
    }

    /// A clip from a `.gltf`'s bytes whose buffers are separate files: `uris` as the
    /// `.gltf` names them, `files` their bytes, in the same order; `animation` as for
    /// [`from_bytes`](Self::from_bytes). Node's `load(path)` reads them from the folder
    /// itself.
    #[wasm_bindgen(js_name = fromGltf)]
    pub fn from_gltf(
        name: &str,
        bytes: &[u8],
        uris: Vec<String>,
        files: Vec<js_sys::Uint8Array>,
        animation: Option<String>,
    ) -> Result<Clip, JsError> {
        let given = animcurve_io::gltf::given_buffers(uris, files.iter().map(|f| f.to_vec()).collect()).map_err(js)?;
        let external = animcurve_io::gltf::ExternalBuffers::Given(&given);
        let file = animcurve_io::gltf::parse_with(name, bytes, external).map_err(js)?;
        let clip = animcurve_io::registry::Loaded::Gltf(file)
            .clip_named(name, animation.as_deref())
            .map_err(js)?;
        Ok(Clip { inner: Arc::new(clip) })
    }

    /// The number of scalar channels.
    #[wasm_bindgen(getter, js_name = channelCount)]
    pub fn channel_count(&self) -> usize {
        self.inner.len()
    }

    /// The number of rotation tracks.
    #[wasm_bindgen(getter, js_name = rotationCount)]
    pub fn rotation_count(&self) -> usize {
        self.inner.rotation_count()
    }

    /// The scalar channels' names, in order.
    #[wasm_bindgen(getter)]
    pub fn names(&self) -> Vec<String> {
        self.inner.names().to_vec()
    }

    /// The rotation tracks' names, in order.
    #[wasm_bindgen(getter, js_name = rotationNames)]
    pub fn rotation_names(&self) -> Vec<String> {
        self.inner.rotation_names().to_vec()
    }

    /// `[start, end]`, seconds.
    #[wasm_bindgen(getter)]
    pub fn range(&self) -> Vec<f64> {
        let (a, b) = self.inner.range();
        vec![a, b]
    }

    /// The markers, in time order, as `[{name, time, position}]` (`position` is the time).
    #[wasm_bindgen(getter, unchecked_return_type = "Marker[]")]
    pub fn markers(&self) -> js_sys::Array {
        self.inner
            .markers()
            .iter()
            .map(|m| marker(&m.name, m.time, m.time))
            .collect()
    }

    /// The index of the scalar channel named `name`.
    #[wasm_bindgen(js_name = indexOf)]
    pub fn index_of(&self, name: &str) -> Result<usize, JsError> {
        self.inner.scalar_named(name).map_err(|e| argument("name", e))
    }

    /// A copy of scalar channel `index`.
    pub fn channel(&self, index: usize) -> Result<Channel, JsError> {
        let ch = self.inner.channel_at(index).map_err(|e| argument("index", e))?;
        Ok(Channel { inner: ch.clone() })
    }

    /// Every scalar channel's value at `t`, as a `Float64Array`.
    pub fn evaluate(&self, t: f64) -> Vec<f64> {
        self.inner.channels().iter().map(|c| c.evaluate(t)).collect()
    }

    /// Every rotation track's unit quaternion at `t`, `w x y z` one after another.
    #[wasm_bindgen(js_name = evaluateRotations)]
    pub fn evaluate_rotations(&self, t: f64) -> Vec<f64> {
        self.inner
            .rotations()
            .iter()
            .flat_map(|r| {
                let q = r.evaluate(t);
                [q.w, q.x, q.y, q.z]
            })
            .collect()
    }

    /// The scalar channels at every time of `times`: one row of `channelCount` values a
    /// time, rows one after another (a cursor per channel: frames in order are fast).
    /// More rows than the WebAssembly memory holds is an error, not a trap.
    #[wasm_bindgen(js_name = evaluateMany)]
    pub fn evaluate_many(&self, times: &[f64]) -> Result<Vec<f64>, JsError> {
        let n = self.inner.len();
        let mut cursors = vec![RsCursor::default(); n];
        let mut out = animcurve::limits::reserve_table(times.len(), n).map_err(|e| argument("times", e))?;
        for &t in times {
            for (ch, cursor) in self.inner.channels().iter().zip(&mut cursors) {
                out.push(ch.sample(t, Query::Value, cursor));
            }
        }
        Ok(out)
    }

    /// The compiled playback form (`f32` values, within its 1e-5 bound of these).
    pub fn compile(&self) -> CompiledClip {
        let tables = Arc::new(RsCompiled::compile(&self.inner));
        let context = tables.instance();
        CompiledClip { tables, context }
    }

    /// A player of this clip at its start: `speed` clip seconds a second (default 1;
    /// negative plays backwards), mode "once" (default), "loop" or "pingpong".
    pub fn player(&self, speed: Option<f64>, mode: Option<String>) -> Result<Player, JsError> {
        let speed = animcurve::finite_speed(speed.unwrap_or(1.0)).map_err(|e| argument("speed", e))?;
        let mode: PlayMode = mode.map_or(Ok(PlayMode::Once), |m| word("mode", &m))?;
        Ok(Player {
            pose: Pose::for_clip(&self.inner),
            inner: RsPlayer::new(self.inner.clone()).with_speed(speed).with_mode(mode),
        })
    }
}

/// A clip's compiled playback form with one instance's context.
#[wasm_bindgen]
pub struct CompiledClip {
    pub(crate) tables: Arc<RsCompiled>,
    context: CompiledInstance,
}

#[wasm_bindgen]
impl CompiledClip {
    /// Values in a pose: one per scalar channel, then four (`w x y z`) per rotation track.
    #[wasm_bindgen(getter)]
    pub fn columns(&self) -> usize {
        self.tables.columns()
    }

    /// The pose at clip time `t`, as a `Float32Array`.
    pub fn pose(&mut self, t: f64) -> Result<Vec<f32>, JsError> {
        let mut out = vec![0.0; self.tables.columns()];
        self.tables.pose_at(t, &mut self.context, &mut out).map_err(js)?;
        Ok(out)
    }

    /// Another instance sharing the tables, with its own context.
    pub fn instance(&self) -> CompiledClip {
        CompiledClip {
            tables: self.tables.clone(),
            context: self.tables.instance(),
        }
    }
}

/// One instance playing a shared clip: its position, speed and mode.
#[wasm_bindgen]
pub struct Player {
    inner: RsPlayer,
    pose: Pose,
}

#[wasm_bindgen]
impl Player {
    /// Move forward by `dt` seconds of wall time (times the speed).
    pub fn advance(&mut self, dt: f64) {
        self.inner.advance(dt);
    }

    /// Jump to `position` (clip seconds, before the play mode maps it).
    pub fn seek(&mut self, position: f64) {
        self.inner.seek(position);
    }

    /// The clip time shown now.
    #[wasm_bindgen(getter, js_name = clipTime)]
    pub fn clip_time(&self) -> f64 {
        self.inner.clip_time()
    }

    /// The position before the play mode maps it.
    #[wasm_bindgen(getter)]
    pub fn position(&self) -> f64 {
        self.inner.position()
    }

    /// The scalar channels now, as a `Float64Array` (a cursor per channel: steady play
    /// does not search).
    pub fn pose(&mut self) -> Vec<f64> {
        self.inner.evaluate(&mut self.pose);
        self.pose.values.clone()
    }

    /// The rotation tracks now, each unit quaternion `w x y z` one after another, as a
    /// `Float64Array` (what `clip.evaluateRotations(player.clipTime)` gives, through the
    /// player's cursors).
    pub fn rotations(&mut self) -> Vec<f64> {
        self.inner.evaluate(&mut self.pose);
        self.pose
            .rotations
            .iter()
            .flat_map(|&q| animcurve::rotation::wxyz(q))
            .collect()
    }

    /// Move by `dt` and return every marker crossed, in order (each once, across loop
    /// wraps, ping-pong turns and backwards play), as `[{name, time, position}]`.
    #[wasm_bindgen(js_name = advanceWithEvents, unchecked_return_type = "Marker[]")]
    pub fn advance_with_events(&mut self, dt: f64) -> Result<js_sys::Array, JsError> {
        let clip = self.inner.clip().clone();
        let out = js_sys::Array::new();
        self.inner
            .advance_with_events(dt, animcurve::limits::MAX_EVENTS_PER_STEP, |e| {
                out.push(&marker(&clip.markers()[e.marker].name, e.time, e.position));
            })
            .map_err(|e| JsError::new(&format!("dt: {e}")))?;
        Ok(out)
    }

    /// Move by `dt` and return how far the root moved, `[dx, dy, dz, dheading]`: the
    /// change of the channels named in `channels` (four names, x y z and heading; an
    /// empty name for one the root does not have). A loop adds the range's net change
    /// once per wrap.
    #[wasm_bindgen(js_name = advanceWithRoot)]
    pub fn advance_with_root(&mut self, dt: f64, channels: Vec<String>) -> Result<Vec<f64>, JsError> {
        if channels.len() != 4 {
            return Err(JsError::new(&format!(
                "channels: expected four names (x, y, z, heading; \"\" for none), found {}",
                channels.len()
            )));
        }
        let clip = self.inner.clip();
        let mut index = [None; 4];
        for (slot, name) in index.iter_mut().zip(&channels) {
            if !name.is_empty() {
                *slot = Some(clip.scalar_named(name).map_err(|e| argument("channels", e))?);
            }
        }
        let root = RootMotion {
            translation: [index[0], index[1], index[2]],
            heading: index[3],
        };
        let d = self.inner.advance_with_root(dt, &root);
        Ok(vec![d.translation[0], d.translation[1], d.translation[2], d.heading])
    }
}
