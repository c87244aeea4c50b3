//! A compressed clip kept compressed in memory for playback, decoded a whole frame at a time.
//!
//! [`PackedClip::new`] takes a clip of compressed channels (what `compress_clip` or an `.acz`
//! file gives). Every method but `raw32`, `raw64` and `constant` stores its samples as
//! `min + step * index`; the channels sampled alike are laid out as *rows*: per segment of 32
//! samples, a header for each channel (the first index, the step into it, a bit width), then
//! one row per later sample holding every channel's second difference in that channel's width
//! for the segment. Smooth motion has small second differences, so this stays near the size of
//! the file's Rice code, while a frame is one row: a fixed-width read and two additions per
//! channel, four channels at a time. `resampled` channels keep their kept samples as rows too,
//! one set per stride; channels with one stride share their spans, so a frame computes the
//! cubic's weights once for them. [`Prefer::Playback`](crate::compress::Prefer) leaves the
//! resampled methods out when compressing, so every frame is one row.
//!
//! Each playing instance owns a [`PackedInstance`] (through [`Playback`](crate::runtime::Playback)): where it is in the rows (and spans). Playing
//! forward steps a row per frame; any other jump starts at a segment's headers (every segment's
//! position is stored), so a random time costs at most 31 row steps.
//!
//! The values are exactly the channels' own: `decode` gives the same bits as
//! [`AnyChannel::evaluate`](crate::AnyChannel::evaluate) on the clip it was built from, for
//! every time (extrapolation included; a time outside the range decodes the group at the time
//! the channel's mode maps it to). The AVX2 paths and their scalar twins give the same bits.
//!
//! ```
//! use animcurve::compress::compress;
//! use animcurve::packed::PackedClip;
//! use animcurve::Clip;
//! let mut clip = Clip::new((0.0, 2.0));
//! for k in 0..3 {
//!     let v: Vec<f64> = (0..120).map(|i| (i as f64 * 0.05 * (k + 1) as f64).sin() * 30.0).collect();
//!     clip.push(format!("c{k}"), compress(0.0, 1.0 / 60.0, &v, 0.01).unwrap()).unwrap();
//! }
//! let packed = PackedClip::new(&clip);
//! use animcurve::runtime::Playback;
//! let mut instance = packed.instance();
//! let mut frame = [0.0; 3];
//! for f in 0..120 {
//!     let t = f as f64 / 60.0;
//!     packed.pose_at(t, &mut instance, &mut frame).unwrap();
//!     for (c, ch) in clip.channels().iter().enumerate() {
//!         assert_eq!(frame[c].to_bits(), ch.evaluate(t).to_bits());
//!     }
//! }
//! assert!(packed.bytes() < 3 * 120 * 4, "smaller than f32 samples");
//! ```

mod kept;
mod rows;
#[cfg(target_arch = "x86_64")]
mod simd;

pub(crate) use kept::*;
pub(crate) use rows::*;

use crate::clip::{AnyChannel, ClipError};
use crate::compressed::{sample_position, CompressedChannel};
use crate::extrapolation::{evaluate_extrapolated, Ends, Extrapolation, KeyRange, Query};
use crate::runtime::PlaybackError;
use std::sync::atomic::AtomicU64;

/// Indices per segment.
pub(crate) const SEGMENT: usize = 32;
/// Bits of a header's width field (the width less one).
pub(crate) const WIDTH_BITS: u32 = 6;
/// The widest field written (the bit writer's limit; wider channels are kept as they are).
pub(crate) const MAX_FIELD: u32 = 40;
pub(crate) const NOWHERE: u32 = u32::MAX;

/// How a group's channels are sampled.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Timing {
    pub(crate) start: f64,
    pub(crate) period: f64,
    pub(crate) count: usize,
}

impl Timing {
    pub(crate) fn end(&self) -> f64 {
        self.start + (self.count - 1) as f64 * self.period
    }

    #[inline(always)]
    pub(crate) fn position(&self, local: f64) -> (usize, f64) {
        sample_position(self.start, self.period, self.count, local)
    }
}

/// What times outside the sampled range need (the channel's `Ends` less its timing).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Outside {
    pub(crate) p0: f64,
    pub(crate) p1: f64,
    pub(crate) slope_before: f64,
    pub(crate) slope_after: f64,
    pub(crate) before: Extrapolation,
    pub(crate) after: Extrapolation,
}

impl Outside {
    pub(crate) fn of(c: &CompressedChannel) -> Option<Outside> {
        let e = KeyRange::ends(c)?;
        let (before, after) = c.extrapolation();
        Some(Outside {
            p0: e.p0,
            p1: e.p1,
            slope_before: e.slope_before,
            slope_after: e.slope_after,
            before,
            after,
        })
    }

    /// The same `Ends` the channel has (built by the same constructor from the same numbers).
    pub(crate) fn ends(&self, timing: &Timing) -> Ends {
        Ends::new(
            timing.start,
            timing.end(),
            self.p0,
            self.p1,
            self.slope_before,
            self.slope_after,
        )
    }
}

/// A set of channels decoded together (the rows, or a kept group): what a channel of it
/// needs to be evaluated on its own through the shared extrapolation mapping.
pub(crate) trait Lanes {
    type State;
    fn outside(&self, lane: usize) -> Outside;
    /// Every lane at sample `s` and fraction `u` into `values[lane]`.
    fn decode_lanes(&self, count: usize, st: &mut Self::State, s: usize, u: f64, values: &mut [f64]);
    fn scratch(st: &mut Self::State) -> &mut Scratch;
}

/// One channel of a `Lanes` as a `KeyRange`: a time in the range decodes the whole set
/// there once (channels with the same modes map to the same time) and reads this lane.
pub(crate) struct LaneView<'a, L> {
    pub(crate) lanes: &'a L,
    pub(crate) timing: &'a Timing,
    pub(crate) lane: usize,
}

impl<L: Lanes> KeyRange for LaneView<'_, L> {
    type Cursor = L::State;
    fn ends(&self) -> Option<Ends> {
        Some(self.lanes.outside(self.lane).ends(self.timing))
    }
    fn in_range(&self, local: f64, _: Query, st: &mut L::State) -> f64 {
        let (s, u) = self.timing.position(local);
        let key = Some((s, u.to_bits()));
        if L::scratch(st).at != key {
            let mut values = std::mem::take(&mut L::scratch(st).values);
            self.lanes.decode_lanes(self.timing.count, st, s, u, &mut values);
            let scratch = L::scratch(st);
            scratch.values = values;
            scratch.at = key;
        }
        L::scratch(st).values[self.lane]
    }
}

impl Lanes for Rows {
    type State = GridState;
    fn outside(&self, lane: usize) -> Outside {
        self.cold[lane].outside
    }
    fn decode_lanes(&self, count: usize, st: &mut GridState, s: usize, u: f64, values: &mut [f64]) {
        self.decode(&mut st.rows, count, s, u, values, true)
    }
    fn scratch(st: &mut GridState) -> &mut Scratch {
        &mut st.scratch
    }
}

/// A `constant` channel as a `KeyRange`: what `CompressedChannel` gives for it (equal ends,
/// zero slopes, and `v + u (v - v)` between samples).
pub(crate) struct ConstantView<'a> {
    pub(crate) value: f64,
    pub(crate) timing: &'a Timing,
}

impl KeyRange for ConstantView<'_> {
    type Cursor = ();
    fn ends(&self) -> Option<Ends> {
        let v = self.value;
        Some(Ends::new(self.timing.start, self.timing.end(), v, v, 0.0, 0.0))
    }
    fn in_range(&self, local: f64, _: Query, _: &mut ()) -> f64 {
        let (_, u) = self.timing.position(local);
        held(self.value, u)
    }
}

/// Channels sampled alike (same start, period and count).
#[derive(Clone, Debug)]
pub(crate) struct Group {
    pub(crate) timing: Timing,
    pub(crate) rows: Rows,
    pub(crate) kept: Vec<KeptGroup>,
    /// Constant channels: where they go, their value, and their extrapolation modes.
    pub(crate) constant_outs: Vec<usize>,
    pub(crate) constant_values: Vec<f64>,
    pub(crate) constant_modes: Vec<(Extrapolation, Extrapolation)>,
    /// `raw32` and `raw64` channels (and any too wide for the rows), read as they are.
    pub(crate) direct: Vec<(usize, CompressedChannel)>,
}

/// A clip's compressed channels kept compressed for whole-frame playback (module notes).
#[derive(Clone, Debug)]
pub struct PackedClip {
    pub(crate) channels: usize,
    pub(crate) groups: Vec<Group>,
    /// Channels of other kinds (and empty ones), evaluated as they are.
    pub(crate) others: Vec<(usize, AnyChannel)>,
    pub(crate) id: u64,
}

/// One playing instance's bookkeeping for a [`PackedClip`]: where it is in each group's
/// rows and spans.
#[derive(Clone, Debug, Default)]
pub struct PackedInstance {
    pub(crate) id: u64,
    pub(crate) groups: Vec<(GridState, Vec<KeptState>)>,
}

/// The former name of [`PackedInstance`].
#[deprecated(
    since = "0.2.0",
    note = "renamed `PackedInstance`: every playback form calls its per-instance state an instance"
)]
pub type PackedCursor = PackedInstance;

impl PackedInstance {
    /// Bytes this cursor holds.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<PackedInstance>()
            + self
                .groups
                .iter()
                .map(|(grid, kept)| {
                    grid.rows.bytes() + 8 * grid.scratch.values.len() + kept.iter().map(KeptState::bytes).sum::<usize>()
                })
                .sum::<usize>()
    }
}

pub(crate) static NEXT_ID: AtomicU64 = AtomicU64::new(1);

impl PackedClip {
    /// Number of channels (the frame length `decode` fills).
    pub fn len(&self) -> usize {
        self.channels
    }

    /// True without channels.
    pub fn is_empty(&self) -> bool {
        self.channels == 0
    }

    /// A cursor for one playing instance (shareable clip, one cursor each).
    #[deprecated(since = "0.2.0", note = "use `Playback::instance`")]
    pub fn cursor(&self) -> PackedInstance {
        self.new_instance()
    }

    fn new_instance(&self) -> PackedInstance {
        PackedInstance {
            id: self.id,
            groups: self
                .groups
                .iter()
                .map(|g| {
                    let kept = g.kept.iter().map(|k| KeptState::new(k.rows.out.len())).collect();
                    let n = g.rows.out.len();
                    let grid = GridState {
                        rows: RowState::new(n),
                        scratch: Scratch::new(n),
                    };
                    (grid, kept)
                })
                .collect(),
        }
    }

    /// Bytes held in memory: the rows and streams, every channel's description, and the
    /// channels kept as they are.
    pub fn bytes(&self) -> usize {
        use std::mem::size_of;
        let mut total = size_of::<PackedClip>();
        for g in &self.groups {
            total += size_of::<Group>() + g.rows.bytes();
            total += g.kept.iter().map(KeptGroup::bytes).sum::<usize>();
            total += g.constant_outs.len() * (2 * 8 + size_of::<(Extrapolation, Extrapolation)>());
            for (_, c) in &g.direct {
                total += size_of::<(usize, CompressedChannel)>() + c.bytes();
            }
        }
        total + self.others.iter().map(|(_, c)| size_of_val(c)).sum::<usize>()
    }

    /// Every channel at `t` into `frame` (one value per channel, in the clip's order),
    /// moving `cursor` there. A cursor made for another clip is reset first.
    #[deprecated(
        since = "0.2.0",
        note = "use `Playback::pose_at(t, instance, frame)`, the one shape of every playback form"
    )]
    pub fn decode(&self, t: f64, cursor: &mut PackedInstance, frame: &mut [f64]) -> Result<(), ClipError> {
        self.decode_into(t, cursor, frame).map_err(|e| match e {
            PlaybackError::WrongLength { what, expected, found } => ClipError::WrongLength { what, expected, found },
        })
    }

    #[inline(always)]
    fn decode_into(&self, t: f64, cursor: &mut PackedInstance, frame: &mut [f64]) -> Result<(), PlaybackError> {
        PlaybackError::check("the frame", self.channels, frame.len())?;
        if cursor.id != self.id || cursor.groups.len() != self.groups.len() {
            *cursor = self.new_instance();
        }
        for (g, (grid, kept)) in self.groups.iter().zip(cursor.groups.iter_mut()) {
            let timing = &g.timing;
            // Inside the sampled range every extrapolation mode is the identity (the test
            // evaluate_extrapolated makes first); outside, each channel maps on its own.
            if !(t > timing.start && t < timing.end()) {
                grid.scratch.at = None;
                for (lane, &out) in g.rows.out.iter().enumerate() {
                    let o = g.rows.cold[lane].outside;
                    let view = LaneView {
                        lanes: &g.rows,
                        timing,
                        lane,
                    };
                    frame[out] = evaluate_extrapolated(&view, o.before, o.after, t, Query::Value, grid);
                }
                for (group, st) in g.kept.iter().zip(kept.iter_mut()) {
                    st.scratch.at = None;
                    for (lane, &out) in group.rows.out.iter().enumerate() {
                        let o = group.rows.cold[lane].outside;
                        let view = LaneView {
                            lanes: group,
                            timing,
                            lane,
                        };
                        frame[out] = evaluate_extrapolated(&view, o.before, o.after, t, Query::Value, st);
                    }
                }
                for (c, &out) in g.constant_outs.iter().enumerate() {
                    let view = ConstantView {
                        value: g.constant_values[c],
                        timing,
                    };
                    let (before, after) = g.constant_modes[c];
                    frame[out] = evaluate_extrapolated(&view, before, after, t, Query::Value, &mut ());
                }
                for (out, c) in &g.direct {
                    frame[*out] = c.evaluate(t);
                }
                continue;
            }
            let (s, u) = timing.position(t);
            g.rows.decode(&mut grid.rows, timing.count, s, u, frame, false);
            for (group, st) in g.kept.iter().zip(kept.iter_mut()) {
                group.prepare(timing.count, st, s, u);
            }
            write_kept(&g.kept, kept, frame);
            for (&out, &v) in g.constant_outs.iter().zip(&g.constant_values) {
                frame[out] = held(v, u);
            }
            for (out, c) in &g.direct {
                frame[*out] = c.value_between(s, u);
            }
        }
        for (out, c) in &self.others {
            frame[*out] = c.evaluate(t);
        }
        Ok(())
    }
}

impl crate::runtime::Playback for PackedClip {
    type Instance = PackedInstance;
    type Value = f64;

    fn channels(&self) -> usize {
        self.channels
    }

    fn instance(&self) -> PackedInstance {
        self.new_instance()
    }

    fn pose_at(&self, t: f64, instance: &mut PackedInstance, pose: &mut [f64]) -> Result<(), PlaybackError> {
        self.decode_into(t, instance, pose)
    }
}
