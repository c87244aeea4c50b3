//! The rows of grid channels: per 32-sample segment a header for each channel, then one
//! row per later sample with every channel's second difference; the state one instance
//! keeps in them, and the scalar step (the AVX2 one is in `simd`).

use super::*;
use crate::compressed::bits::{read_bits, unzigzag};

/// A grid channel's header fields and its extrapolation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GridCold {
    pub(crate) base: i64,
    pub(crate) first_bits: u8,
    pub(crate) step_bits: u8,
    pub(crate) outside: Outside,
}

/// Lanes are processed four at a time; the lane arrays are padded to a multiple of this
/// with lanes that read the row's first bit and are never written out.
pub(crate) const LANES: usize = 4;

/// The largest grid index a row channel may hold: its exact `f64` conversion is then the
/// same on every path (the vector path converts through the 2^52 + 2^51 bias).
pub(crate) const MAX_INDEX: i64 = 1 << 50;

/// The grid channels of a group, row by row: for each segment the headers of every channel,
/// then for each later index a row with every channel's residual in that channel's width
/// for the segment. A frame reads one row.
#[derive(Clone, Debug, Default)]
pub(crate) struct Rows {
    /// With 8 zero bytes after the last bit, so every read is one unaligned 8-byte load.
    pub(crate) data: Vec<u8>,
    /// The bit position of every segment.
    pub(crate) segments: Vec<u64>,
    /// Per lane (padded): a channel's value is `min + step * index`, written to `out`.
    pub(crate) min: Vec<f64>,
    pub(crate) step: Vec<f64>,
    pub(crate) out: Vec<usize>,
    pub(crate) cold: Vec<GridCold>,
}

/// Where an instance is in a group's rows: the index every grid channel holds (`at`), each
/// lane's index and the one before, and where the next row is; per lane, where its residual
/// lies in a row of the current segment (offset, `64 - width`, and the sign bit).
#[derive(Clone, Debug)]
pub(crate) struct RowState {
    pub(crate) at: u32,
    pub(crate) row: u64,
    pub(crate) row_bits: u64,
    pub(crate) q: Vec<i64>,
    pub(crate) prev: Vec<i64>,
    pub(crate) offset: Vec<u64>,
    pub(crate) shift: Vec<u64>,
    pub(crate) sign: Vec<u64>,
    /// Per lane, its field's place after its chunk's first field, and its width's mask; per
    /// chunk of four lanes, whether their fields fit one 8-byte read at any bit offset.
    pub(crate) rel: Vec<u64>,
    pub(crate) mask: Vec<u64>,
    pub(crate) whole: Vec<bool>,
}

/// An instance's place in a group's grid rows, and the frame decoded there for times
/// outside the range.
#[derive(Clone, Debug)]
pub(crate) struct GridState {
    pub(crate) rows: RowState,
    pub(crate) scratch: Scratch,
}

/// Values of a whole group decoded for a time outside the range, and at which sample and
/// fraction: channels with the same extrapolation modes map to the same time, so the
/// group is decoded there once for all of them.
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    pub(crate) values: Vec<f64>,
    pub(crate) at: Option<(usize, u64)>,
}

impl Scratch {
    pub(crate) fn new(channels: usize) -> Scratch {
        Scratch {
            values: vec![0.0; channels],
            at: None,
        }
    }
}

impl RowState {
    pub(crate) fn new(channels: usize) -> RowState {
        let lanes = channels.div_ceil(LANES) * LANES;
        RowState {
            at: NOWHERE,
            row: 0,
            row_bits: 0,
            q: vec![0; lanes],
            prev: vec![0; lanes],
            offset: vec![0; lanes],
            shift: vec![63; lanes],
            sign: vec![1; lanes],
            rel: vec![0; lanes],
            mask: vec![1; lanes],
            whole: vec![false; lanes / LANES],
        }
    }

    pub(crate) fn bytes(&self) -> usize {
        std::mem::size_of::<RowState>() + self.q.len() * 8 * 8 + self.whole.len()
    }
}

impl Rows {
    pub(crate) fn bytes(&self) -> usize {
        self.data.len()
            + 8 * self.segments.len()
            + 8 * (self.min.len() + self.step.len() + self.out.len())
            + self.cold.len() * std::mem::size_of::<GridCold>()
    }

    /// Every channel at the first index of segment `s`.
    pub(crate) fn enter_segment(&self, st: &mut RowState, s: usize) {
        let data = &self.data[..];
        let mut pos = self.segments[s] as usize;
        let mut offset = 0u64;
        for (c, cold) in self.cold.iter().enumerate() {
            let first = cold.base + read_bits(data, pos, cold.first_bits as u32) as i64;
            pos += cold.first_bits as usize;
            let step = unzigzag(read_bits(data, pos, cold.step_bits as u32));
            pos += cold.step_bits as usize;
            let width = read_bits(data, pos, WIDTH_BITS) + 1;
            pos += WIDTH_BITS as usize;
            st.q[c] = first;
            st.prev[c] = first.wrapping_sub(step);
            st.offset[c] = offset;
            st.shift[c] = 64 - width;
            st.sign[c] = 1 << (width - 1);
            st.mask[c] = (1 << width) - 1;
            offset += width;
        }
        for c in self.cold.len()..st.q.len() {
            (st.q[c], st.prev[c]) = (0, 0);
        }
        let n = self.cold.len();
        for (k, whole) in st.whole.iter_mut().enumerate() {
            let (first, end) = (LANES * k, (LANES * k + LANES).min(n));
            let start = st.offset[first];
            let stop = if end < n { st.offset[end] } else { offset };
            for c in first..end {
                st.rel[c] = st.offset[c] - start;
            }
            // A field starts at most 7 bits into the byte the read begins at.
            *whole = stop - start + 7 <= 64;
        }
        st.row = pos as u64;
        st.row_bits = offset;
        st.at = (s * SEGMENT) as u32;
    }

    /// Every channel one index on, inside a segment: the hot loop.
    #[inline]
    pub(crate) fn step_row(&self, st: &mut RowState) {
        let data = &self.data[..];
        #[cfg(target_arch = "x86_64")]
        {
            // The widest read of the row ends inside the data (its offsets and widths come
            // from this segment's headers), which is what the vector path relies on.
            let fits = ((st.row + st.row_bits) / 8) as usize + 8 <= data.len();
            if fits && std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: avx2 is present, the lane arrays have equal lengths (a multiple of
                // LANES, made by RowState::new for this clip) and every read is in `data`.
                unsafe { simd::step_row(data, st) };
                st.row += st.row_bits;
                st.at += 1;
                return;
            }
        }
        step_row_scalar(data, st);
    }

    /// Every channel at index `target` (below the count): row by row when it is ahead in
    /// the same segment, else from the segment's headers.
    #[inline]
    pub(crate) fn move_to(&self, st: &mut RowState, target: usize) {
        let at = st.at as usize;
        if at == target {
            return;
        }
        let same_segment = st.at != NOWHERE && target > at && target - at <= target % SEGMENT;
        if !same_segment {
            self.enter_segment(st, target / SEGMENT);
        }
        while (st.at as usize) < target {
            self.step_row(st);
        }
    }

    /// Every channel at sample `s` and fraction `u` (what `value_between` gives), each into
    /// `out[channel's output index]` or, with `by_lane`, `out[lane]`.
    #[inline]
    pub(crate) fn decode(&self, st: &mut RowState, count: usize, s: usize, u: f64, out: &mut [f64], by_lane: bool) {
        let between = !(u == 0.0 || s + 1 >= count);
        let target = if between { s + 1 } else { s };
        let mode = if between {
            Blend::Between(u)
        } else if u == 0.0 {
            Blend::On
        } else {
            Blend::Equal(u)
        };
        self.move_to(st, target);
        #[cfg(target_arch = "x86_64")]
        if !by_lane && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: avx2 is present; the lane arrays, `min` and `step` have the padded
            // length and `self.out` is no longer.
            unsafe { simd::write(st, &self.min, &self.step, mode, &self.out, out) };
            return;
        }
        for (c, &o) in self.out.iter().enumerate() {
            out[if by_lane { c } else { o }] = mode.apply(self.min[c], self.step[c], st.q[c], st.prev[c]);
        }
    }
}

/// A fraction `u` of the way from `a` to `b`, as `value_between` computes it.
#[inline(always)]
pub(crate) fn lerp(a: f64, b: f64, u: f64) -> f64 {
    a + u * (b - a)
}

/// A constant channel's value a fraction `u` past a sample: `v + u (v - v)` as
/// `value_between` computes it for equal neighbours (so `-0.0` becomes `+0.0` between samples).
#[inline(always)]
pub(crate) fn held(v: f64, u: f64) -> f64 {
    if u == 0.0 {
        v
    } else {
        lerp(v, v, u)
    }
}

/// How a frame's two samples make its value (`CompressedChannel::value_between`).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Blend {
    /// On a sample: its value.
    On,
    /// A fraction of the way to the next sample.
    Between(f64),
    /// Between the last sample and itself (so `-0.0` becomes `+0.0`, as there).
    Equal(f64),
}

impl Blend {
    #[inline(always)]
    pub(crate) fn apply(self, min: f64, step: f64, q: i64, prev: i64) -> f64 {
        let b = min + step * q as f64;
        match self {
            Blend::On => b,
            Blend::Between(u) => lerp(min + step * prev as f64, b, u),
            Blend::Equal(u) => lerp(b, b, u),
        }
    }
}

/// One row step without vector instructions (the same integers as the vector path).
pub(crate) fn step_row_scalar(data: &[u8], st: &mut RowState) {
    let row = st.row as usize;
    let n = st.q.len();
    let (q, prev) = (&mut st.q[..n], &mut st.prev[..n]);
    let (offset, shift) = (&st.offset[..n], &st.shift[..n]);
    for c in 0..n {
        let sh = shift[c] as u32;
        // The field's top bit to bit 63, then back with the sign.
        let residual = ((read_bits(data, row + offset[c] as usize, 64 - sh) << sh) as i64) >> sh;
        let now = q[c];
        q[c] = now.wrapping_add(now.wrapping_sub(prev[c])).wrapping_add(residual);
        prev[c] = now;
    }
    st.row += st.row_bits;
    st.at += 1;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::offline::pack::Segments;

    /// Grid indices of every shape a stream must hold: smooth, jumps, extremes of width,
    /// negative, one sample, a partial last segment.
    fn sequences() -> Vec<Vec<i64>> {
        let mut s = 11u64;
        let mut next = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 24) as i64
        };
        let mut out = vec![
            vec![7],
            vec![-3, 4],
            (0..33).collect(),
            (0..64).map(|i| i * i).collect(),
        ];
        out.push((0..300).map(|i| ((i as f64 * 0.07).sin() * 5000.0) as i64).collect());
        out.push((0..200).map(|_| next() % 1000 - 500).collect());
        out.push(
            (0..97)
                .map(|i| if i % 40 < 20 { -(1 << 36) } else { 1 << 36 })
                .collect(),
        );
        out.push((0..70).map(|_| 0).collect());
        out
    }

    #[test]
    fn rows_give_back_every_index_forwards_backwards_and_jumping() {
        for q in sequences() {
            // Three channels with the same count: the sequence, its negation, and a shift.
            let cols: Vec<Vec<i64>> = vec![
                q.clone(),
                q.iter().map(|v| -v).collect(),
                q.iter().map(|v| v + 12345).collect(),
            ];
            let channels = cols
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let outside = Outside {
                        p0: 0.0,
                        p1: 0.0,
                        slope_before: 0.0,
                        slope_after: 0.0,
                        before: Extrapolation::Constant,
                        after: Extrapolation::Constant,
                    };
                    (i, 0.0, 1.0, outside, Segments::of(c).expect("fits"))
                })
                .collect();
            let rows = Rows::build(channels, q.len());
            let mut st = RowState::new(3);
            let n = q.len();
            let order: Vec<usize> = (0..n).chain((0..n).rev()).chain((0..n).map(|i| (i * 37) % n)).collect();
            for target in order {
                rows.move_to(&mut st, target);
                for (c, col) in cols.iter().enumerate() {
                    assert_eq!(st.q[c], col[target], "index {target} of channel {c} in {q:?}");
                    if target > 0 {
                        assert_eq!(st.prev[c], col[target - 1]);
                    }
                }
            }
        }
    }

    #[test]
    fn indices_too_large_for_an_exact_conversion_are_refused() {
        assert!(Segments::of(&[MAX_INDEX]).is_none());
        assert!(Segments::of(&[-MAX_INDEX]).is_none());
        assert!(Segments::of(&[MAX_INDEX - 1]).is_some());
        // A residual wider than the bit writer's 40 bits is refused too (the channel is then
        // kept as it is).
        assert!(Segments::of(&[0, 1 << 41]).is_none());
    }

    /// The vector paths against the scalar ones, bit for bit, so machines without AVX2 get
    /// the same numbers (this machine runs both).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn vector_and_scalar_paths_agree_bit_for_bit() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("skipped: no avx2 here, only the scalar path runs");
            return;
        }
        // Wide residuals (each lane read on its own) and narrow ones (four lanes in one read).
        for scale in [90000.0, 40.0] {
            vector_and_scalar_agree_on((0..150).map(|i| ((i as f64 * 0.13).sin() * scale) as i64 - 7).collect());
        }
    }

    #[cfg(target_arch = "x86_64")]
    fn vector_and_scalar_agree_on(q: Vec<i64>) {
        let cols: Vec<Vec<i64>> = (0..7)
            .map(|k| q.iter().map(|v| v * (k + 1) - k * 1000).collect())
            .collect();
        let channels = cols
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let outside = Outside {
                    p0: 0.0,
                    p1: 0.0,
                    slope_before: 0.0,
                    slope_after: 0.0,
                    before: Extrapolation::Constant,
                    after: Extrapolation::Constant,
                };
                (
                    i,
                    -3.25 + i as f64,
                    0.013 * (i + 1) as f64,
                    outside,
                    Segments::of(c).unwrap(),
                )
            })
            .collect();
        let rows = Rows::build(channels, q.len());
        let (mut a, mut b) = (RowState::new(7), RowState::new(7));
        rows.enter_segment(&mut a, 0);
        rows.enter_segment(&mut b, 0);
        assert!(
            a.whole.iter().any(|&w| w) || q.iter().any(|v| v.abs() > 1000),
            "narrow rows read whole"
        );
        for i in 1..32 {
            unsafe { simd::step_row(&rows.data, &mut a) };
            a.row += a.row_bits;
            a.at += 1;
            step_row_scalar(&rows.data, &mut b);
            assert_eq!((&a.q, &a.prev), (&b.q, &b.prev), "row {i}");
            for mode in [Blend::On, Blend::Between(0.37), Blend::Equal(0.5)] {
                let (mut va, mut vb) = (vec![9.0; 7], vec![9.0; 7]);
                unsafe { simd::write(&a, &rows.min, &rows.step, mode, &rows.out, &mut va) };
                for (c, v) in vb.iter_mut().enumerate() {
                    *v = mode.apply(rows.min[c], rows.step[c], b.q[c], b.prev[c]);
                }
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&va), bits(&vb), "row {i} {mode:?}");
            }
        }
    }
}
