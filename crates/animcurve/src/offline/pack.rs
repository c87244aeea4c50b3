//! Packing: laying a clip's compressed channels out as rows and kept groups for
//! [`PackedClip`], the runtime form that keeps them compressed while it plays. The layout
//! is described in [`crate::runtime::packed`]; this builds it.

use std::sync::atomic::Ordering;

use crate::clip::{AnyChannel, Clip};
use crate::compressed::bits::{zigzag, BitWriter};
use crate::compressed::{GridForm, Method};
use crate::runtime::packed::*;

pub(crate) fn bits_for(v: u64) -> u32 {
    64 - v.leading_zeros()
}

/// Bits of a two's complement field that holds `v`.
pub(crate) fn signed_bits(v: i64) -> u32 {
    bits_for((v ^ (v >> 63)) as u64) + 1
}

/// How a sequence of grid indices is cut into segments: each segment's first index, the
/// step into it (0 for the first) and the second differences of the rest, with the widths
/// they need.
pub(crate) struct Segments {
    pub(crate) first: Vec<i64>,
    pub(crate) step: Vec<i64>,
    pub(crate) residuals: Vec<Vec<i64>>,
    pub(crate) widths: Vec<u32>,
    pub(crate) base: i64,
    pub(crate) first_bits: u32,
    pub(crate) step_bits: u32,
}

impl Segments {
    /// `None` when an index reaches [`MAX_INDEX`] or a field would be wider than the bit
    /// writer takes: far beyond any clip; such a channel is kept as it is.
    pub(crate) fn of(q: &[i64]) -> Option<Segments> {
        if q.iter().any(|v| v.unsigned_abs() >= MAX_INDEX as u64) {
            return None;
        }
        let (mut first, mut step, mut residuals, mut widths) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (s, seg) in q.chunks(SEGMENT).enumerate() {
            let into = if s == 0 {
                0
            } else {
                seg[0].checked_sub(q[s * SEGMENT - 1])?
            };
            let (mut prev, mut cur) = (seg[0].checked_sub(into)?, seg[0]);
            let mut r = Vec::with_capacity(seg.len());
            for &v in &seg[1..] {
                r.push(v.checked_sub(cur)?.checked_sub(cur.checked_sub(prev)?)?);
                (prev, cur) = (cur, v);
            }
            widths.push(r.iter().map(|&x| signed_bits(x)).max().unwrap_or(1));
            first.push(seg[0]);
            step.push(into);
            residuals.push(r);
        }
        let base = first.iter().copied().min().unwrap_or(0);
        let mut first_bits = 0;
        for &f in &first {
            first_bits = first_bits.max(bits_for(f.checked_sub(base)? as u64));
        }
        let step_bits = step.iter().map(|&d| bits_for(zigzag(d))).max().unwrap_or(0);
        let widest = widths.iter().copied().max().unwrap_or(1);
        (first_bits <= MAX_FIELD && step_bits <= MAX_FIELD && widest <= MAX_FIELD).then_some(Segments {
            first,
            step,
            residuals,
            widths,
            base,
            first_bits,
            step_bits,
        })
    }

    pub(crate) fn header(&self, s: usize, w: &mut BitWriter) {
        w.put((self.first[s] - self.base) as u64, self.first_bits);
        w.put(zigzag(self.step[s]), self.step_bits);
        w.put(self.widths[s] as u64 - 1, WIDTH_BITS);
    }
}

/// A grid channel on its way into the rows: output index, min, step, extrapolation, segments.
pub(crate) type GridParts = (usize, f64, f64, Outside, Segments);

impl Rows {
    pub(crate) fn build(channels: Vec<GridParts>, count: usize) -> Rows {
        let mut w = BitWriter::default();
        let mut segments = Vec::new();
        for s in 0..count.div_ceil(SEGMENT) {
            segments.push(w.len() as u64);
            for (.., seg) in &channels {
                seg.header(s, &mut w);
            }
            let rows = (count - s * SEGMENT).min(SEGMENT) - 1;
            for k in 0..rows {
                for (.., seg) in &channels {
                    w.put(seg.residuals[s][k] as u64, seg.widths[s]);
                }
            }
        }
        let mut data = w.finish();
        data.extend([0u8; 8]);
        let lanes = channels.len().div_ceil(LANES) * LANES;
        let padded = |f: &dyn Fn(&GridParts) -> f64| {
            let mut v: Vec<f64> = channels.iter().map(f).collect();
            v.resize(lanes, 0.0);
            v
        };
        Rows {
            data,
            segments,
            min: padded(&|c| c.1),
            step: padded(&|c| c.2),
            out: channels.iter().map(|c| c.0).collect(),
            cold: channels
                .iter()
                .map(|(.., outside, g)| GridCold {
                    base: g.base,
                    first_bits: g.first_bits as u8,
                    step_bits: g.step_bits as u8,
                    outside: *outside,
                })
                .collect(),
        }
    }
}

impl PackedClip {
    /// Lay out `clip`'s compressed channels as rows and streams; other channels are kept
    /// as they are.
    pub fn new(clip: &Clip) -> PackedClip {
        struct Building {
            grids: Vec<GridParts>,
            /// Resampled channels by stride: the stride, the kept count, the channels.
            kept: Vec<(usize, usize, Vec<GridParts>)>,
            group: Group,
        }
        let mut building: Vec<Building> = Vec::new();
        let mut keys: Vec<(u64, u64, usize)> = Vec::new();
        let mut others = Vec::new();
        for (out, ch) in clip.channels().iter().enumerate() {
            let AnyChannel::Compressed(c) = ch else {
                others.push((out, ch.clone()));
                continue;
            };
            let Some(outside) = Outside::of(c) else {
                others.push((out, ch.clone()));
                continue;
            };
            let (start, period) = c.timing();
            let key = (start.to_bits(), period.to_bits(), c.len());
            let g = keys.iter().position(|k| *k == key).unwrap_or_else(|| {
                keys.push(key);
                building.push(Building {
                    grids: Vec::new(),
                    kept: Vec::new(),
                    group: Group {
                        timing: Timing {
                            start,
                            period,
                            count: c.len(),
                        },
                        rows: Rows::default(),
                        kept: Vec::new(),
                        constant_outs: Vec::new(),
                        constant_values: Vec::new(),
                        constant_modes: Vec::new(),
                        direct: Vec::new(),
                    },
                });
                building.len() - 1
            });
            let b = &mut building[g];
            let (_, _, _, method, min, step, _) = c.parts();
            match c.grid_form() {
                Some(GridForm::Samples(q)) => {
                    if let Some(segments) = Segments::of(&q) {
                        b.grids.push((out, min, step, outside, segments));
                        continue;
                    }
                }
                Some(GridForm::Kept { stride, kept }) if kept.len() >= 2 => {
                    if let Some(segments) = Segments::of(&kept) {
                        let n = kept.len();
                        let strides = &mut b.kept;
                        let k = strides.iter().position(|k| k.0 == stride).unwrap_or_else(|| {
                            strides.push((stride, n, Vec::new()));
                            strides.len() - 1
                        });
                        strides[k].2.push((out, min, step, outside, segments));
                        continue;
                    }
                }
                _ => {}
            }
            if method == Method::Constant {
                b.group.constant_outs.push(out);
                b.group.constant_values.push(min);
                b.group.constant_modes.push(c.extrapolation());
            } else {
                b.group.direct.push((out, c.clone()));
            }
        }
        let groups = building
            .into_iter()
            .map(|b| {
                let mut g = b.group;
                g.rows = Rows::build(b.grids, g.timing.count);
                g.kept = b
                    .kept
                    .into_iter()
                    .map(|(stride, kept, channels)| KeptGroup {
                        stride,
                        kept,
                        rows: Rows::build(channels, kept),
                    })
                    .collect();
                g
            })
            .collect();
        PackedClip {
            channels: clip.len(),
            groups,
            others,
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        }
    }
}
