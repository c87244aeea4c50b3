//! Keys and tangent rules.
//!
//! A [`Key`] is a time, a value, an incoming and an outgoing tangent (slopes, value
//! per second) and an incoming and an outgoing [`TangentRule`]. Rules other than
//! `fixed` compute the tangent from the neighbouring keys; the channel applies them
//! whenever keys change, so a key's stored tangents are always the ones in force.
//!
//! ```
//! use animcurve::{Channel, Key, TangentRule};
//! let ch = Channel::from_keys([
//!     Key::new(0.0, 0.0),
//!     Key::new(1.0, 1.0),
//!     Key::new(3.0, 2.0),
//! ]).unwrap();
//! // smooth: (p2 - p0) / (t2 - t0) on both sides of the middle key
//! assert_eq!(ch.keys()[1].tangent_in, 2.0 / 3.0);
//! // at the first key smooth falls back to the one span that exists
//! assert_eq!(ch.keys()[0].tangent_out, 1.0);
//! assert_eq!(TangentRule::from_name("clamped"), Some(TangentRule::Clamped));
//! ```

use std::fmt;

pub mod blender;

/// How a key's tangent on one side is found.
///
/// The formulas are those of `docs/semantics.md`: for key i with neighbours i-1 and i+1
/// and the adjacent secant slopes `s_before`, `s_after`:
///
/// | rule | slope |
/// |---|---|
/// | `flat` | 0 |
/// | `linear` | incoming `s_before`, outgoing `s_after` |
/// | `smooth` | `(p[i+1] - p[i-1]) / (t[i+1] - t[i-1])` on both sides |
/// | `fixed` | the slope the user gave |
/// | `step` | (outgoing only) the span after the key holds `p[i]` |
/// | `clamped` | smooth, limited so no span overshoots: 0 where the secants differ in sign or one is 0, else `|slope| <= 3 min(|s_before|, |s_after|)` |
/// | `mean` | `(s_before + s_after) / 2` |
/// | `auto_ease` | Maya's and OpenUSD's auto ease (see [`TangentRule::AutoEase`]) |
/// | `continuous` | solved over a run so the second derivative is continuous |
/// | `plateau` | `clamped`, but flat at the channel's ends |
/// | `blender_auto`, `blender_auto_clamped` | Blender's auto handles, slope and length ([`blender`]) |
///
/// A rule that needs a missing neighbour uses the one span that exists; a key alone
/// has slope 0 for every rule but `fixed`. The two keys of a jump are the last key of
/// the part before and the first key of the part after.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum TangentRule {
    /// Slope 0.
    Flat,
    /// The secant of the span on this side.
    Linear,
    /// The secant through both neighbours (Catmull-Rom on uneven spacing).
    #[default]
    Smooth,
    /// The user's slope, kept as given.
    Fixed,
    /// Hold this key's value until the next key (outgoing side only).
    Step,
    /// Smooth without overshoot (Fritsch-Carlson limited).
    Clamped,
    /// The plain mean of the two adjacent secants.
    Mean,
    /// Maya's and OpenUSD's "auto ease" (`TsTangentAlgorithmAutoEase`): the two secants
    /// blended by where the key sits between its neighbours, leaning to the nearer one
    /// (`g = 1/2 + u (1/2 + 2 u^2)`, `u` the key's place in the pair minus a half), kept
    /// within three times either secant; flat at a turning point, at the ends and at jumps.
    AutoEase,
    /// Continuous acceleration (Blender's "Continuous Acceleration" auto smoothing): the
    /// slopes of a run of such keys solved together so the curve's second derivative is
    /// continuous through every key of the run, flat at the channel's ends (a clamped C2
    /// spline). A key is in a run when both its rules are `continuous`; a jump ends a run.
    Continuous,
    /// Maya's "plateau": the smooth slope, flat at a turning point and at the channel's
    /// ends, limited so no span leaves the values of its two keys.
    Plateau,
    /// Blender's `AUTO` handles: the mean of the two secants, with handles reaching
    /// `dx / 2.5614` of each span in time (so the key is weighted), flat at a channel end
    /// whose extrapolation holds the value. See [`blender`].
    BlenderAuto,
    /// Blender's `AUTO_CLAMPED`: `blender_auto`, flat at extremes, no handle beyond its
    /// neighbour's value.
    BlenderAutoClamped,
}

impl TangentRule {
    /// Every rule.
    pub const ALL: [TangentRule; 12] = [
        TangentRule::Flat,
        TangentRule::Linear,
        TangentRule::Smooth,
        TangentRule::Fixed,
        TangentRule::Step,
        TangentRule::Clamped,
        TangentRule::Mean,
        TangentRule::AutoEase,
        TangentRule::Continuous,
        TangentRule::Plateau,
        TangentRule::BlenderAuto,
        TangentRule::BlenderAutoClamped,
    ];

    /// The word used in `.anim` files (`fixed` is written as the slope itself there).
    pub fn name(self) -> &'static str {
        match self {
            TangentRule::Flat => "flat",
            TangentRule::Linear => "linear",
            TangentRule::Smooth => "smooth",
            TangentRule::Fixed => "fixed",
            TangentRule::Step => "step",
            TangentRule::Clamped => "clamped",
            TangentRule::Mean => "mean",
            TangentRule::AutoEase => "auto_ease",
            TangentRule::Continuous => "continuous",
            TangentRule::Plateau => "plateau",
            TangentRule::BlenderAuto => "blender_auto",
            TangentRule::BlenderAutoClamped => "blender_auto_clamped",
        }
    }

    /// The rule a word names, if any.
    pub fn from_name(word: &str) -> Option<TangentRule> {
        TangentRule::ALL.into_iter().find(|r| r.name() == word)
    }

    /// Whether the rule sets the handle's length (Blender's) besides its slope.
    pub fn sets_weight(self) -> bool {
        matches!(self, TangentRule::BlenderAuto | TangentRule::BlenderAutoClamped)
    }

    /// The rules that may end a key's incoming side (all but `step`, which is outgoing only).
    pub fn incoming() -> impl Iterator<Item = TangentRule> {
        TangentRule::ALL.into_iter().filter(|r| *r != TangentRule::Step)
    }

    /// The words of `rules`, comma separated (`"flat, linear, smooth"`): the one place
    /// messages and menus get the rule words from.
    pub fn words(rules: impl IntoIterator<Item = TangentRule>) -> String {
        rules.into_iter().map(TangentRule::name).collect::<Vec<_>>().join(", ")
    }
}

/// A word that names no tangent rule.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected a tangent rule ({words}), found '{0}'", words = TangentRule::words(TangentRule::ALL))]
pub struct UnknownRule(pub String);

impl std::str::FromStr for TangentRule {
    type Err = UnknownRule;
    fn from_str(word: &str) -> Result<Self, Self::Err> {
        TangentRule::from_name(word).ok_or_else(|| UnknownRule(word.to_string()))
    }
}

impl fmt::Display for TangentRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One keyframe.
///
/// Invariants (kept by [`Channel`](crate::Channel), which owns its keys): `time` and
/// `value` are finite; `rule_in` is never `step`; the tangents are the ones the rules
/// give (for `fixed`, the user's finite slope).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    /// Seconds.
    pub time: f64,
    /// The channel's value at `time`.
    pub value: f64,
    /// Incoming slope, value per second.
    pub tangent_in: f64,
    /// Outgoing slope, value per second.
    pub tangent_out: f64,
    /// How `tangent_in` is found.
    pub rule_in: TangentRule,
    /// How `tangent_out` is found.
    pub rule_out: TangentRule,
    /// The incoming handle's length in time (seconds), for a weighted tangent; `None`: a
    /// third of the span before (the Hermite's).
    pub weight_in: Option<f64>,
    /// The outgoing handle's length in time; `None`: a third of the span after.
    pub weight_out: Option<f64>,
}

impl Key {
    /// A key with `smooth` rules on both sides (the course's default).
    ///
    /// ```
    /// let k = animcurve::Key::new(0.5, 2.0);
    /// assert_eq!((k.time, k.value), (0.5, 2.0));
    /// assert_eq!(k.rule_out, animcurve::TangentRule::Smooth);
    /// ```
    pub fn new(time: f64, value: f64) -> Key {
        Key::with_rules(time, value, TangentRule::Smooth, TangentRule::Smooth)
    }

    /// A key with the given rules; tangents are filled in by the channel.
    pub fn with_rules(time: f64, value: f64, rule_in: TangentRule, rule_out: TangentRule) -> Key {
        Key {
            time,
            value,
            tangent_in: 0.0,
            tangent_out: 0.0,
            rule_in,
            rule_out,
            weight_in: None,
            weight_out: None,
        }
    }

    /// A key with `fixed` slopes on both sides.
    ///
    /// ```
    /// let k = animcurve::Key::fixed(1.0, 0.0, 13.7, -0.22);
    /// assert_eq!((k.tangent_in, k.tangent_out), (13.7, -0.22));
    /// ```
    pub fn fixed(time: f64, value: f64, tangent_in: f64, tangent_out: f64) -> Key {
        Key {
            time,
            value,
            tangent_in,
            tangent_out,
            rule_in: TangentRule::Fixed,
            rule_out: TangentRule::Fixed,
            weight_in: None,
            weight_out: None,
        }
    }

    /// The same key with weighted tangents: each side's handle reaches this far in time
    /// (seconds; `None` keeps the Hermite's third of the span). See
    /// [`crate::channel::BezierSpan`].
    ///
    /// ```
    /// use animcurve::{Channel, Key};
    /// let flat = |w| Key::fixed(0.0, 0.0, 0.0, 0.0).weights(None, Some(w));
    /// let long = Channel::from_keys([flat(0.9), Key::fixed(1.0, 1.0, 0.0, 0.0)]).unwrap();
    /// let short = Channel::from_keys([flat(0.1), Key::fixed(1.0, 1.0, 0.0, 0.0)]).unwrap();
    /// assert!(long.evaluate(0.5) < short.evaluate(0.5)); // the long handle holds it low
    /// ```
    pub fn weights(mut self, weight_in: Option<f64>, weight_out: Option<f64>) -> Key {
        self.weight_in = weight_in;
        self.weight_out = weight_out;
        self
    }

    /// True when either side has a weighted handle.
    pub fn is_weighted(&self) -> bool {
        self.weight_in.is_some() || self.weight_out.is_some()
    }

    /// The same key with other rules (tangents are recomputed once it is in a channel).
    pub fn rules(mut self, rule_in: TangentRule, rule_out: TangentRule) -> Key {
        self.rule_in = rule_in;
        self.rule_out = rule_out;
        self
    }
}

/// Where the neighbour rules of the end keys look across a loop's seam: the key range's
/// period and the value each copy adds (0 for `cycle`, `P1 - P0` for `cycle_offset`), per
/// side that loops.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Seams {
    /// The copy before the range: `(period, value step)`.
    pub before: Option<(f64, f64)>,
    /// The copy after it.
    pub after: Option<(f64, f64)>,
    /// The extrapolation before the range continues the end slope (`linear`): Blender's
    /// rules keep the first key's slope there instead of flattening it.
    pub linear_before: bool,
    /// The same after the range.
    pub linear_after: bool,
}

impl Seams {
    /// Whether either side looks across a seam.
    pub fn any(&self) -> bool {
        self.before.is_some() || self.after.is_some()
    }
}

/// A key's place: (time, value).
type Point = (f64, f64);

/// Key `i`'s neighbours as (time, value), honouring jumps (equal times are not
/// neighbours); an end key's neighbour across a looping seam is the copy's key next to it.
fn neighbours(keys: &[Key], i: usize, seams: Seams) -> (Option<Point>, Option<Point>) {
    let k = &keys[i];
    let n = keys.len();
    let across_before = || {
        let (period, step) = seams.before?;
        let p = keys.get(n.checked_sub(2)?)?;
        Some((p.time - period, p.value - step))
    };
    let across_after = || {
        let (period, step) = seams.after?;
        let q = keys.get(1)?;
        Some((q.time + period, q.value + step))
    };
    let before = match i.checked_sub(1) {
        Some(p) => Some((keys[p].time, keys[p].value)),
        None => across_before(),
    }
    .filter(|p| p.0 < k.time);
    let after = match keys.get(i + 1) {
        Some(q) => Some((q.time, q.value)),
        None => across_after(),
    }
    .filter(|q| q.0 > k.time);
    (before, after)
}

/// Whether we are computing the incoming or the outgoing tangent.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Side {
    In,
    Out,
}

/// What the neighbour rules see around a key.
struct Neighbours {
    /// The secant of the span before, if there is one (not across a jump).
    before: Option<f64>,
    /// The secant of the span after.
    after: Option<f64>,
    /// The secant through both neighbours.
    smooth: Option<f64>,
    /// Where the key sits between its neighbours in time, 0 to 1.
    fraction: Option<f64>,
}

/// Recompute both tangents of key `i` from its rules and neighbours (across `seams` for
/// the end keys of a channel that asks for it).
pub(crate) fn apply_rules(keys: &mut [Key], i: usize, seams: Seams) {
    let (prev, next) = neighbours(keys, i, seams);
    let (t, v) = (keys[i].time, keys[i].value);
    let before = prev.map(|(pt, pv)| (v - pv) / (t - pt));
    let after = next.map(|(nt, nv)| (nv - v) / (nt - t));
    let (smooth, fraction) = match (prev, next) {
        (Some((pt, pv)), Some((nt, nv))) => (Some((nv - pv) / (nt - pt)), Some((t - pt) / (nt - pt))),
        _ => (None, None),
    };
    let around = Neighbours {
        before,
        after,
        smooth,
        fraction,
    };
    let n = keys.len();
    let k = &mut keys[i];
    k.tangent_in = rule_slope(k.rule_in, Side::In, k.tangent_in, &around);
    k.tangent_out = rule_slope(k.rule_out, Side::Out, k.tangent_out, &around);
    // Blender's rules set the handle's length as well as its slope.
    let blender = |rule: TangentRule| {
        let clamped = match rule {
            TangentRule::BlenderAuto => false,
            TangentRule::BlenderAutoClamped => true,
            _ => return None,
        };
        let flat_end =
            (i == 0 && prev.is_none() && !seams.linear_before) || (i + 1 == n && next.is_none() && !seams.linear_after);
        blender::handles(prev, (t, v), next, clamped, flat_end)
    };
    let handles_in = blender(k.rule_in);
    // Both sides of one rule share one computation.
    let handles_out = if k.rule_out == k.rule_in {
        handles_in
    } else {
        blender(k.rule_out)
    };
    if let Some(h) = handles_in {
        (k.tangent_in, k.weight_in) = (h.slope_in, Some(h.weight_in));
    }
    if let Some(h) = handles_out {
        (k.tangent_out, k.weight_out) = (h.slope_out, Some(h.weight_out));
    }
}

/// Maya's and OpenUSD's auto-ease slope between secants `before` and `after`, the key at
/// `fraction` of the way from its previous neighbour to its next (written from
/// OpenUSD's description of `TsTangentAlgorithmAutoEase`).
fn auto_ease(before: f64, after: f64, fraction: f64) -> f64 {
    if before * after <= 0.0 {
        return 0.0;
    }
    let u = fraction - 0.5;
    let g = 0.5 + u * (0.5 + 2.0 * u * u);
    let slope = (1.0 - g) * before + g * after;
    if after > 0.0 {
        slope.min(3.0 * after).min(3.0 * before)
    } else {
        slope.max(3.0 * after).max(3.0 * before)
    }
}

fn rule_slope(rule: TangentRule, side: Side, given: f64, around: &Neighbours) -> f64 {
    let Neighbours {
        before,
        after,
        smooth,
        fraction,
    } = *around;
    // With one neighbour every neighbour-based rule uses that span's secant.
    let one_sided = before.xor(after);
    match rule {
        TangentRule::Fixed => given,
        TangentRule::Flat | TangentRule::Step => 0.0,
        TangentRule::Linear => match side {
            Side::In => before.or(after),
            Side::Out => after.or(before),
        }
        .unwrap_or(0.0),
        TangentRule::Smooth => smooth.or(one_sided).unwrap_or(0.0),
        TangentRule::Mean => match (before, after) {
            (Some(b), Some(a)) => 0.5 * (b + a),
            _ => one_sided.unwrap_or(0.0),
        },
        TangentRule::Clamped => match (before, after, smooth) {
            (Some(b), Some(a), Some(s)) => clamp_no_overshoot(s, b, a),
            _ => one_sided.unwrap_or(0.0),
        },
        // An end or a jump is a discontinuity to auto ease: flat there.
        TangentRule::AutoEase => match (before, after, fraction) {
            (Some(b), Some(a), Some(f)) => auto_ease(b, a, f),
            _ => 0.0,
        },
        // Solved over its run afterwards (`solve_continuous`); the smooth slope until then.
        TangentRule::Continuous => smooth.unwrap_or(0.0),
        // Flat at the ends (and jumps); at a turning point the clamp gives 0.
        TangentRule::Plateau => match (before, after, smooth) {
            (Some(b), Some(a), Some(s)) => clamp_no_overshoot(s, b, a),
            _ => 0.0,
        },
        // Set with the handle lengths in `apply_rules`; 0 for a key alone.
        TangentRule::BlenderAuto | TangentRule::BlenderAutoClamped => 0.0,
    }
}

/// Limit `slope` to the Fritsch-Carlson box so neither adjacent span overshoots.
fn clamp_no_overshoot(slope: f64, s_before: f64, s_after: f64) -> f64 {
    if s_before == 0.0 || s_after == 0.0 || (s_before > 0.0) != (s_after > 0.0) {
        return 0.0;
    }
    let limit = 3.0 * s_before.abs().min(s_after.abs());
    slope.clamp(-limit, limit)
}

/// The slopes of every run of `continuous` keys (both rules `continuous`, consecutive, no
/// jump inside), solved so the second derivative of the Hermite spans is continuous at
/// every key of the run: at key `i` with spans `h0` before and `h1` after,
/// `m[i-1] / h0 + 2 m[i] (1/h0 + 1/h1) + m[i+1] / h1 = 3 (d0 / h0^2 + d1 / h1^2)`
/// (`d` the value changes), the neighbours outside the run keeping their own slopes, a
/// channel end flat (Blender's clamped ends). A tridiagonal system, solved by Thomas's
/// elimination (diagonally dominant, so stable). A channel whose every key is
/// `continuous` and which loops on both sides with loop tangents (`seams`) is one run
/// around the loop instead ([`solve_continuous_loop`]). Returns whether any key was solved.
pub(crate) fn solve_continuous(keys: &mut [Key], seams: Seams) -> bool {
    let n = keys.len();
    let in_run = |k: &Key| k.rule_in == TangentRule::Continuous && k.rule_out == TangentRule::Continuous;
    if let (Some((period, step)), Some(_)) = (seams.before, seams.after) {
        if n >= 3 && keys.iter().all(in_run) && keys.windows(2).all(|w| w[1].time > w[0].time) {
            solve_continuous_loop(keys, period, step);
            return true;
        }
    }
    let mut solved = false;
    let mut i = 0;
    while i < n {
        if !in_run(&keys[i]) {
            i += 1;
            continue;
        }
        let start = i;
        while i + 1 < n && in_run(&keys[i + 1]) && keys[i + 1].time > keys[i].time {
            i += 1;
        }
        let end = i;
        i += 1;
        solved = true;
        // Unknowns m[start..=end]; rows a m[j-1] + b m[j] + c m[j+1] = r.
        let len = end - start + 1;
        let (mut a, mut b, mut c, mut r) = (vec![0.0; len], vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        for (row, j) in (start..=end).enumerate() {
            let prev = j.checked_sub(1).filter(|&p| keys[p].time < keys[j].time);
            let next = Some(j + 1).filter(|&q| q < n && keys[q].time > keys[j].time);
            let (Some(p), Some(q)) = (prev, next) else {
                // A channel end (or a jump's side): flat.
                b[row] = 1.0;
                continue;
            };
            let (h0, h1) = (keys[j].time - keys[p].time, keys[q].time - keys[j].time);
            let (d0, d1) = (keys[j].value - keys[p].value, keys[q].value - keys[j].value);
            b[row] = 2.0 * (1.0 / h0 + 1.0 / h1);
            r[row] = 3.0 * (d0 / (h0 * h0) + d1 / (h1 * h1));
            // A neighbour outside the run brings its own slope to the right-hand side.
            if p >= start {
                a[row] = 1.0 / h0;
            } else {
                r[row] -= keys[p].tangent_out / h0;
            }
            if q <= end {
                c[row] = 1.0 / h1;
            } else {
                r[row] -= keys[q].tangent_in / h1;
            }
        }
        for row in 1..len {
            let w = a[row] / b[row - 1];
            b[row] -= w * c[row - 1];
            r[row] -= w * r[row - 1];
        }
        let mut m = vec![0.0; len];
        m[len - 1] = r[len - 1] / b[len - 1];
        for row in (0..len - 1).rev() {
            m[row] = (r[row] - c[row] * m[row + 1]) / b[row];
        }
        for (row, j) in (start..=end).enumerate() {
            keys[j].tangent_in = m[row];
            keys[j].tangent_out = m[row];
        }
    }
    solved
}

/// Every key `continuous` on a channel that loops on both sides with loop tangents: one
/// run around the loop, the last key the first key of the next copy (one slope for both),
/// so the second derivative is continuous across the seam too: a periodic C2 spline (for
/// `cycle` with equal end values, scipy's `CubicSpline(bc_type="periodic")`). The
/// cyclic tridiagonal system over keys `0..n-1` is solved by Thomas's elimination with
/// the Sherman-Morrison correction for its two corner entries.
fn solve_continuous_loop(keys: &mut [Key], period: f64, step: f64) {
    let m = keys.len() - 1;
    // Key j's neighbours around the loop: before key 0 is key m-1 one period earlier
    // (value minus the copy's step), after key m-1 is key m (= key 0 of the next copy).
    let point = |j: isize| -> (f64, f64) {
        if j < 0 {
            let k = &keys[m - 1];
            (k.time - period, k.value - step)
        } else {
            let k = &keys[j as usize];
            (k.time, k.value)
        }
    };
    let (mut a, mut b, mut c, mut r) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    for j in 0..m {
        let (p, k, q) = (point(j as isize - 1), point(j as isize), point(j as isize + 1));
        let (h0, h1) = (k.0 - p.0, q.0 - k.0);
        a[j] = 1.0 / h0;
        c[j] = 1.0 / h1;
        b[j] = 2.0 * (a[j] + c[j]);
        r[j] = 3.0 * ((k.1 - p.1) / (h0 * h0) + (q.1 - k.1) / (h1 * h1));
    }
    let slopes = if m == 2 {
        // Two unknowns, each the other's neighbour on both sides: a 2x2 system.
        let (off0, off1) = (a[0] + c[0], a[1] + c[1]);
        let det = b[0] * b[1] - off0 * off1;
        vec![(r[0] * b[1] - off0 * r[1]) / det, (b[0] * r[1] - off1 * r[0]) / det]
    } else {
        cyclic_thomas(&a, &b, &c, &r)
    };
    for (j, slope) in slopes.iter().enumerate() {
        keys[j].tangent_in = *slope;
        keys[j].tangent_out = *slope;
    }
    keys[m].tangent_in = slopes[0];
    keys[m].tangent_out = slopes[0];
}

/// Solve the cyclic tridiagonal system `a[j] x[j-1] + b[j] x[j] + c[j] x[j+1] = r[j]`
/// (indices modulo n, n >= 3) by Sherman-Morrison around Thomas's elimination.
fn cyclic_thomas(a: &[f64], b: &[f64], c: &[f64], r: &[f64]) -> Vec<f64> {
    let n = b.len();
    let gamma = -b[0];
    let mut diag = b.to_vec();
    diag[0] -= gamma;
    diag[n - 1] -= a[0] * c[n - 1] / gamma;
    let thomas = |rhs: &[f64]| {
        let (mut cp, mut dp) = (vec![0.0; n], vec![0.0; n]);
        cp[0] = c[0] / diag[0];
        dp[0] = rhs[0] / diag[0];
        for j in 1..n {
            let denom = diag[j] - a[j] * cp[j - 1];
            cp[j] = c[j] / denom;
            dp[j] = (rhs[j] - a[j] * dp[j - 1]) / denom;
        }
        let mut x = vec![0.0; n];
        x[n - 1] = dp[n - 1];
        for j in (0..n - 1).rev() {
            x[j] = dp[j] - cp[j] * x[j + 1];
        }
        x
    };
    let x = thomas(r);
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = c[n - 1];
    let z = thomas(&u);
    let factor = (x[0] + a[0] * x[n - 1] / gamma) / (1.0 + z[0] + a[0] * z[n - 1] / gamma);
    x.iter().zip(&z).map(|(xi, zi)| xi - factor * zi).collect()
}
