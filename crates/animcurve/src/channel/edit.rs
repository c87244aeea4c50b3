//! Key edits: insert, remove, move, change a value, rules or tangents. Each edit checks
//! first and changes nothing when it refuses; then `refresh` recomputes the tangents of the
//! keys whose neighbours changed and the spans touching them (time edits rebuild the grid).

use super::*;

impl Channel {
    fn key_index(&self, index: usize) -> Result<(), ChannelError> {
        if index < self.keys.len() {
            Ok(())
        } else {
            Err(ChannelError::NoSuchKey {
                index,
                len: self.keys.len(),
            })
        }
    }

    /// Insert a key in time order and return its index. A key at the time of an
    /// existing key goes after it (it becomes the later key of a jump); a third key
    /// at one time is refused.
    ///
    /// ```
    /// use animcurve::{Channel, Key};
    /// let mut ch = Channel::from_keys([Key::new(0.0, 0.0), Key::new(2.0, 2.0)]).unwrap();
    /// assert_eq!(ch.insert_key(Key::new(1.0, 5.0)).unwrap(), 1);
    /// assert_eq!(ch.evaluate(1.0), 5.0);
    /// ```
    pub fn insert_key(&mut self, key: Key) -> Result<usize, ChannelError> {
        let i = self.times[..self.keys.len()].partition_point(|&k| k <= key.time);
        check_key(i, &key)?;
        if i >= 2 && self.keys[i - 2].time == key.time {
            return Err(ChannelError::ThreeKeysAtTime { time: key.time });
        }
        self.keys.insert(i, key);
        self.times.insert(i, key.time);
        self.spans.insert(i, Span::default());
        self.reindex_times();
        self.refresh(i.saturating_sub(1), i + 1);
        Ok(i)
    }

    /// Remove key `index` and return it.
    pub fn remove_key(&mut self, index: usize) -> Result<Key, ChannelError> {
        self.key_index(index)?;
        let k = self.keys.remove(index);
        self.times.remove(index);
        self.spans.remove(index);
        self.reindex_times();
        if !self.keys.is_empty() {
            self.refresh(index.saturating_sub(1), index);
        } else {
            self.set_ends(None);
        }
        Ok(k)
    }

    /// Change a key's time. It must stay between its neighbours (it may land on a
    /// neighbour's time, making a jump, unless that would put three keys at one time).
    pub fn set_time(&mut self, index: usize, time: f64) -> Result<(), ChannelError> {
        self.key_index(index)?;
        let mut probe = self.keys[index];
        probe.time = time;
        check_key(index, &probe)?;
        let old = self.keys[index].time;
        let pass = |neighbour: usize| ChannelError::WouldPass {
            index,
            time: old,
            new_time: time,
            neighbour,
            neighbour_time: self.keys[neighbour].time,
        };
        if index > 0 && time < self.keys[index - 1].time {
            return Err(pass(index - 1));
        }
        if index + 1 < self.keys.len() && time > self.keys[index + 1].time {
            return Err(pass(index + 1));
        }
        // Sorted keys: any other key already at `time` is a neighbour or the one beyond it.
        let lo = index.saturating_sub(2);
        let hi = (index + 2).min(self.keys.len() - 1);
        let sharing = (lo..=hi).filter(|&j| j != index && self.keys[j].time == time).count();
        if sharing >= 2 {
            return Err(ChannelError::ThreeKeysAtTime { time });
        }
        self.keys[index].time = time;
        self.times[index] = time;
        self.reindex_times();
        self.refresh(index.saturating_sub(1), index + 1);
        Ok(())
    }

    /// Move a key to any time, re-sorting; returns its new index.
    pub fn move_key(&mut self, index: usize, time: f64) -> Result<usize, ChannelError> {
        self.key_index(index)?;
        let mut key = self.keys[index];
        key.time = time;
        check_key(index, &key)?;
        // Refuse before touching anything: a refused edit changes nothing (re-inserting a
        // removed key would land it after its twin at a jump, swapping the two).
        let at_time = self
            .keys
            .iter()
            .enumerate()
            .filter(|&(i, k)| i != index && k.time == time)
            .count();
        if at_time >= 2 {
            return Err(ChannelError::ThreeKeysAtTime { time });
        }
        self.remove_key(index)?;
        self.insert_key(key)
    }

    /// Change a key's value.
    pub fn set_value(&mut self, index: usize, value: f64) -> Result<(), ChannelError> {
        self.key_index(index)?;
        let mut probe = self.keys[index];
        probe.value = value;
        check_key(index, &probe)?;
        self.keys[index].value = value;
        self.refresh(index.saturating_sub(1), index + 1);
        Ok(())
    }

    /// Change a key's rules (tangents are recomputed; `fixed` keeps the stored slope).
    pub fn set_rules(&mut self, index: usize, rule_in: TangentRule, rule_out: TangentRule) -> Result<(), ChannelError> {
        self.key_index(index)?;
        let mut probe = self.keys[index];
        // A handle length a Blender rule set goes with the rule.
        if probe.rule_in.sets_weight() && !rule_in.sets_weight() {
            probe.weight_in = None;
        }
        if probe.rule_out.sets_weight() && !rule_out.sets_weight() {
            probe.weight_out = None;
        }
        probe.rule_in = rule_in;
        probe.rule_out = rule_out;
        check_key(index, &probe)?;
        self.keys[index] = probe;
        self.refresh(index, index);
        Ok(())
    }

    /// Set both tangents; the key's rules become `fixed`.
    pub fn set_tangents(&mut self, index: usize, tangent_in: f64, tangent_out: f64) -> Result<(), ChannelError> {
        self.key_index(index)?;
        let k = self.keys[index];
        let fixed = Key::fixed(k.time, k.value, tangent_in, tangent_out);
        check_key(index, &fixed)?;
        self.keys[index] = fixed;
        self.refresh(index, index);
        Ok(())
    }

    /// Set one side of key `index` as an animator's handle: a `fixed` slope and a handle
    /// length in time (`None`: the Hermite's third of the span); the other side stays as
    /// it was. The channel's anti-regression mode then fixes the length as for any edit.
    ///
    /// ```
    /// use animcurve::{Channel, Key};
    /// let mut ch = Channel::from_keys([Key::new(0.0, 0.0), Key::new(1.0, 1.0)]).unwrap();
    /// ch.set_handle(0, false, 0.0, Some(0.5)).unwrap();
    /// assert_eq!((ch.keys()[0].tangent_out, ch.keys()[0].weight_out), (0.0, Some(0.5)));
    /// assert!(ch.set_handle(0, false, f64::NAN, None).is_err());
    /// ```
    pub fn set_handle(
        &mut self,
        index: usize,
        incoming: bool,
        slope: f64,
        weight: Option<f64>,
    ) -> Result<(), ChannelError> {
        self.key_index(index)?;
        let mut probe = self.keys[index];
        let (rule, tangent, length) = if incoming {
            (&mut probe.rule_in, &mut probe.tangent_in, &mut probe.weight_in)
        } else {
            (&mut probe.rule_out, &mut probe.tangent_out, &mut probe.weight_out)
        };
        (*rule, *tangent, *length) = (TangentRule::Fixed, slope, weight);
        check_key(index, &probe)?;
        self.keys[index] = probe;
        self.refresh(index, index);
        Ok(())
    }

    /// Replace every key's rules (what "set all tangents to ..." does in an editor).
    pub fn set_all_rules(&mut self, rule_in: TangentRule, rule_out: TangentRule) -> Result<(), ChannelError> {
        if rule_in == TangentRule::Step {
            return Err(ChannelError::StepIncoming { index: 0 });
        }
        for k in &mut self.keys {
            k.rule_in = rule_in;
            k.rule_out = rule_out;
        }
        self.rebuild();
        Ok(())
    }

    /// The Bezier of spans `lo..=hi` where a side is weighted (kept only while some key is
    /// weighted; the list follows the keys when one comes or goes).
    fn refresh_bezier(&mut self, lo: usize, hi: usize) {
        let n = self.keys.len();
        // Weights elsewhere would have made the list: only the touched keys can bring one.
        let touched = &self.keys[lo.min(n)..(hi + 2).min(n)];
        if self.bezier.is_empty() && !touched.iter().any(Key::is_weighted) {
            return;
        }
        // The authoring mode fixes the stored weights of each weighted span first.
        let mode = self.anti_regression;
        for i in lo..=hi.min(n - 1) {
            if i + 1 >= n {
                break;
            }
            let (k0, k1) = (self.keys[i], self.keys[i + 1]);
            let duration = k1.time - k0.time;
            if !(k0.weight_out.is_some() || k1.weight_in.is_some()) || duration <= 0.0 {
                continue;
            }
            let third = duration / 3.0;
            let (start, end) = (
                k0.weight_out.unwrap_or(third) / duration,
                k1.weight_in.unwrap_or(third) / duration,
            );
            // Twice, as OpenUSD's authoring visits each segment from both its knots: in
            // the fringes one keep-ratio pass, padded, is still a hair regressive.
            let (a, b) = mode.adjust(start, end);
            let (a, b) = mode.adjust(a, b);
            if a != start {
                self.keys[i].weight_out = Some(a * duration);
            }
            if b != end {
                self.keys[i + 1].weight_in = Some(b * duration);
            }
        }
        let span = |keys: &[Key], i: usize| {
            let (k0, k1) = (&keys[i], keys.get(i + 1)?);
            let weighted = k0.weight_out.is_some() || k1.weight_in.is_some();
            let duration = k1.time - k0.time;
            (weighted && k0.rule_out != TangentRule::Step && duration > 0.0).then(|| {
                BezierSpan::new(
                    duration,
                    k0.value,
                    k0.tangent_out,
                    k0.weight_out,
                    k1.value,
                    k1.tangent_in,
                    k1.weight_in,
                )
            })
        };
        // The parts list follows the spans, entry for entry.
        let parts = |b: &Option<BezierSpan>| b.as_ref().map_or(0.0, BezierSpan::parts_per_second);
        if self.bezier.len() != n {
            self.bezier = (0..n).map(|i| span(&self.keys, i)).collect();
            self.bezier_parts = self.bezier.iter().map(parts).collect();
        } else {
            for i in lo..=hi.min(n - 1) {
                self.bezier[i] = span(&self.keys, i);
                self.bezier_parts[i] = parts(&self.bezier[i]);
            }
        }
        if !self.keys.iter().any(Key::is_weighted) {
            self.clear_bezier();
        }
    }

    /// No span weighted (until [`refresh_bezier`](Self::refresh_bezier) builds them again).
    fn clear_bezier(&mut self) {
        self.bezier.clear();
        self.bezier_parts.clear();
    }

    /// Where the end keys' rules look across a seam: only with loop tangents on, on each
    /// side whose extrapolation cycles.
    fn seams(&self) -> Seams {
        let (Some(first), Some(last)) = (self.keys.first(), self.keys.last()) else {
            return Seams::default();
        };
        let linear = Seams {
            linear_before: self.before == Extrapolation::Linear,
            linear_after: self.after == Extrapolation::Linear,
            ..Seams::default()
        };
        let period = last.time - first.time;
        if !self.loop_tangents || period <= 0.0 {
            return linear;
        }
        let p0 = self.keys.get(1).filter(|k| k.time == first.time).unwrap_or(first).value;
        let step = |mode: Extrapolation| match mode {
            Extrapolation::Cycle => Some((period, 0.0)),
            Extrapolation::CycleOffset => Some((period, last.value - p0)),
            _ => None,
        };
        Seams {
            before: step(self.before),
            after: step(self.after),
            ..linear
        }
    }

    /// The search index over key times: O(keys), so only time edits pay for it.
    fn reindex_times(&mut self) {
        self.grid = TimeGrid::build(&self.times[..self.keys.len()]);
    }

    pub(super) fn rebuild(&mut self) {
        self.times = self
            .keys
            .iter()
            .map(|k| k.time)
            .chain([f64::INFINITY; TIME_PAD])
            .collect();
        self.reindex_times();
        self.spans = vec![Span::default(); self.keys.len()];
        self.clear_bezier();
        if !self.keys.is_empty() {
            self.refresh(0, self.keys.len() - 1);
        } else {
            self.set_ends(None);
        }
    }

    /// Keys `lo..=hi` changed: recompute their tangents, the spans touching them, the ends.
    fn refresh(&mut self, lo: usize, hi: usize) {
        let n = self.keys.len();
        let hi = hi.min(n - 1);
        let seams = self.seams();
        for i in lo..=hi {
            apply_rules(&mut self.keys, i, seams);
        }
        // Across a seam the end keys see each other's neighbours: any edit may move them.
        let across = seams.any() && (lo > 0 || hi < n - 1);
        if across {
            for i in [0, n - 1] {
                apply_rules(&mut self.keys, i, seams);
            }
        }
        let hermite = |keys: &[Key], i: usize| match keys.get(i + 1) {
            Some(next) => Span::hermite(&keys[i], next),
            None => Span::constant(keys[i].value),
        };
        // Continuous keys are solved over their runs: an edit that touches a run (or the
        // neighbour a run leans on) may move the whole run.
        let near = &self.keys[lo.saturating_sub(1)..(hi + 2).min(n)];
        let ends = [self.keys[0], self.keys[n - 1]];
        let continuous = near
            .iter()
            .chain(if across { &ends[..] } else { &[] })
            .any(|k| k.rule_out == TangentRule::Continuous);
        if continuous && crate::key::solve_continuous(&mut self.keys, seams) {
            for i in 0..n {
                self.spans[i] = hermite(&self.keys, i);
            }
            self.clear_bezier();
            self.refresh_bezier(0, n - 1);
        } else {
            for i in lo.saturating_sub(1)..=hi {
                self.spans[i] = hermite(&self.keys, i);
            }
            self.refresh_bezier(lo.saturating_sub(1), hi);
            if across {
                for i in [0, n.saturating_sub(2)] {
                    self.spans[i] = hermite(&self.keys, i);
                    self.refresh_bezier(i, i);
                }
            }
        }
        let first = if n > 1 && self.keys[1].time == self.keys[0].time {
            1
        } else {
            0
        };
        let last = &self.keys[n - 1];
        self.set_ends(Some(Ends::new(
            self.keys[0].time,
            last.time,
            self.keys[first].value,
            last.value,
            self.keys[first].tangent_in,
            last.tangent_out,
        )));
    }

    /// The range's facts, with a fresh stamp for cursors' frame memos (also called when
    /// the modes change: a memo records the side's mode it was made under).
    pub(super) fn set_ends(&mut self, ends: Option<Ends>) {
        self.ends = ends;
        self.frame_stamp = FrameStamp::fresh(ends.as_ref(), &self.times[..self.keys.len()]);
    }
}
