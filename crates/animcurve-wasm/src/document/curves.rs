//! What the page draws of a channel: its knots and an adaptive polyline.

use animcurve::Query;

use super::{refuse, Document, Result};

/// The widest view a polyline is drawn for, in pixels (browsers cap a canvas at 32,767).
pub const MAX_VIEW_PX: f64 = 65_536.0;

impl Document {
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
        // The polyline's points grow with the view's width (four a pixel where the knots
        // are denser): a view wider than any canvas is a mistaken request, not a drawing.
        if width_px > MAX_VIEW_PX {
            return refuse(format!(
                "polyline: the view [{a}, {b}] at {px_per_s} px/s is {width_px} pixels wide; at most {MAX_VIEW_PX}"
            ));
        }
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
