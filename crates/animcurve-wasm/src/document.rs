//! What the viewer edits: one opened file as a clip, its rig, an undo history, and the
//! drawing helpers. Plain Rust, so it is tested natively; `lib.rs` only binds it.

use animcurve::channel::AntiRegression;
use animcurve::{AnyChannel, Channel, Clip, Extrapolation, Key, Query, TangentRule};
use animcurve_io::anim;

/// Why the viewer refused something; the text is shown to the user as is.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal(pub String);

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

pub(crate) type Result<T> = std::result::Result<T, Refusal>;

fn refuse<T>(text: impl Into<String>) -> Result<T> {
    Err(Refusal(text.into()))
}

/// The format a document came from; only `.anim` is written back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceFormat {
    /// The course's keyframe format: editable and saved.
    Anim,
    /// BVH motion capture: raw channels, viewed only.
    Bvh,
    /// The project's compressed format: viewed only.
    Acz,
    /// glTF (its first animation): viewed only.
    Gltf,
    /// An OpenUSD layer's splines: viewed only.
    Usda,
}

/// What poses the stick figure: a course `.skel` (driven by the clip's channels in order)
/// or the BVH file's own hierarchy; the registry's one rig type.
pub use animcurve_io::registry::LoadedRig as Rig;

use animcurve::rotation::EulerOrder;

use crate::euler_curves::euler_curves;

/// A posed stick figure: each point's world position, and each point's parent.
pub type StickFigure = (Vec<[f64; 3]>, Vec<Option<usize>>);

/// A channel's state before an edit, for undo and redo.
#[derive(Debug, Clone)]
struct Snapshot {
    channel: usize,
    state: Channel,
}

/// One opened file.
#[derive(Debug, Clone)]
pub struct Document {
    file_name: String,
    format: SourceFormat,
    anim_range: Option<(f64, f64)>,
    clip: Clip,
    rig: Option<Rig>,
    /// The rotation tracks drawn as Euler angles (degrees, `euler_order`): read-only
    /// channels numbered after the clip's own.
    euler: Vec<(String, AnyChannel)>,
    euler_order: EulerOrder,
    undo: Vec<Snapshot>,
    redo: Vec<Snapshot>,
    drag: Option<Snapshot>,
    /// Edits since opening, minus undone ones; compared with `saved_at` for "unsaved".
    revision: i64,
    saved_at: i64,
}

/// The undo history keeps this many edits; older ones are forgotten.
const UNDO_LIMIT: usize = 500;

impl Document {
    /// Open a file's bytes; their content picks the format (the registry of `animcurve-io`,
    /// as the CLI and Python read), `file_name` only names it in messages.
    pub fn open(file_name: &str, bytes: &[u8]) -> Result<Document> {
        use animcurve_io::registry::{self, Loaded};
        let loaded = registry::parse(file_name, bytes).map_err(|e| Refusal(e.to_string()))?;
        let clip = loaded.to_clip(file_name).map_err(|e| Refusal(e.to_string()))?;
        let (format, anim_range, rig) = match loaded {
            Loaded::Anim(a) => (SourceFormat::Anim, a.range, None),
            Loaded::Bvh(b) => (SourceFormat::Bvh, None, Some(Rig::Bvh(b))),
            Loaded::Acz(_) => (SourceFormat::Acz, None, None),
            Loaded::Gltf(g) => (SourceFormat::Gltf, None, Some(Rig::Gltf(g))),
            Loaded::Usda(_) => (SourceFormat::Usda, None, None),
        };
        // BVH's and the CMU captures' order; the page offers the others.
        let euler_order: EulerOrder = "ZXY"
            .parse()
            .map_err(|e: animcurve::rotation::UnknownOrder| Refusal(e.to_string()))?;
        Ok(Document {
            file_name: file_name.to_string(),
            format,
            anim_range,
            euler: euler_curves(&clip, euler_order),
            euler_order,
            clip,
            rig,
            undo: Vec::new(),
            redo: Vec::new(),
            drag: None,
            revision: 0,
            saved_at: 0,
        })
    }

    /// Pose the stick figure with a rig: a course skeleton (`.skel` text) or a BVH whose
    /// hierarchy this file drives (a fit of it, Euler channels or rotation tracks).
    pub fn attach_skeleton(&mut self, file_name: &str, text: &str) -> Result<()> {
        let rig = animcurve_io::registry::parse_rig(file_name, text.as_bytes()).map_err(|e| Refusal(e.to_string()))?;
        let posed = self.posed_rig(&rig);
        if self.clip.len() < posed.dof_count() || self.clip.rotation_count() < posed.rotation_count() {
            let (what, layout) = match &rig {
                Rig::Skel(_) if self.clip.rotation_count() > 0 => {
                    ("skeleton", "3 root translation, then one rotation track per joint")
                }
                Rig::Skel(_) => ("skeleton", "3 root translation + 3 per joint"),
                Rig::Bvh(_) if self.clip.rotation_count() > 0 => {
                    ("rig", "its translations, then one rotation track per rotating joint")
                }
                Rig::Bvh(_) => ("rig", "its hierarchy's, in file order"),
                Rig::Gltf(_) => ("rig", "its nodes' channels, by name"),
            };
            return refuse(format!(
                "{file_name}: the {what} needs {} channels and {} rotation tracks ({layout}), {} has {} and {}",
                posed.dof_count(),
                posed.rotation_count(),
                self.file_name,
                self.clip.len(),
                self.clip.rotation_count()
            ));
        }
        self.rig = Some(rig);
        Ok(())
    }

    /// The rig as this clip drives it: by rotation tracks or rotation vectors when it has them.
    fn posed_rig(&self, rig: &Rig) -> animcurve::rig::Rig {
        rig.rig_for(&self.clip)
    }

    /// Draw rotation tracks as Euler angles of `order` (`XYZ` ... `ZYX` intrinsic, lower
    /// case extrinsic).
    pub fn set_euler_order(&mut self, order: &str) -> Result<()> {
        self.euler_order = order
            .parse()
            .map_err(|e: animcurve::rotation::UnknownOrder| Refusal(e.to_string()))?;
        self.euler = euler_curves(&self.clip, self.euler_order);
        Ok(())
    }

    /// The order rotation tracks are drawn in.
    pub fn euler_order(&self) -> String {
        self.euler_order.to_string()
    }

    /// Channels shown: the clip's, then three Euler curves per rotation track.
    pub fn shown_len(&self) -> usize {
        self.clip.len() + self.euler.len()
    }

    /// Shown channel `i`'s name and channel (a clip channel, or an Euler curve).
    pub fn shown(&self, i: usize) -> Option<(&str, &AnyChannel)> {
        match i.checked_sub(self.clip.len()) {
            None => Some((self.clip.names()[i].as_str(), &self.clip.channels()[i])),
            Some(k) => self.euler.get(k).map(|(n, c)| (n.as_str(), c)),
        }
    }

    /// The file name it was opened as.
    pub fn file_name(&self) -> &str {
        &self.file_name
    }

    /// Its format.
    pub fn format(&self) -> SourceFormat {
        self.format
    }

    /// The clip as it stands after the edits.
    pub fn clip(&self) -> &Clip {
        &self.clip
    }

    /// True when edits can be saved back (`.anim`).
    pub fn editable(&self) -> bool {
        self.format == SourceFormat::Anim
    }

    /// True when there are edits the file does not have.
    pub fn unsaved(&self) -> bool {
        self.revision != self.saved_at
    }

    /// The file's text with the edits, for saving.
    pub fn save_text(&self) -> Result<String> {
        if !self.editable() {
            return refuse(format!(
                "{}: only .anim files are saved; this one is shown read-only",
                self.file_name
            ));
        }
        let mut anim =
            anim::from_clip(&self.clip, None).map_err(|_| Refusal("a non-keyframe channel in an .anim".into()))?;
        // No range line in the file: the keys' range as edited, as the file had it.
        anim.range = self.anim_range;
        Ok(anim::to_string(&anim))
    }

    /// Record that the text of [`save_text`](Self::save_text) reached the disk.
    pub fn mark_saved(&mut self) {
        self.saved_at = self.revision;
    }

    /// Seconds between samples for sampled sources (BVH frame time), else `None`.
    pub fn frame_period(&self) -> Option<f64> {
        match &self.rig {
            Some(Rig::Bvh(b)) => Some(b.frame_time),
            _ => self.clip.channels().iter().find_map(|c| match c {
                AnyChannel::Raw(r) => Some(r.period()),
                AnyChannel::Compressed(c) => Some(c.timing().1),
                _ => None,
            }),
        }
    }

    fn channel(&self, i: usize) -> Result<&AnyChannel> {
        self.shown(i)
            .map(|(_, c)| c)
            .ok_or_else(|| Refusal(format!("no channel {i}: the file has {}", self.shown_len())))
    }

    fn keyframe(&self, i: usize) -> Result<&Channel> {
        if !self.editable() {
            return refuse(format!("{}: this format is shown read-only", self.file_name));
        }
        if i >= self.clip.len() && i < self.shown_len() {
            return refuse(format!(
                "channel {i} draws a rotation track as an Euler angle; edit the track's keys in the file"
            ));
        }
        self.channel(i)?
            .as_keyframe()
            .ok_or_else(|| Refusal(format!("channel {i} is not a keyframe channel")))
    }

    fn keyframe_mut(&mut self, i: usize) -> Result<&mut Channel> {
        self.keyframe(i)?;
        match self.clip.channel_mut(i) {
            Some(AnyChannel::Keyframe(c)) => Ok(c),
            _ => refuse(format!("channel {i} is not a keyframe channel")),
        }
    }

    /// Apply `edit` to keyframe channel `i` as one undoable step; on refusal nothing changes.
    fn edit<T>(&mut self, i: usize, edit: impl FnOnce(&mut Channel) -> Result<T>) -> Result<T> {
        let before = self.keyframe(i)?.clone();
        let ch = self.keyframe_mut(i)?;
        match edit(ch) {
            Ok(v) => {
                self.push_undo(Snapshot {
                    channel: i,
                    state: before,
                });
                Ok(v)
            }
            Err(e) => {
                *self.keyframe_mut(i)? = before;
                Err(e)
            }
        }
    }

    fn push_undo(&mut self, s: Snapshot) {
        self.undo.push(s);
        if self.undo.len() > UNDO_LIMIT {
            self.undo.remove(0);
            // The saved state can no longer be reached by undoing.
            self.saved_at -= 1;
        }
        self.redo.clear();
        self.revision += 1;
    }

    /// Start dragging a key of channel `i`: moves until [`end_drag`](Self::end_drag) make one step.
    pub fn begin_drag(&mut self, i: usize) -> Result<()> {
        let state = self.keyframe(i)?.clone();
        self.drag = Some(Snapshot { channel: i, state });
        Ok(())
    }

    /// Move key `k` of channel `i` to `(time, value)`. A time that would pass a neighbour is
    /// refused (the error names both keys) and the key stays where it was.
    pub fn drag_key(&mut self, i: usize, k: usize, time: f64, value: f64) -> Result<()> {
        let ch = self.keyframe_mut(i)?;
        let old = *ch
            .keys()
            .get(k)
            .ok_or_else(|| Refusal(format!("no key {k} in channel {i}")))?;
        ch.set_time(k, time).map_err(|e| match e {
            // The API's hint (move_key re-sorts) is not a choice in the editor.
            animcurve::ChannelError::WouldPass { .. } => Refusal(format!(
                "{}: keys keep their order, so a key moves only up to its neighbours",
                e.to_string().split("; use move_key").next().unwrap_or_default()
            )),
            other => Refusal(other.to_string()),
        })?;
        if let Err(e) = ch.set_value(k, value) {
            let _ = ch.set_time(k, old.time);
            return refuse(e.to_string());
        }
        Ok(())
    }

    /// Finish a drag: `commit` keeps it as one undoable step, otherwise the channel returns
    /// to where the drag began (a refused move leaves nothing behind).
    pub fn end_drag(&mut self, commit: bool) -> Result<()> {
        let Some(s) = self.drag.take() else {
            return Ok(());
        };
        let changed = self.clip.channel(s.channel).and_then(AnyChannel::as_keyframe) != Some(&s.state);
        if commit {
            if changed {
                self.push_undo(s);
            }
        } else {
            *self.keyframe_mut(s.channel)? = s.state;
        }
        Ok(())
    }

    /// Set key `k`'s rules by name ([`TangentRule::ALL`]'s words). `fixed`
    /// keeps the slopes the key has now.
    pub fn set_rules(&mut self, i: usize, k: usize, rule_in: &str, rule_out: &str) -> Result<()> {
        let parse = |w: &str| w.parse::<TangentRule>().map_err(|e| Refusal(e.to_string()));
        let (rin, rout) = (parse(rule_in)?, parse(rule_out)?);
        self.edit(i, |ch| {
            let key = *ch
                .keys()
                .get(k)
                .ok_or_else(|| Refusal(format!("no key {k} in channel {i}")))?;
            if rin == TangentRule::Fixed || rout == TangentRule::Fixed {
                // Freeze the current slopes first so "fixed" starts from what is drawn.
                ch.set_tangents(k, key.tangent_in, key.tangent_out)
                    .map_err(|e| Refusal(e.to_string()))?;
            }
            ch.set_rules(k, rin, rout).map_err(|e| Refusal(e.to_string()))
        })
    }

    /// Give one side of key `k` a fixed slope as one undoable step.
    pub fn set_tangent(&mut self, i: usize, k: usize, incoming: bool, slope: f64) -> Result<()> {
        self.edit(i, |ch| fix_slope(ch, k, incoming, slope))
    }

    /// Give one side of key `k` a fixed slope during a drag (see [`begin_drag`](Self::begin_drag)).
    pub fn drag_tangent(&mut self, i: usize, k: usize, incoming: bool, slope: f64) -> Result<()> {
        let before = self.keyframe(i)?.clone();
        let ch = self.keyframe_mut(i)?;
        fix_slope(ch, k, incoming, slope).inspect_err(|_| *ch = before)
    }

    /// Give one side of key `k` a fixed slope and a handle length in seconds (`None`: the
    /// Hermite's third) during a drag: what pulling a weighted handle does.
    pub fn drag_handle(&mut self, i: usize, k: usize, incoming: bool, slope: f64, weight: Option<f64>) -> Result<()> {
        let before = self.keyframe(i)?.clone();
        let ch = self.keyframe_mut(i)?;
        set_handle(ch, k, incoming, slope, weight).inspect_err(|_| *ch = before)
    }

    /// Set channel `i`'s anti-regression mode (by name) and loop tangents as one step.
    pub fn set_tangent_options(&mut self, i: usize, anti_regression: &str, loop_tangents: bool) -> Result<()> {
        let mode = AntiRegression::from_name(anti_regression).ok_or_else(|| {
            Refusal(format!(
                "expected an anti-regression mode ({}), found '{anti_regression}'",
                AntiRegression::ALL.map(AntiRegression::name).join(", ")
            ))
        })?;
        self.edit(i, |ch| {
            ch.set_anti_regression(mode);
            ch.set_loop_tangents(loop_tangents);
            Ok(())
        })
    }

    /// Set channel `i`'s extrapolation before and after by name.
    pub fn set_extrapolation(&mut self, i: usize, before: &str, after: &str) -> Result<()> {
        let b: Extrapolation = before.parse().map_err(|e| Refusal(format!("before: {e}")))?;
        let a: Extrapolation = after.parse().map_err(|e| Refusal(format!("after: {e}")))?;
        self.edit(i, |ch| {
            ch.set_extrapolation(b, a);
            Ok(())
        })
    }

    /// Add a key to channel `i` at `time` on the curve as drawn (smooth both sides); returns
    /// its index.
    pub fn add_key(&mut self, i: usize, time: f64) -> Result<usize> {
        if !time.is_finite() {
            return refuse(format!("a key time must be a finite number, found {time}"));
        }
        let value = self.channel(i)?.evaluate(time);
        self.edit(i, |ch| {
            let key = Key::with_rules(time, value, TangentRule::Smooth, TangentRule::Smooth);
            ch.insert_key(key).map_err(|e| Refusal(e.to_string()))
        })
    }

    /// Delete key `k` of channel `i`.
    pub fn delete_key(&mut self, i: usize, k: usize) -> Result<()> {
        self.edit(i, |ch| ch.remove_key(k).map(|_| ()).map_err(|e| Refusal(e.to_string())))
    }

    fn swap(&mut self, s: Snapshot) -> Result<Snapshot> {
        let ch = self.keyframe_mut(s.channel)?;
        let current = std::mem::replace(ch, s.state);
        Ok(Snapshot {
            channel: s.channel,
            state: current,
        })
    }

    /// Undo the last edit; returns the channel it touched.
    pub fn undo(&mut self) -> Result<Option<usize>> {
        let Some(s) = self.undo.pop() else { return Ok(None) };
        let i = s.channel;
        let back = self.swap(s)?;
        self.redo.push(back);
        self.revision -= 1;
        Ok(Some(i))
    }

    /// Redo the last undone edit; returns the channel it touched.
    pub fn redo(&mut self) -> Result<Option<usize>> {
        let Some(s) = self.redo.pop() else { return Ok(None) };
        let i = s.channel;
        let back = self.swap(s)?;
        self.undo.push(back);
        self.revision += 1;
        Ok(Some(i))
    }

    /// How many steps can be undone and redone.
    pub fn history(&self) -> (usize, usize) {
        (self.undo.len(), self.redo.len())
    }

    /// Each drawn point's world position at clip time `t`, with each point's parent.
    pub fn pose(&self, t: f64) -> Result<StickFigure> {
        let mut pose = animcurve::Pose::for_clip(&self.clip);
        self.clip.evaluate(t, &mut pose);
        self.figure_of(&pose)
    }

    /// The stick figure of a pose in this clip's layout (a blend's, say).
    pub fn figure_of(&self, pose: &animcurve::Pose) -> Result<StickFigure> {
        let Some(rig) = &self.rig else {
            return refuse("no skeleton: open a BVH file or start the viewer with --skel FILE.skel");
        };
        // Both formats pose through the core's one rig (animcurve::rig); attach_skeleton
        // checked the counts for an attached one, a BVH's own matches by construction.
        let posed = self.posed_rig(rig);
        if pose.values.len() < posed.dof_count() || pose.rotations.len() < posed.rotation_count() {
            return refuse(format!(
                "the rig needs {} channels and {} rotation tracks, the clip has {} and {}",
                posed.dof_count(),
                posed.rotation_count(),
                pose.values.len(),
                pose.rotations.len()
            ));
        }
        Ok(posed.stick_figure_with(&pose.values, &pose.rotations))
    }

    /// What the list shows for channel `i`: its name, or with a course skeleton attached the
    /// degree of freedom it drives (`root.tx`, `hip.rz`, ...).
    pub fn channel_label(&self, i: usize) -> String {
        if i >= self.clip.len() {
            return self
                .shown(i)
                .map_or_else(String::new, |(n, _)| format!("{n} ({}, degrees)", self.euler_order));
        }
        let name = self.clip.names().get(i).cloned().unwrap_or_default();
        match &self.rig {
            Some(Rig::Skel(s)) if i < s.dof_count() => {
                if i < 3 {
                    format!("root.t{}", ["x", "y", "z"][i])
                } else {
                    let j = (i - 3) / 3;
                    format!("{}.r{}", s.joints()[j].name, ["x", "y", "z"][(i - 3) % 3])
                }
            }
            _ => name,
        }
    }

    /// The joint names (then `End Site` points for BVH), in the order of [`pose`](Self::pose).
    pub fn rig_names(&self) -> Vec<String> {
        match &self.rig {
            None => Vec::new(),
            Some(Rig::Skel(s)) => s.joints().iter().map(|j| j.name.clone()).collect(),
            Some(Rig::Bvh(b)) => {
                let mut n: Vec<String> = b.joints.iter().map(|j| j.name.clone()).collect();
                n.extend(
                    b.joints
                        .iter()
                        .filter(|j| j.end_site.is_some())
                        .map(|j| format!("{} end", j.name)),
                );
                n
            }
            Some(rig @ Rig::Gltf(_)) => self.posed_rig(rig).joints.iter().map(|j| j.name.clone()).collect(),
        }
    }

    /// Times in `[a, b]` where channel `i`'s curve may bend sharply or jump: its key or sample
    /// times, repeated over every extrapolated copy. `None` when there are too many to matter
    /// (more than `limit`): the caller then samples per pixel.
    pub fn knots(&self, i: usize, a: f64, b: f64, limit: usize) -> Result<Option<Vec<f64>>> {
        Ok(self.channel(i)?.breakpoints(a, b, limit))
    }

    /// A polyline `[t0, v0, t1, v1, ...]` that draws channel `i` over `[a, b]` to within
    /// `tolerance_px` pixels, with `px_per_s` and `px_per_unit` the view's scales: exact at
    /// every knot (both sides of a jump), subdivided adaptively in between.
    pub fn polyline(
        &self,
        i: usize,
        a: f64,
        b: f64,
        px_per_s: f64,
        px_per_unit: f64,
        tolerance_px: f64,
    ) -> Result<Vec<f64>> {
        if !(a.is_finite() && b.is_finite() && a < b && px_per_s > 0.0 && px_per_unit > 0.0) {
            return refuse(format!(
                "polyline: need a < b finite and positive scales, found [{a}, {b}]"
            ));
        }
        let ch = self.channel(i)?;
        let width_px = (b - a) * px_per_s;
        let limit = (width_px * 2.0).max(16.0) as usize;
        let value = |t: f64| ch.sample(t, Query::Value, &mut Default::default());
        let left = |t: f64| ch.sample(t, Query::ValueLeft, &mut Default::default());
        let mut out: Vec<f64> = Vec::new();
        let tol = tolerance_px.max(0.01);
        let push = |out: &mut Vec<f64>, t: f64, v: f64| {
            out.push(t);
            out.push(v);
        };
        match self.knots(i, a, b, limit)? {
            Some(knots) => {
                let mut cuts = Vec::with_capacity(knots.len() + 2);
                cuts.push(a);
                cuts.extend(knots.into_iter().filter(|&t| t > a && t < b));
                cuts.push(b);
                cuts.dedup();
                // Start every smooth piece from a few even steps so a wave inside one span
                // cannot hide between its ends.
                let first_steps = 8usize;
                for w in cuts.windows(2) {
                    let (t0, t1) = (w[0], w[1]);
                    // The right side at t0: after a jump it differs from the point before.
                    let mut prev = (t0, value(t0));
                    if out.len() < 2 || out[out.len() - 1].to_bits() != prev.1.to_bits() {
                        push(&mut out, prev.0, prev.1);
                    }
                    for s in 1..=first_steps {
                        let t = if s == first_steps {
                            t1
                        } else {
                            t0 + (t1 - t0) * s as f64 / first_steps as f64
                        };
                        let v = if s == first_steps { left(t1) } else { value(t) };
                        subdivide(&value, prev, (t, v), px_per_s, px_per_unit, tol, 14, &mut out);
                        prev = (t, v);
                    }
                }
            }
            None => {
                // Denser than the pixels: the low and high of each pixel column keep spikes.
                // The knots go in too (a sampled curve peaks at its samples), when not
                // absurdly many; else even steps, four per pixel.
                let columns = width_px.ceil().max(1.0) as usize;
                let per = 4usize;
                let mut times: Vec<f64> = (0..columns * per)
                    .map(|s| a + (b - a) * (s as f64 / (columns * per) as f64))
                    .collect();
                if let Some(knots) = self.knots(i, a, b, 1 << 22)? {
                    times.extend(knots);
                    times.sort_by(f64::total_cmp);
                }
                let mut column = usize::MAX;
                let (mut lo, mut hi) = ((a, f64::INFINITY), (a, f64::NEG_INFINITY));
                let flush = |out: &mut Vec<f64>, lo: (f64, f64), hi: (f64, f64)| {
                    if lo.1 <= hi.1 {
                        let (p, q) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
                        push(out, p.0, p.1);
                        if q != p {
                            push(out, q.0, q.1);
                        }
                    }
                };
                for t in times {
                    let c = (((t - a) / (b - a)) * columns as f64) as usize;
                    if c != column {
                        flush(&mut out, lo, hi);
                        column = c;
                        lo = (t, f64::INFINITY);
                        hi = (t, f64::NEG_INFINITY);
                    }
                    let v = value(t);
                    if v < lo.1 {
                        lo = (t, v);
                    }
                    if v > hi.1 {
                        hi = (t, v);
                    }
                }
                flush(&mut out, lo, hi);
                push(&mut out, b, left(b));
            }
        }
        Ok(out)
    }
}

/// Make one side of key `k` a fixed slope, keeping the other side as it is.
fn fix_slope(ch: &mut Channel, k: usize, incoming: bool, slope: f64) -> Result<()> {
    let key = *ch
        .keys()
        .get(k)
        .ok_or_else(|| Refusal(format!("no key {k}: the channel has {}", ch.len())))?;
    // The handle keeps its length: only its angle is dragged.
    let weight = if incoming { key.weight_in } else { key.weight_out };
    set_handle(ch, k, incoming, slope, weight)
}

fn set_handle(ch: &mut Channel, k: usize, incoming: bool, slope: f64, weight: Option<f64>) -> Result<()> {
    ch.set_handle(k, incoming, slope, weight)
        .map_err(|e| Refusal(e.to_string()))
}

/// Split `(p, q)` at its middle until the curve is within `tol` pixels of the chord.
#[allow(clippy::too_many_arguments)]
fn subdivide(
    value: &dyn Fn(f64) -> f64,
    p: (f64, f64),
    q: (f64, f64),
    sx: f64,
    sy: f64,
    tol: f64,
    depth: u32,
    out: &mut Vec<f64>,
) {
    let tm = 0.5 * (p.0 + q.0);
    let vm = value(tm);
    let chord = 0.5 * (p.1 + q.1);
    let off_px = ((vm - chord) * sy).abs();
    let span_px = (q.0 - p.0) * sx;
    if depth > 0 && span_px > 0.5 && (off_px > tol || !off_px.is_finite() && vm.is_finite()) {
        subdivide(value, p, (tm, vm), sx, sy, tol, depth - 1, out);
        subdivide(value, (tm, vm), q, sx, sy, tol, depth - 1, out);
    } else {
        out.push(q.0);
        out.push(q.1);
    }
}
