//! The document's edits: drags (one undoable step each), rules, slopes and handles,
//! extrapolation and tangent options, adding and deleting keys, undo and redo.

use animcurve::channel::AntiRegression;
use animcurve::{AnyChannel, Channel, Extrapolation, Key, TangentRule};

use super::{refuse, Document, Refusal, Result, Snapshot};

impl Document {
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
