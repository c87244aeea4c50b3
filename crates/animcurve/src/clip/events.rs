//! Markers (named times on a clip) and the events a player's step crosses.
//!
//! A player moves its *position* (clip seconds before the play mode maps it); a marker
//! at clip time `m` sits at every position the play mode maps to `m`: once for
//! [`PlayMode::Once`], at `m + k L` for [`PlayMode::Loop`] (`L` the range's length), and
//! on both legs of every ping-pong cycle. A step from position `p0` to `p1` reports each
//! of those positions in `(p0, p1]` (forward) or `[p1, p0)` (backward) exactly once, in
//! the order play passes them (markers at one time in the clip's marker order), so
//! consecutive steps never report a marker twice or miss one, however long the step. A
//! marker at the very position play starts from is not reported until play comes back to
//! it. A ping-pong turn at a marker on the range's end reports it once.

use super::{Clip, PlayMode};

/// A named time on a clip (footstep, sound cue, hit frame).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// The marker's name.
    pub name: String,
    /// Its clip time (seconds).
    pub time: f64,
}

/// A marker a step crossed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// Which marker (its index in [`Clip::markers`]).
    pub marker: usize,
    /// The marker's clip time.
    pub time: f64,
    /// The player position where play crossed it.
    pub position: f64,
}

/// More events in one step than a caller asked to collect (a step of many thousand
/// loops of a clip full of markers): nothing was collected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "this step may cross up to {found} markers, more than the limit of {limit}; take shorter steps or raise the limit"
)]
pub struct TooManyEvents {
    /// At most how many the step crosses.
    pub found: u64,
    /// The limit given.
    pub limit: u64,
}

/// Every position (relative to the range start) in `lo..hi` that `keep` accepts where a
/// marker at clip-relative time `m` (`0 <= m <= L`) sits under a play mode, each once.
fn occurrences(
    mode: PlayMode,
    length: f64,
    m: f64,
    (lo, hi): (f64, f64),
    keep: impl Fn(f64) -> bool,
    out: &mut Vec<f64>,
) {
    let start = out.len();
    let mut add = |x: f64| {
        if keep(x) {
            out.push(x);
        }
    };
    match mode {
        _ if length <= 0.0 => add(m),
        PlayMode::Once => add(m),
        PlayMode::Loop => {
            // k from just below the first to just above the last; `keep` decides.
            let mut k = ((lo - m) / length).floor() - 1.0;
            let last = ((hi - m) / length).ceil() + 1.0;
            while k <= last {
                add(m + k * length);
                k += 1.0;
            }
        }
        PlayMode::PingPong => {
            // |x| in cycles of 2L: forward legs at 2kL + m, backward legs at 2(k+1)L - m;
            // negative positions mirror positive ones (the play time is symmetric).
            let cycle = 2.0 * length;
            let mut legs = |a: f64, b: f64, sign: f64| {
                let mut k = (a / cycle).floor() - 1.0;
                let last = (b / cycle).ceil() + 1.0;
                while k <= last {
                    if k >= 0.0 {
                        add(sign * (k * cycle + m));
                        add(sign * ((k + 1.0) * cycle - m));
                    }
                    k += 1.0;
                }
            };
            if hi >= 0.0 {
                legs(lo.max(0.0), hi, 1.0);
            }
            if lo <= 0.0 {
                legs((-hi).max(0.0), -lo, -1.0);
            }
        }
    }
    // A turn at the marker (m = 0 or m = L) or the start's mirror gives one place twice.
    out[start..].sort_by(f64::total_cmp);
    let mut kept = start;
    for i in start..out.len() {
        if kept == start || out[i] != out[kept - 1] {
            out[kept] = out[i];
            kept += 1;
        }
    }
    out.truncate(kept);
}

/// At most how many places a marker has in a span of positions `span` long.
fn most_places(mode: PlayMode, length: f64, span: f64) -> f64 {
    match mode {
        _ if length <= 0.0 => 1.0,
        PlayMode::Once => 1.0,
        PlayMode::Loop => span / length + 2.0,
        PlayMode::PingPong => 2.0 * (span / length + 2.0),
    }
}

impl Clip {
    /// The clip's markers, in time order (markers at one time in the order added).
    pub fn markers(&self) -> &[Marker] {
        &self.markers
    }

    /// `source`'s markers as this clip's: a clip made from `source`'s channels over its
    /// range (a fit, a compression, a conversion) keeps its named times.
    pub fn keep_markers_of(&mut self, source: &Clip) {
        debug_assert_eq!(self.range, source.range);
        self.markers = source.markers.clone();
    }

    /// Add a marker at clip time `time` (within the clip's range); returns its index. A
    /// time that is not finite or outside the range is refused, saying which.
    pub fn add_marker(&mut self, name: impl Into<String>, time: f64) -> Result<usize, super::ClipError> {
        let (start, end) = self.range;
        if !(time.is_finite() && time >= start && time <= end) {
            return Err(super::ClipError::BadMarker(format!(
                "a marker's time must lie in the clip's range [{start}, {end}], found {time}"
            )));
        }
        let at = self.markers.partition_point(|m| m.time <= time);
        self.markers.insert(
            at,
            Marker {
                name: name.into(),
                time,
            },
        );
        Ok(at)
    }

    /// Add every one of `markers` (name, time), in any order (equal times keep theirs):
    /// put in time order first, so that each goes in at the end (added one by one out of
    /// order, each would move the ones after it). The first refused, as [`add_marker`]
    /// refuses, is named in the error; the ones before it are added.
    ///
    /// [`add_marker`]: Self::add_marker
    pub fn add_markers(&mut self, mut markers: Vec<(String, f64)>) -> Result<(), super::ClipError> {
        markers.sort_by(|a, b| a.1.total_cmp(&b.1));
        for (name, time) in markers {
            self.add_marker(name.clone(), time)
                .map_err(|e| super::ClipError::BadMarker(format!("marker '{name}': {e}")))?;
        }
        Ok(())
    }

    /// Every marker crossed moving from position `from` to `to` under `mode`, in the
    /// order play passes them (see the module notes), handed to `each`; returns how many.
    /// A step that would cross more than `limit` is refused before anything is reported
    /// (so a huge step cannot hang or allocate without bound).
    pub fn crossed_markers(
        &self,
        mode: PlayMode,
        from: f64,
        to: f64,
        limit: u64,
        mut each: impl FnMut(Event),
    ) -> Result<u64, TooManyEvents> {
        if !(from.is_finite() && to.is_finite()) || from == to || self.markers.is_empty() {
            return Ok(0);
        }
        let (start, end) = self.range;
        let length = end - start;
        let forward = to > from;
        let (lo, hi) = if forward {
            (from - start, to - start)
        } else {
            (to - start, from - start)
        };
        let bound = self.markers.len() as f64 * most_places(mode, length, hi - lo);
        if bound > limit as f64 {
            return Err(TooManyEvents {
                found: bound.min(u64::MAX as f64) as u64,
                limit,
            });
        }
        let mut all: Vec<(f64, usize)> = Vec::new();
        let mut places = Vec::new();
        for (i, marker) in self.markers.iter().enumerate() {
            places.clear();
            let m = marker.time - start;
            if forward {
                occurrences(mode, length, m, (lo, hi), |x| lo < x && x <= hi, &mut places);
            } else {
                occurrences(mode, length, m, (lo, hi), |x| lo <= x && x < hi, &mut places);
            }
            all.extend(places.iter().map(|&x| (x, i)));
        }
        // In the order play passes them; one place's markers in marker order.
        all.sort_by(|a, b| {
            let by_place = if forward {
                a.0.total_cmp(&b.0)
            } else {
                b.0.total_cmp(&a.0)
            };
            by_place.then(a.1.cmp(&b.1))
        });
        for &(x, i) in &all {
            each(Event {
                marker: i,
                time: self.markers[i].time,
                position: start + x,
            });
        }
        Ok(all.len() as u64)
    }
}
