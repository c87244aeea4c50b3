//! What the viewer edits: one opened file as a clip, its rig, an undo history, and the
//! drawing helpers (edits in `edit.rs`, drawing in `curves.rs`). Plain Rust, so it is
//! tested natively; `lib.rs` only binds it.

use animcurve::{AnyChannel, Channel, Clip};
use animcurve_io::anim;
use animcurve_io::gltf::ExternalBuffers;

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
    /// A `.csv` table of samples: viewed only.
    Csv,
}

/// What poses the stick figure: a course `.skel` (driven by the clip's channels in order)
/// or the BVH file's own hierarchy; the registry's one rig type.
pub use animcurve_io::registry::LoadedRig as Rig;

use animcurve::rotation::EulerOrder;

use crate::euler_curves::euler_curves;

mod curves;
mod edit;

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
        Document::open_with(file_name, bytes, ExternalBuffers::None, None)
    }

    /// [`open`](Self::open), a glTF's external buffers from where `external` says (a
    /// page has no file system: the server sends them) and its `animation` (a name or
    /// an index; `None`: the first).
    pub fn open_with(
        file_name: &str,
        bytes: &[u8],
        external: ExternalBuffers<'_>,
        animation: Option<&str>,
    ) -> Result<Document> {
        use animcurve_io::registry::{self, Loaded};
        let loaded = registry::parse_with(file_name, bytes, external).map_err(|e| Refusal(e.to_string()))?;
        let clip = loaded
            .clip_named(file_name, animation)
            .map_err(|e| Refusal(e.to_string()))?;
        let (format, anim_range, rig) = match loaded {
            Loaded::Anim(a) => (SourceFormat::Anim, a.range, None),
            Loaded::Bvh(b) => (SourceFormat::Bvh, None, Some(Rig::Bvh(b))),
            Loaded::Acz(_) => (SourceFormat::Acz, None, None),
            Loaded::Gltf(g) => (SourceFormat::Gltf, None, Some(Rig::Gltf(g))),
            // A layer with a UsdSkel skeleton shows its figure, as a glTF's nodes.
            Loaded::Usda(u) => {
                let rig = u.skeleton.map(|joints| Rig::Usda { joints, clip: u.clip });
                (SourceFormat::Usda, None, rig)
            }
            Loaded::Csv(_) => (SourceFormat::Csv, None, None),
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
        self.attach_rig_with(file_name, text.as_bytes(), ExternalBuffers::None)
    }

    /// [`attach_skeleton`](Self::attach_skeleton) from a file's bytes (a `.glb` is not
    /// text), a glTF's external buffers from where `external` says.
    pub fn attach_rig_with(&mut self, file_name: &str, bytes: &[u8], external: ExternalBuffers<'_>) -> Result<()> {
        let rig =
            animcurve_io::registry::parse_rig_with(file_name, bytes, external).map_err(|e| Refusal(e.to_string()))?;
        let posed = self.posed_rig(&rig);
        if posed.clip_mismatch(&self.clip).is_some() {
            let (what, layout) = match &rig {
                Rig::Skel(_) if self.clip.rotation_count() > 0 => {
                    ("skeleton", "3 root translation, then one rotation track per joint")
                }
                Rig::Skel(_) => ("skeleton", "3 root translation + 3 per joint"),
                Rig::Bvh(_) if self.clip.rotation_count() > 0 => {
                    ("rig", "its translations, then one rotation track per rotating joint")
                }
                Rig::Bvh(_) => ("rig", "its hierarchy's, in file order"),
                Rig::Gltf(_) | Rig::Usda { .. } => ("rig", "its nodes' channels, by name"),
            };
            return refuse(format!(
                "{file_name}: the {what} needs {} ({layout}), {} has {}",
                animcurve::rig::channels_and_tracks(posed.dof_count(), posed.rotation_count()),
                self.file_name,
                animcurve::rig::channels_and_tracks(self.clip.len(), self.clip.rotation_count())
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
        if let Some(why) = posed.layout_mismatch(pose.values.len(), pose.rotations.len()) {
            return refuse(why);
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
            Some(rig @ (Rig::Gltf(_) | Rig::Usda { .. })) => {
                self.posed_rig(rig).joints.iter().map(|j| j.name.clone()).collect()
            }
        }
    }
}
