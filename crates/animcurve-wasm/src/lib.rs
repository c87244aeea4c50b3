//! # animcurve-wasm
//!
//! The browser build of animcurve: the viewer page evaluates, draws and edits channels with
//! exactly the code the `animcurve` command uses (built for `wasm32-unknown-unknown` and
//! bound by wasm-bindgen). [`document`] holds the logic and is plain Rust; this file only
//! turns its results into JavaScript values.
#![warn(missing_docs)]

mod blend;
pub mod document;
mod euler_curves;

use animcurve::format_f64;
use animcurve::{AnyChannel, Query};
use animcurve_io::gltf::ExternalBuffers;
use js_sys::Uint8Array;
use wasm_bindgen::prelude::*;

use document::{Document, Refusal, SourceFormat};

fn js(e: Refusal) -> JsError {
    JsError::new(&e.0)
}

/// One opened file, for the page.
#[wasm_bindgen]
pub struct Viewer {
    doc: Document,
    /// The mixer panel's second clip (`view --blend`).
    blend: Option<blend::Blend>,
}

fn query(name: &str) -> Result<Query, JsError> {
    name.parse()
        .map_err(|e: animcurve::UnknownQuery| JsError::new(&e.to_string()))
}

#[wasm_bindgen]
impl Viewer {
    /// Open a file's bytes (their content picks the format; `file_name` names them in
    /// messages): a glTF's `animation` (a name or an index; none: its first), and a
    /// `.gltf`'s separate buffer files as `uris` (as it names them) with their bytes
    /// `files`, in the same order (empty for any other file).
    #[wasm_bindgen(constructor)]
    pub fn new(
        file_name: &str,
        animation: Option<String>,
        bytes: &[u8],
        uris: Vec<String>,
        files: Vec<Uint8Array>,
    ) -> Result<Viewer, JsError> {
        let given = given(uris, files)?;
        let external = ExternalBuffers::Given(&given);
        Ok(Viewer {
            doc: Document::open_with(file_name, bytes, external, animation.as_deref()).map_err(js)?,
            blend: None,
        })
    }

    /// Drive the stick figure with a rig file's bytes: a course skeleton, a BVH or a
    /// glTF (its buffers as for [`new`](Self::new)).
    pub fn attach_skeleton(
        &mut self,
        file_name: &str,
        bytes: &[u8],
        uris: Vec<String>,
        files: Vec<Uint8Array>,
    ) -> Result<(), JsError> {
        let given = given(uris, files)?;
        self.doc
            .attach_rig_with(file_name, bytes, ExternalBuffers::Given(&given))
            .map_err(js)
    }

    /// `anim`, `bvh`, `acz`, `gltf`, `usda` or `csv`.
    pub fn format(&self) -> String {
        match self.doc.format() {
            SourceFormat::Anim => "anim",
            SourceFormat::Bvh => "bvh",
            SourceFormat::Acz => "acz",
            SourceFormat::Gltf => "gltf",
            SourceFormat::Usda => "usda",
            SourceFormat::Csv => "csv",
        }
        .into()
    }

    /// True when edits can be saved.
    pub fn editable(&self) -> bool {
        self.doc.editable()
    }

    /// True when there are unsaved edits.
    pub fn unsaved(&self) -> bool {
        self.doc.unsaved()
    }

    /// The clip's play range `[start, end]`.
    pub fn range(&self) -> Vec<f64> {
        let (a, b) = self.doc.clip().range();
        vec![a, b]
    }

    /// Seconds per frame of a sampled source, or 0.
    pub fn frame_period(&self) -> f64 {
        self.doc.frame_period().unwrap_or(0.0)
    }

    /// The channels as JSON: `[{name, label, kind, keys, before, after, range, editable}]`:
    /// the clip's, then three Euler curves per rotation track (kind "rotation", read-only).
    pub fn channels_json(&self) -> String {
        let own = self.doc.clip().len();
        let list: Vec<serde_json::Value> = (0..self.doc.shown_len())
            .filter_map(|i| self.doc.shown(i).map(|(name, ch)| (i, name, ch)))
            .map(|(i, name, ch)| {
                let count = match ch {
                    AnyChannel::Keyframe(c) => c.len(),
                    AnyChannel::Raw(r) => r.len(),
                    AnyChannel::Compressed(c) => c.len(),
                    AnyChannel::Expression(_) => 0,
                };
                let (before, after) = ch.extrapolation();
                serde_json::json!({
                    "name": name,
                    "label": self.doc.channel_label(i),
                    "kind": if i < own { ch.kind() } else { "rotation" },
                    "keys": count,
                    "before": before.name(),
                    "after": after.name(),
                    "range": ch.key_range().map(|(a, b)| vec![a, b]),
                    "editable": i < own && self.doc.editable() && ch.as_keyframe().is_some(),
                })
            })
            .collect();
        serde_json::Value::Array(list).to_string()
    }

    /// How many rotation tracks the file has (each shown as three Euler curves).
    pub fn rotation_count(&self) -> usize {
        self.doc.clip().rotation_count()
    }

    /// The Euler order rotation tracks are drawn in.
    pub fn euler_order(&self) -> String {
        self.doc.euler_order()
    }

    /// Draw rotation tracks in another Euler order (`XYZ` ... intrinsic, `xyz` ... extrinsic).
    pub fn set_euler_order(&mut self, order: &str) -> Result<(), JsError> {
        self.doc.set_euler_order(order).map_err(js)
    }

    /// Keys of channel `i` as `[time, value, tangent_in, tangent_out, ...]` (empty for
    /// channels without keys).
    pub fn key_data(&self, i: usize) -> Vec<f64> {
        match self.doc.clip().channel(i).and_then(AnyChannel::as_keyframe) {
            Some(c) => c
                .keys()
                .iter()
                .flat_map(|k| [k.time, k.value, k.tangent_in, k.tangent_out])
                .collect(),
            None => Vec::new(),
        }
    }

    /// The clip's markers as JSON, `[{"name": ..., "time": ...}, ...]` in time order.
    pub fn markers_json(&self) -> String {
        let list: Vec<serde_json::Value> = self
            .doc
            .clip()
            .markers()
            .iter()
            .map(|m| serde_json::json!({ "name": m.name, "time": m.time }))
            .collect();
        serde_json::Value::Array(list).to_string()
    }

    /// The markers play passes from `from` to `to` (`looped`: the clip's play range
    /// repeating), in order, as the core's players report them: JSON
    /// `[{"name", "time", "at"}]`, `at` the time where play passed it.
    pub fn events_between(&self, from: f64, to: f64, looped: bool) -> Result<String, JsError> {
        let clip = self.doc.clip();
        let mode = if looped {
            animcurve::PlayMode::Loop
        } else {
            animcurve::PlayMode::Once
        };
        let mut list = Vec::new();
        clip.crossed_markers(mode, from, to, 100_000, |e| {
            list.push(serde_json::json!({ "name": clip.markers()[e.marker].name, "time": e.time, "at": e.position }));
        })
        .map_err(|e| JsError::new(&e.to_string()))?;
        Ok(serde_json::Value::Array(list).to_string())
    }

    /// The rules of channel `i`'s keys as `"in out,in out,..."`.
    pub fn key_rules(&self, i: usize) -> String {
        match self.doc.clip().channel(i).and_then(AnyChannel::as_keyframe) {
            Some(c) => c
                .keys()
                .iter()
                .map(|k| format!("{} {}", k.rule_in.name(), k.rule_out.name()))
                .collect::<Vec<_>>()
                .join(","),
            None => String::new(),
        }
    }

    /// Channel `i` at time `t` (`query`: value, value_left, derivative, derivative_left).
    pub fn sample(&self, i: usize, t: f64, query_name: &str) -> Result<f64, JsError> {
        let q = query(query_name)?;
        let (_, ch) = self
            .doc
            .shown(i)
            .ok_or_else(|| JsError::new(&format!("no channel {i}")))?;
        Ok(ch.sample(t, q, &mut Default::default()))
    }

    /// The text `animcurve eval FILE --channel ... --times ...` prints, byte for byte.
    pub fn eval_text(&self, channels: Vec<u32>, times: Vec<f64>, query_name: &str) -> Result<String, JsError> {
        let q = query(query_name)?;
        let n = self.doc.clip().len();
        let selected: Vec<usize> = channels.iter().map(|&c| c as usize).collect();
        if let Some(bad) = selected.iter().find(|&&c| c >= n) {
            return Err(JsError::new(&format!("no channel {bad}: the file has {n}")));
        }
        Ok(animcurve_io::table::eval_text(self.doc.clip(), &selected, &times, q))
    }

    /// A polyline `[t, v, ...]` drawing channel `i` over `[a, b]` within `tolerance_px`.
    pub fn polyline(
        &self,
        i: usize,
        a: f64,
        b: f64,
        px_per_s: f64,
        px_per_unit: f64,
        tolerance_px: f64,
    ) -> Result<Vec<f64>, JsError> {
        self.doc
            .polyline(i, a, b, px_per_s, px_per_unit, tolerance_px)
            .map_err(js)
    }

    /// Start dragging a key of channel `i`.
    pub fn begin_drag(&mut self, i: usize) -> Result<(), JsError> {
        self.doc.begin_drag(i).map_err(js)
    }

    /// Move key `k` during a drag; refused (unchanged) if it would pass a neighbour.
    pub fn drag_key(&mut self, i: usize, k: usize, time: f64, value: f64) -> Result<(), JsError> {
        self.doc.drag_key(i, k, time, value).map_err(js)
    }

    /// End a drag: keep it as one step, or put everything back.
    pub fn end_drag(&mut self, commit: bool) -> Result<(), JsError> {
        self.doc.end_drag(commit).map_err(js)
    }

    /// Set a key's rules by name.
    pub fn set_rules(&mut self, i: usize, k: usize, rule_in: &str, rule_out: &str) -> Result<(), JsError> {
        self.doc.set_rules(i, k, rule_in, rule_out).map_err(js)
    }

    /// Fix one side's slope.
    pub fn set_tangent(&mut self, i: usize, k: usize, incoming: bool, slope: f64) -> Result<(), JsError> {
        self.doc.set_tangent(i, k, incoming, slope).map_err(js)
    }

    /// Fix one side's slope during a drag.
    pub fn drag_tangent(&mut self, i: usize, k: usize, incoming: bool, slope: f64) -> Result<(), JsError> {
        self.doc.drag_tangent(i, k, incoming, slope).map_err(js)
    }

    /// Set one side's slope and handle length (seconds; NaN: the Hermite's third) during a drag.
    pub fn drag_handle(&mut self, i: usize, k: usize, incoming: bool, slope: f64, weight: f64) -> Result<(), JsError> {
        let weight = (!weight.is_nan()).then_some(weight);
        self.doc.drag_handle(i, k, incoming, slope, weight).map_err(js)
    }

    /// Handle lengths of channel `i`'s keys as `[weight_in, weight_out, ...]` in seconds,
    /// NaN for a side without one (the Hermite's third of its span).
    pub fn key_weights(&self, i: usize) -> Vec<f64> {
        match self.doc.clip().channel(i).and_then(AnyChannel::as_keyframe) {
            Some(c) => c
                .keys()
                .iter()
                .flat_map(|k| [k.weight_in.unwrap_or(f64::NAN), k.weight_out.unwrap_or(f64::NAN)])
                .collect(),
            None => Vec::new(),
        }
    }

    /// Channel `i`'s anti-regression mode and loop tangents as `"keep_ratio false"`
    /// (empty for channels without keys).
    pub fn tangent_options(&self, i: usize) -> String {
        match self.doc.clip().channel(i).and_then(AnyChannel::as_keyframe) {
            Some(c) => format!("{} {}", c.anti_regression().name(), c.loop_tangents()),
            None => String::new(),
        }
    }

    /// Set a channel's anti-regression mode by name and its loop tangents, one undoable step.
    pub fn set_tangent_options(&mut self, i: usize, anti_regression: &str, loop_tangents: bool) -> Result<(), JsError> {
        self.doc
            .set_tangent_options(i, anti_regression, loop_tangents)
            .map_err(js)
    }

    /// Set a channel's extrapolation by name.
    pub fn set_extrapolation(&mut self, i: usize, before: &str, after: &str) -> Result<(), JsError> {
        self.doc.set_extrapolation(i, before, after).map_err(js)
    }

    /// Add a key on the curve at `time`; returns its index.
    pub fn add_key(&mut self, i: usize, time: f64) -> Result<usize, JsError> {
        self.doc.add_key(i, time).map_err(js)
    }

    /// Delete a key.
    pub fn delete_key(&mut self, i: usize, k: usize) -> Result<(), JsError> {
        self.doc.delete_key(i, k).map_err(js)
    }

    /// Undo; returns the channel touched, or -1 when there was nothing to undo.
    pub fn undo(&mut self) -> Result<i32, JsError> {
        Ok(self.doc.undo().map_err(js)?.map_or(-1, |i| i as i32))
    }

    /// Redo; returns the channel touched, or -1.
    pub fn redo(&mut self) -> Result<i32, JsError> {
        Ok(self.doc.redo().map_err(js)?.map_or(-1, |i| i as i32))
    }

    /// `[undo steps, redo steps]`.
    pub fn history(&self) -> Vec<u32> {
        let (u, r) = self.doc.history();
        vec![u as u32, r as u32]
    }

    /// The `.anim` text with the edits.
    pub fn save_text(&self) -> Result<String, JsError> {
        self.doc.save_text().map_err(js)
    }

    /// The last save text reached the disk.
    pub fn mark_saved(&mut self) {
        self.doc.mark_saved()
    }

    /// True when a skeleton poses a stick figure.
    pub fn has_rig(&self) -> bool {
        !self.doc.rig_names().is_empty()
    }

    /// Names of the stick figure's points, JSON.
    pub fn rig_names_json(&self) -> String {
        serde_json::to_string(&self.doc.rig_names()).unwrap_or_else(|_| "[]".into())
    }

    /// Each point's parent (-1 for a root).
    pub fn rig_parents(&self) -> Result<Vec<i32>, JsError> {
        let (_, parents) = self.doc.pose(self.doc.clip().range().0).map_err(js)?;
        Ok(parents.iter().map(|p| p.map_or(-1, |p| p as i32)).collect())
    }

    /// World positions `[x, y, z, ...]` of the stick figure at clip time `t`.
    pub fn pose(&self, t: f64) -> Result<Vec<f64>, JsError> {
        let (points, _) = self.doc.pose(t).map_err(js)?;
        Ok(points.into_iter().flatten().collect())
    }

    /// Open the mixer panel's second clip (the same rig's other motion), its
    /// `animation` and buffers as for [`new`](Self::new).
    pub fn attach_blend(
        &mut self,
        file_name: &str,
        animation: Option<String>,
        bytes: &[u8],
        uris: Vec<String>,
        files: Vec<Uint8Array>,
    ) -> Result<(), JsError> {
        let given = given(uris, files)?;
        let external = ExternalBuffers::Given(&given);
        let blend =
            blend::Blend::open(file_name, animation.as_deref(), bytes, external, self.doc.clip()).map_err(js)?;
        self.blend = Some(blend);
        Ok(())
    }

    /// The second clip's name, or "" without one.
    pub fn blend_name(&self) -> String {
        self.blend.as_ref().map_or_else(String::new, |b| b.name().to_string())
    }

    /// The second clip's weight (NaN without one).
    pub fn blend_weight(&self) -> f64 {
        self.blend.as_ref().map_or(f64::NAN, |b| b.weight())
    }

    /// Set the second clip's weight (0 to 1).
    pub fn set_blend_weight(&mut self, weight: f64) -> Result<(), JsError> {
        match &mut self.blend {
            Some(b) => b.set_weight(weight).map_err(js),
            None => Err(no_blend()),
        }
    }

    /// The blended pose at `t` and the second clip's time there.
    fn blended(&self, t: f64) -> Result<(animcurve::Pose, f64), JsError> {
        let b = self.blend.as_ref().ok_or_else(no_blend)?;
        b.pose(self.doc.clip(), t).map_err(js)
    }

    /// The blended channel values at `t`, then the second clip's time there.
    pub fn blend_values(&self, t: f64) -> Result<Vec<f64>, JsError> {
        let (pose, other) = self.blended(t)?;
        Ok(pose.values.into_iter().chain([other]).collect())
    }

    /// The blended pose's joint positions at `t` (as `pose`).
    pub fn blend_pose(&self, t: f64) -> Result<Vec<f64>, JsError> {
        let (pose, _) = self.blended(t)?;
        let (points, _) = self.doc.figure_of(&pose).map_err(js)?;
        Ok(points.into_iter().flatten().collect())
    }
}

/// A `.gltf`'s buffer files as the page gives them, paired for the reader.
fn given(uris: Vec<String>, files: Vec<Uint8Array>) -> Result<Vec<(String, Vec<u8>)>, JsError> {
    animcurve_io::gltf::given_buffers(uris, files.iter().map(Uint8Array::to_vec).collect())
        .map_err(|e| JsError::new(&e.to_string()))
}

fn no_blend() -> JsError {
    JsError::new("no blend: start the viewer with --blend FILE")
}

/// Shortest round-trip text for a number, exactly as the CLI prints it.
#[wasm_bindgen]
pub fn format_number(x: f64) -> String {
    format_f64(x)
}

/// Every tangent rule's word, in the core's order (the page's menus ask here rather than
/// keeping their own list).
#[wasm_bindgen]
pub fn tangent_rule_words() -> Vec<String> {
    animcurve::TangentRule::ALL
        .iter()
        .map(|r| r.name().to_string())
        .collect()
}

/// The rules an incoming side may take (all but `step`).
#[wasm_bindgen]
pub fn incoming_rule_words() -> Vec<String> {
    animcurve::TangentRule::incoming()
        .map(|r| r.name().to_string())
        .collect()
}

/// Every anti-regression mode's word, in the core's order.
#[wasm_bindgen]
pub fn anti_regression_words() -> Vec<String> {
    animcurve::channel::AntiRegression::ALL
        .iter()
        .map(|m| m.name().to_string())
        .collect()
}

/// Every extrapolation mode's word, in the core's order.
#[wasm_bindgen]
pub fn extrapolation_words() -> Vec<String> {
    animcurve::Extrapolation::ALL
        .iter()
        .map(|e| e.name().to_string())
        .collect()
}
