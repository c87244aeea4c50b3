//! Clips and their playback forms: `Clip` (fit, compress, compile, bake, play),
//! `CompiledClip`, `BakedClip`, `Player`, and the reports of fitting and compressing.

use animcurve::Playback;
use std::sync::Arc;

use animcurve::baked::BakedClip as RsBaked;
use animcurve::compiled::{CompiledClip as RsCompiled, CompiledInstance};
use animcurve::compress::{compress_clip_preferring, Prefer};
use animcurve::fit::fit_clip;
use animcurve::{AnyChannel, Clip as RsClip, Cursor, Query};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;

use crate::channels::{Channel, DETACH_ABOVE};
use crate::errors::{argument_err, err, index_err, key_err, table, type_err, zeroed_table};

/// What a fit achieved on one channel.
#[pyclass(module = "animcurve._animcurve", frozen, get_all)]
pub(crate) struct FitReport {
    channel: String,
    samples: usize,
    keys: usize,
    jumps: usize,
    max_error: f64,
    worst_time: f64,
    tolerance: f64,
    key_percent: f64,
}

#[pymethods]
impl FitReport {
    fn __repr__(&self) -> String {
        format!(
            "FitReport(channel='{}', samples={}, keys={}, max_error={}, tolerance={})",
            self.channel, self.samples, self.keys, self.max_error, self.tolerance
        )
    }
}

/// What compression achieved on one channel.
#[pyclass(module = "animcurve._animcurve", frozen, get_all)]
pub(crate) struct CompressionReport {
    channel: String,
    method: String,
    bytes: usize,
    raw_f32_bytes: usize,
    ratio: f64,
    max_error: f64,
    worst_time: f64,
}

#[pymethods]
impl CompressionReport {
    fn __repr__(&self) -> String {
        format!(
            "CompressionReport(channel='{}', method='{}', bytes={}, ratio={:.2}, max_error={})",
            self.channel, self.method, self.bytes, self.ratio, self.max_error
        )
    }
}

/// Named channels and a play range.
///
/// >>> from animcurve import Channel, Clip, Key
/// >>> clip = Clip({"x": Channel([Key(0, 0), Key(1, 1)]), "y": Channel.expression("2*t")}, range=(0.0, 1.0))
/// >>> clip.evaluate([0.0, 0.5]).tolist()
/// [[0.0, 0.0], [0.5, 1.0]]
/// >>> clip["y"].evaluate(2.0)
/// 4.0
#[pyclass(module = "animcurve._animcurve")]
pub(crate) struct Clip {
    pub(crate) inner: Arc<RsClip>,
    /// The hierarchy of the BVH it was read from, so it can be written back as BVH.
    pub(crate) bvh: Option<animcurve_io::bvh::Bvh>,
}

pub(crate) fn clip_with(inner: RsClip) -> Clip {
    Clip {
        inner: Arc::new(inner),
        bvh: None,
    }
}

#[pymethods]
impl Clip {
    #[new]
    #[pyo3(signature = (channels = None, range = None))]
    fn new(channels: Option<&Bound<'_, PyAny>>, range: Option<(f64, f64)>) -> PyResult<Clip> {
        let mut pairs: Vec<(String, AnyChannel)> = Vec::new();
        if let Some(obj) = channels {
            let items = if obj.hasattr("items")? {
                obj.call_method0("items")?
            } else {
                obj.clone()
            };
            for item in items.try_iter()? {
                let (name, ch): (String, Channel) = item?.extract()?;
                pairs.push((name, ch.inner));
            }
        }
        let range = range.unwrap_or_else(|| {
            pairs
                .iter()
                .filter_map(|(_, c)| c.key_range())
                .fold(None, |acc: Option<(f64, f64)>, r| {
                    Some(acc.map_or(r, |a| (a.0.min(r.0), a.1.max(r.1))))
                })
                .unwrap_or((0.0, 0.0))
        });
        let mut clip = RsClip::with_range(range).map_err(err)?;
        for (name, ch) in pairs {
            clip.push(name, ch).map_err(err)?;
        }
        Ok(clip_with(clip))
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
    fn __getitem__(&self, key: &Bound<'_, PyAny>) -> PyResult<Channel> {
        let index = if let Ok(i) = key.extract::<isize>() {
            let n = self.inner.len() as isize;
            let j = if i < 0 { i + n } else { i };
            if j < 0 || j >= n {
                return Err(index_err(format!(
                    "channel {i} out of range: the clip has {}",
                    animcurve::format::counted(n as usize, "channel")
                )));
            }
            j as usize
        } else {
            let name: String = key.extract()?;
            self.inner
                .index_of(&name)
                .ok_or_else(|| key_err(format!("no channel named '{name}'")))?
        };
        Ok(Channel {
            inner: self.inner.channels()[index].clone(),
        })
    }
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.names().to_vec()
    }
    /// The rotation tracks' names, in order (they are not among `names`, the channels').
    #[getter]
    fn rotation_names(&self) -> Vec<String> {
        self.inner.rotation_names().to_vec()
    }
    /// Rotation track `key`: its name, or its index.
    fn rotation(&self, key: &Bound<'_, PyAny>) -> PyResult<crate::rotations::RotationChannel> {
        let index = if let Ok(i) = key.extract::<isize>() {
            let n = self.inner.rotation_count() as isize;
            let j = if i < 0 { i + n } else { i };
            if j < 0 || j >= n {
                return Err(index_err(format!(
                    "rotation track {i} out of range: the clip has {}",
                    animcurve::format::counted(n as usize, "rotation track")
                )));
            }
            j as usize
        } else {
            let name: String = key.extract()?;
            match self.inner.track(&name) {
                Some(animcurve::Track::Rotation(r)) => r,
                Some(animcurve::Track::Scalar(_)) => {
                    return Err(key_err(format!(
                        "'{name}' is a channel, not a rotation track (use clip['{name}'])"
                    )))
                }
                None => return Err(key_err(format!("no rotation track named '{name}'"))),
            }
        };
        Ok(crate::rotations::RotationChannel {
            inner: self.inner.rotations()[index].clone(),
        })
    }
    /// This clip with `track` added as a rotation track called `name`.
    fn with_rotation(&self, name: String, track: crate::rotations::RotationChannel) -> PyResult<Clip> {
        let mut clip = (*self.inner).clone();
        clip.push_rotation(name, track.inner).map_err(err)?;
        Ok(Clip {
            inner: Arc::new(clip),
            bvh: self.bvh.clone(),
        })
    }
    /// Every rotation track at every time: an array (times, tracks, 4) of `w x y z`.
    fn evaluate_rotations<'py>(&self, py: Python<'py>, times: Vec<f64>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let tracks = self.inner.rotations();
        let mut out = table(times.len(), tracks.len() * 4)?;
        for &t in &times {
            for track in tracks {
                let q = track.evaluate(t);
                out.extend([q.w, q.x, q.y, q.z]);
            }
        }
        PyArray1::from_vec(py, out).reshape([times.len(), tracks.len(), 4])
    }
    /// For a clip read from BVH: the same motion with each rotating joint's angles as one
    /// rotation track (`joint.rotation`, a key per frame, slerped) and its translations as
    /// channels, the layout `animcurve pose` plays with the BVH as the rig.
    fn to_rotation_tracks(&self) -> PyResult<Clip> {
        let b = self
            .bvh
            .as_ref()
            .ok_or_else(|| err("only a clip read from a BVH file has a hierarchy to make rotation tracks from"))?;
        let times: Vec<f64> = b.frame_times();
        let (_, tracks) = b.rig().rotation_clip(&self.inner, &times).map_err(err)?;
        Ok(Clip {
            inner: Arc::new(tracks),
            bvh: None,
        })
    }
    /// The same motion with each rotation track (a glTF's `node.rotation`) as its rotation
    /// vector: channels `node.rotvec.x/y/z` in radians, sampled at least `rate` times a
    /// second over the track's keys, linear between, what `compress` holds (each component
    /// within `rotation_tolerance / sqrt(3)`, so every sample's rotation is within it). A
    /// glTF's nodes play them (`animcurve pose`, `view`, a glTF export with the file as rig).
    #[pyo3(signature = (rate = 60.0))]
    fn to_rotation_vectors(&self, rate: f64) -> PyResult<Clip> {
        animcurve::fit::check_rate(rate).map_err(argument_err)?;
        let vectors = animcurve::rig::rotation_tracks_as_vectors(&self.inner, 1.0 / rate).map_err(err)?;
        Ok(Clip {
            inner: Arc::new(vectors),
            bvh: self.bvh.clone(),
        })
    }
    #[getter]
    fn range(&self) -> (f64, f64) {
        self.inner.range()
    }
    fn __repr__(&self) -> String {
        match self.inner.rotation_count() {
            0 => format!(
                "Clip({}, range={:?})",
                animcurve::format::counted(self.inner.len(), "channel"),
                self.inner.range()
            ),
            r => format!(
                "Clip({}, range={:?})",
                animcurve::rig::channels_and_tracks(self.inner.len(), r),
                self.inner.range()
            ),
        }
    }
    /// Values at `times` as an array of shape (len(times), len(clip)).
    fn evaluate<'py>(&self, py: Python<'py>, times: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let np = py.import("numpy")?;
        let arr: PyReadonlyArrayDyn<'py, f64> = np
            .call_method1("ascontiguousarray", (times, "float64"))?
            .call_method1("ravel", ())?
            .extract()?;
        let ts = arr.as_slice().map_err(|_| type_err("expected an array of times"))?;
        let n = self.inner.len();
        let clip = &self.inner;
        let mut out = table(ts.len(), n)?;
        let run = || {
            let mut cursors = vec![Cursor::default(); n];
            for &t in ts {
                for (ch, cur) in clip.channels().iter().zip(cursors.iter_mut()) {
                    out.push(ch.sample(t, Query::Value, cur));
                }
            }
            out
        };
        let out = if ts.len() * n > DETACH_ABOVE {
            py.detach(run)
        } else {
            run()
        };
        PyArray1::from_vec(py, out).reshape([ts.len(), n])
    }
    /// Write the clip, in the format the extension names: .anim (keyframe channels; plain
    /// ones as a course file, its channels by index, with a `UserWarning` when that leaves
    /// their names out), .acz (compressed), .bvh (clips read from BVH), .glb / .gltf (the
    /// nodes of `rig`, or a BVH clip's own hierarchy; over `range`, default the clip's;
    /// keys with tangents, or with `rate` the clip sampled into LINEAR samplers, for
    /// importers that drop tangents, as Blender's does), .usda (splines at
    /// `time_codes_per_second`; with a `rig`, the rig as a UsdSkel skeleton sampled `rate`
    /// times a second, default the clip's own sample rate, else 30); any other extension
    /// is refused, and so is an option the format does not use.
    #[pyo3(signature = (path, rig = None, range = None, time_codes_per_second = 24.0, rate = None))]
    fn save(
        &self,
        path: std::path::PathBuf,
        rig: Option<PyRef<'_, crate::rigs::Rig>>,
        range: Option<(f64, f64)>,
        time_codes_per_second: f64,
        rate: Option<f64>,
    ) -> PyResult<()> {
        let options = crate::formats::SaveOptions {
            rig: rig.as_deref(),
            range,
            time_codes_per_second,
            rate,
        };
        crate::formats::save(self, &path, &options)
    }
    /// Fit keyframes to every scalar channel: returns (clip, reports). Rotation tracks and
    /// markers are kept as they are (`animcurve fit --rotations quaternion` fits tracks).
    #[pyo3(signature = (tolerance, rotation_tolerance = None, rate = 60.0))]
    fn fit(
        &self,
        py: Python<'_>,
        tolerance: f64,
        rotation_tolerance: Option<f64>,
        rate: f64,
    ) -> PyResult<(Clip, Vec<FitReport>)> {
        animcurve::fit::check_accuracy(tolerance, rotation_tolerance, rate).map_err(argument_err)?;
        let clip = self.inner.clone();
        let (fitted, reports) = py
            .detach(|| {
                fit_clip(
                    &clip,
                    animcurve::fit::tolerance_by_name(tolerance, rotation_tolerance),
                    1.0 / rate,
                    |_| {},
                )
            })
            .map_err(err)?;
        let reports = self
            .inner
            .names()
            .iter()
            .zip(reports)
            .map(|(n, r)| FitReport {
                channel: n.clone(),
                samples: r.samples,
                keys: r.keys,
                jumps: r.jumps,
                max_error: r.max_error,
                worst_time: r.worst_time,
                tolerance: r.tolerance,
                key_percent: r.key_percent(),
            })
            .collect();
        Ok((
            Clip {
                inner: Arc::new(fitted),
                bvh: self.bvh.clone(),
            },
            reports,
        ))
    }
    /// Compress every channel: returns (clip, reports). `prefer="playback"` leaves out the
    /// resampled methods, so a player decodes each frame as one row (somewhat larger).
    /// `rotation_tolerance` (default: `tolerance`) is for channels named `...rotation` (a
    /// BVH's, in its degrees) and for rotation vectors' components (`.rotvec.`, each within
    /// it over sqrt(3)), in their own unit: radians for `to_rotation_vectors()`'s.
    #[pyo3(signature = (tolerance, rotation_tolerance = None, rate = 60.0, prefer = "size"))]
    fn compress(
        &self,
        py: Python<'_>,
        tolerance: f64,
        rotation_tolerance: Option<f64>,
        rate: f64,
        prefer: &str,
    ) -> PyResult<(Clip, Vec<CompressionReport>)> {
        let prefer = match prefer {
            "size" => Prefer::Size,
            "playback" => Prefer::Playback,
            other => return Err(err(format!("prefer: expected 'size' or 'playback', found '{other}'"))),
        };
        animcurve::fit::check_accuracy(tolerance, rotation_tolerance, rate).map_err(argument_err)?;
        animcurve_io::acz::refuse_rotation_tracks("Clip.compress", &self.inner)
            .map_err(|e| err(format!("{e}; in Python, Clip.to_rotation_vectors() first")))?;
        let clip = self.inner.clone();
        let packed = py
            .detach(|| {
                compress_clip_preferring(
                    &clip,
                    animcurve::fit::tolerance_by_name(tolerance, rotation_tolerance),
                    1.0 / rate,
                    prefer,
                    |_| {},
                )
            })
            .map_err(err)?;
        let reports = packed
            .names()
            .iter()
            .zip(packed.channels())
            .filter_map(|(n, c)| match c {
                AnyChannel::Compressed(cc) => {
                    let r = cc.report();
                    Some(CompressionReport {
                        channel: n.clone(),
                        method: r.method.to_string(),
                        bytes: r.bytes,
                        raw_f32_bytes: r.raw_f32_bytes,
                        ratio: r.ratio(),
                        max_error: r.max_error,
                        worst_time: cc.timing().0 + r.worst_sample as f64 * cc.timing().1,
                    })
                }
                _ => None,
            })
            .collect();
        Ok((
            Clip {
                inner: Arc::new(packed),
                bvh: self.bvh.clone(),
            },
            reports,
        ))
    }
    /// The read-only playback form.
    fn compile(&self) -> CompiledClip {
        let compiled = RsCompiled::compile(&self.inner);
        let ctx = compiled.instance();
        CompiledClip {
            inner: Arc::new(compiled),
            ctx,
        }
    }
    /// Sample into poses at `rate` frames per second.
    fn bake(&self, rate: f64) -> PyResult<BakedClip> {
        Ok(BakedClip {
            inner: RsBaked::bake(&self.inner, rate).map_err(err)?,
        })
    }
    /// For a clip read from BVH: each joint's three rotation channels as one rotation track
    /// (a key per frame, slerped), by `joint.rotation`, with the Euler order it was listed in
    /// (intrinsic, e.g. "ZXY"). Empty for other clips.
    fn rotation_tracks(&self) -> PyResult<Vec<(String, String, crate::rotations::RotationChannel)>> {
        let Some(b) = &self.bvh else { return Ok(Vec::new()) };
        Ok(b.rotation_tracks()
            .map_err(crate::errors::format_err)?
            .into_iter()
            .map(|t| {
                (
                    t.name,
                    t.order.to_string(),
                    crate::rotations::RotationChannel { inner: t.channel },
                )
            })
            .collect())
    }
    /// A player of this clip with its own time, speed and mode ("once", "loop", "pingpong").
    #[pyo3(signature = (speed = 1.0, mode = "once"))]
    fn player(&self, speed: f64, mode: &str) -> PyResult<crate::players::Player> {
        crate::players::Player::of(self.inner.clone(), speed, mode)
    }
    /// The same clip with a named marker at clip time `time` (within the range).
    fn with_marker(&self, name: String, time: f64) -> PyResult<Clip> {
        let mut inner = (*self.inner).clone();
        inner.add_marker(name, time).map_err(err)?;
        Ok(Clip {
            inner: Arc::new(inner),
            bvh: self.bvh.clone(),
        })
    }
    /// The markers as (name, time), in time order.
    #[getter]
    fn markers(&self) -> Vec<(String, f64)> {
        self.inner.markers().iter().map(|m| (m.name.clone(), m.time)).collect()
    }
}

/// The compiled playback form (f32 values), with one instance's context inside. The
/// tables are shared (mixer layers hold the same ones, not copies).
#[pyclass(module = "animcurve._animcurve")]
pub(crate) struct CompiledClip {
    pub(crate) inner: Arc<RsCompiled>,
    pub(crate) ctx: CompiledInstance,
}

#[pymethods]
impl CompiledClip {
    /// Values at `times` as float32, shape (len(times), values): one column per channel,
    /// then four (`w x y z`, unit) per rotation track.
    fn sample<'py>(&mut self, py: Python<'py>, times: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.inner.columns();
        let mut out = zeroed_table(times.len(), n)?;
        for (row, &t) in out.chunks_mut(n.max(1)).zip(&times) {
            self.inner.pose_at(t, &mut self.ctx, row).map_err(err)?;
        }
        PyArray1::from_vec(py, out).reshape([times.len(), n])
    }
    /// Bytes of the shared tables.
    #[getter]
    fn bytes(&self) -> usize {
        self.inner.bytes()
    }
    /// How times before and after the play range play: "cycle" or "bounce" (folded into
    /// the range from their copy) or "exact" (every channel evaluated in f64).
    #[getter]
    fn fold_modes(&self) -> (&'static str, &'static str) {
        let word = |m: animcurve::compiled::FoldMode| match m {
            animcurve::compiled::FoldMode::Cycle => "cycle",
            animcurve::compiled::FoldMode::Bounce => "bounce",
            animcurve::compiled::FoldMode::None => "exact",
        };
        let (before, after) = self.inner.fold_modes();
        (word(before), word(after))
    }
}

/// A clip baked into poses (frames x channels, float32).
#[pyclass(module = "animcurve._animcurve")]
pub(crate) struct BakedClip {
    pub(crate) inner: RsBaked,
}

#[pymethods]
impl BakedClip {
    #[getter]
    fn frames(&self) -> usize {
        self.inner.frames()
    }
    #[getter]
    fn rate(&self) -> f64 {
        self.inner.rate()
    }
    /// The frames as a (frames, channels) float32 array.
    fn to_numpy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.inner.len();
        let data: Vec<f32> = (0..self.inner.frames())
            .flat_map(|f| self.inner.frame(f).unwrap_or(&[]).to_vec())
            .collect();
        PyArray1::from_vec(py, data).reshape([self.inner.frames(), n])
    }
    /// Values at `times` (the two nearest frames interpolated; rotation tracks' four
    /// columns `w x y z` normalized after, an nlerp), shape (len(times), values).
    fn sample<'py>(&self, py: Python<'py>, times: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.inner.len();
        let mut out = zeroed_table(times.len(), n)?;
        for (row, &t) in out.chunks_mut(n.max(1)).zip(&times) {
            self.inner.sample(t, row);
        }
        PyArray1::from_vec(py, out).reshape([times.len(), n])
    }
    /// Back to a clip of raw channels.
    fn to_clip(&self) -> PyResult<Clip> {
        Ok(clip_with(self.inner.to_clip().map_err(err)?))
    }
}
