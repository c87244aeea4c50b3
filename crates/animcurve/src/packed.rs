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
//! Each playing instance owns a [`PackedCursor`]: where it is in the rows (and spans). Playing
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
//! let mut cursor = packed.cursor();
//! let mut frame = [0.0; 3];
//! for f in 0..120 {
//!     let t = f as f64 / 60.0;
//!     packed.decode(t, &mut cursor, &mut frame).unwrap();
//!     for (c, ch) in clip.channels().iter().enumerate() {
//!         assert_eq!(frame[c].to_bits(), ch.evaluate(t).to_bits());
//!     }
//! }
//! assert!(packed.bytes() < 3 * 120 * 4, "smaller than f32 samples");
//! ```

use crate::clip::{AnyChannel, Clip, ClipError};
use crate::compress::{
    hermite_phase_weights, kept_slope_between, read_bits, sample_position, unzigzag, zigzag, BitWriter,
    CompressedChannel, GridForm, Method,
};
use crate::extrapolation::{evaluate_extrapolated, Ends, Extrapolation, KeyRange, Query};
use std::sync::atomic::{AtomicU64, Ordering};

/// Indices per segment.
const SEGMENT: usize = 32;
/// Bits of a header's width field (the width less one).
const WIDTH_BITS: u32 = 6;
/// The widest field written (the bit writer's limit; wider channels are kept as they are).
const MAX_FIELD: u32 = 40;
const NOWHERE: u32 = u32::MAX;

fn bits_for(v: u64) -> u32 {
    64 - v.leading_zeros()
}

/// Bits of a two's complement field that holds `v`.
fn signed_bits(v: i64) -> u32 {
    bits_for((v ^ (v >> 63)) as u64) + 1
}

/// How a sequence of grid indices is cut into segments: each segment's first index, the
/// step into it (0 for the first) and the second differences of the rest, with the widths
/// they need.
struct Segments {
    first: Vec<i64>,
    step: Vec<i64>,
    residuals: Vec<Vec<i64>>,
    widths: Vec<u32>,
    base: i64,
    first_bits: u32,
    step_bits: u32,
}

impl Segments {
    /// `None` when an index reaches [`MAX_INDEX`] or a field would be wider than the bit
    /// writer takes: far beyond any clip; such a channel is kept as it is.
    fn of(q: &[i64]) -> Option<Segments> {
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

    fn header(&self, s: usize, w: &mut BitWriter) {
        w.put((self.first[s] - self.base) as u64, self.first_bits);
        w.put(zigzag(self.step[s]), self.step_bits);
        w.put(self.widths[s] as u64 - 1, WIDTH_BITS);
    }
}

/// A grid channel on its way into the rows: output index, min, step, extrapolation, segments.
type GridParts = (usize, f64, f64, Outside, Segments);

/// How a group's channels are sampled.
#[derive(Clone, Copy, Debug)]
struct Timing {
    start: f64,
    period: f64,
    count: usize,
}

impl Timing {
    fn end(&self) -> f64 {
        self.start + (self.count - 1) as f64 * self.period
    }

    #[inline(always)]
    fn position(&self, local: f64) -> (usize, f64) {
        sample_position(self.start, self.period, self.count, local)
    }
}

/// What times outside the sampled range need (the channel's `Ends` less its timing).
#[derive(Clone, Copy, Debug)]
struct Outside {
    p0: f64,
    p1: f64,
    slope_before: f64,
    slope_after: f64,
    before: Extrapolation,
    after: Extrapolation,
}

impl Outside {
    fn of(c: &CompressedChannel) -> Option<Outside> {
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
    fn ends(&self, timing: &Timing) -> Ends {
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

/// A grid channel's header fields and its extrapolation.
#[derive(Clone, Copy, Debug)]
struct GridCold {
    base: i64,
    first_bits: u8,
    step_bits: u8,
    outside: Outside,
}

/// Lanes are processed four at a time; the lane arrays are padded to a multiple of this
/// with lanes that read the row's first bit and are never written out.
const LANES: usize = 4;

/// The largest grid index a row channel may hold: its exact `f64` conversion is then the
/// same on every path (the vector path converts through the 2^52 + 2^51 bias).
const MAX_INDEX: i64 = 1 << 50;

/// The grid channels of a group, row by row: for each segment the headers of every channel,
/// then for each later index a row with every channel's residual in that channel's width
/// for the segment. A frame reads one row.
#[derive(Clone, Debug, Default)]
struct Rows {
    /// With 8 zero bytes after the last bit, so every read is one unaligned 8-byte load.
    data: Vec<u8>,
    /// The bit position of every segment.
    segments: Vec<u64>,
    /// Per lane (padded): a channel's value is `min + step * index`, written to `out`.
    min: Vec<f64>,
    step: Vec<f64>,
    out: Vec<usize>,
    cold: Vec<GridCold>,
}

/// Where an instance is in a group's rows: the index every grid channel holds (`at`), each
/// lane's index and the one before, and where the next row is; per lane, where its residual
/// lies in a row of the current segment (offset, `64 - width`, and the sign bit).
#[derive(Clone, Debug)]
struct RowState {
    at: u32,
    row: u64,
    row_bits: u64,
    q: Vec<i64>,
    prev: Vec<i64>,
    offset: Vec<u64>,
    shift: Vec<u64>,
    sign: Vec<u64>,
    /// Per lane, its field's place after its chunk's first field, and its width's mask; per
    /// chunk of four lanes, whether their fields fit one 8-byte read at any bit offset.
    rel: Vec<u64>,
    mask: Vec<u64>,
    whole: Vec<bool>,
}

/// An instance's place in a group's grid rows, and the frame decoded there for times
/// outside the range.
#[derive(Clone, Debug)]
struct GridState {
    rows: RowState,
    scratch: Scratch,
}

/// Values of a whole group decoded for a time outside the range, and at which sample and
/// fraction: channels with the same extrapolation modes map to the same time, so the
/// group is decoded there once for all of them.
#[derive(Clone, Debug)]
struct Scratch {
    values: Vec<f64>,
    at: Option<(usize, u64)>,
}

impl Scratch {
    fn new(channels: usize) -> Scratch {
        Scratch {
            values: vec![0.0; channels],
            at: None,
        }
    }
}

impl RowState {
    fn new(channels: usize) -> RowState {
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

    fn bytes(&self) -> usize {
        std::mem::size_of::<RowState>() + self.q.len() * 8 * 8 + self.whole.len()
    }
}

impl Rows {
    fn build(channels: Vec<GridParts>, count: usize) -> Rows {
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

    fn bytes(&self) -> usize {
        self.data.len()
            + 8 * self.segments.len()
            + 8 * (self.min.len() + self.step.len() + self.out.len())
            + self.cold.len() * std::mem::size_of::<GridCold>()
    }

    /// Every channel at the first index of segment `s`.
    fn enter_segment(&self, st: &mut RowState, s: usize) {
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
    fn step_row(&self, st: &mut RowState) {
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
    fn move_to(&self, st: &mut RowState, target: usize) {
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
    fn decode(&self, st: &mut RowState, count: usize, s: usize, u: f64, out: &mut [f64], by_lane: bool) {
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
fn lerp(a: f64, b: f64, u: f64) -> f64 {
    a + u * (b - a)
}

/// A constant channel's value a fraction `u` past a sample: `v + u (v - v)` as
/// `value_between` computes it for equal neighbours (so `-0.0` becomes `+0.0` between samples).
#[inline(always)]
fn held(v: f64, u: f64) -> f64 {
    if u == 0.0 {
        v
    } else {
        lerp(v, v, u)
    }
}

/// How a frame's two samples make its value (`CompressedChannel::value_between`).
#[derive(Clone, Copy, Debug)]
enum Blend {
    /// On a sample: its value.
    On,
    /// A fraction of the way to the next sample.
    Between(f64),
    /// Between the last sample and itself (so `-0.0` becomes `+0.0`, as there).
    Equal(f64),
}

impl Blend {
    #[inline(always)]
    fn apply(self, min: f64, step: f64, q: i64, prev: i64) -> f64 {
        let b = min + step * q as f64;
        match self {
            Blend::On => b,
            Blend::Between(u) => lerp(min + step * prev as f64, b, u),
            Blend::Equal(u) => lerp(b, b, u),
        }
    }
}

/// One row step without vector instructions (the same integers as the vector path).
fn step_row_scalar(data: &[u8], st: &mut RowState) {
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

#[cfg(target_arch = "x86_64")]
mod simd {
    use super::{Blend, KeptGroup, KeptState, RowState};
    use std::arch::x86_64::*;

    /// `Blend::apply` four lanes at a time, each value written to `frame[outs[lane]]`. An
    /// index below 2^51 in magnitude converts to `f64` exactly by adding it to the bits of
    /// 2^52 + 2^51 and subtracting that number, the same value `as f64` gives; then the same
    /// multiply and adds, in the same order.
    ///
    /// # Safety
    /// avx2 must be present; `min`, `step` and the lane arrays must have one length, a
    /// multiple of 4, and `outs` no more; every index must be below 2^51 in magnitude.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn write(
        st: &RowState,
        min: &[f64],
        step: &[f64],
        mode: Blend,
        outs: &[usize],
        frame: &mut [f64],
    ) {
        let n = outs.len();
        let bias = _mm256_set1_epi64x(0x4338_0000_0000_0000);
        let bias_value = _mm256_set1_pd(6_755_399_441_055_744.0);
        let exact = |q: __m256i| _mm256_sub_pd(_mm256_castsi256_pd(_mm256_add_epi64(q, bias)), bias_value);
        let mut c = 0;
        while c < n {
            // SAFETY: c + 4 <= the padded length of every lane array (the caller's contract).
            let v = unsafe {
                let lo = _mm256_loadu_pd(min.as_ptr().add(c));
                let scale = _mm256_loadu_pd(step.as_ptr().add(c));
                let q = _mm256_loadu_si256(st.q.as_ptr().add(c) as *const __m256i);
                let b = _mm256_add_pd(lo, _mm256_mul_pd(scale, exact(q)));
                match mode {
                    Blend::On => b,
                    Blend::Between(u) => {
                        let p = _mm256_loadu_si256(st.prev.as_ptr().add(c) as *const __m256i);
                        lerp4(_mm256_add_pd(lo, _mm256_mul_pd(scale, exact(p))), b, u)
                    }
                    Blend::Equal(u) => lerp4(b, b, u),
                }
            };
            put4(v, outs, c, frame);
            c += 4;
        }
    }

    /// `super::lerp` four lanes at a time: `a + u (b - a)`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn lerp4(a: __m256d, b: __m256d, u: f64) -> __m256d {
        _mm256_add_pd(a, _mm256_mul_pd(_mm256_set1_pd(u), _mm256_sub_pd(b, a)))
    }

    /// Write four lanes of `v` to `frame[outs[c..]]` (fewer at the end), straight from
    /// the register.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn put4(v: __m256d, outs: &[usize], c: usize, frame: &mut [f64]) {
        // Four channels in a row of the clip (lanes are in clip order): one store.
        if let (Some(&first), Some(&last)) = (outs.get(c), outs.get(c + 3)) {
            if last == first + 3 {
                if let Some(slots) = frame.get_mut(first..first + 4) {
                    // SAFETY: four f64 slots in bounds.
                    unsafe { _mm256_storeu_pd(slots.as_mut_ptr(), v) };
                    return;
                }
            }
        }
        let mut put = |k: usize, value: f64| {
            if let Some(slot) = outs.get(c + k).and_then(|&o| frame.get_mut(o)) {
                *slot = value;
            }
        };
        let (low, high) = (_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v));
        put(0, _mm_cvtsd_f64(low));
        put(1, _mm_cvtsd_f64(_mm_unpackhi_pd(low, low)));
        put(2, _mm_cvtsd_f64(high));
        put(3, _mm_cvtsd_f64(_mm_unpackhi_pd(high, high)));
    }

    /// `KeptGroup::write` for every group, four lanes at a time (the same operations in
    /// the same order).
    ///
    /// # Safety
    /// avx2 must be present; each state's lane arrays must have its group's channel count
    /// padded to a multiple of 4.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn write_kept(groups: &[KeptGroup], states: &[KeptState], frame: &mut [f64]) {
        for (g, st) in groups.iter().zip(states) {
            let outs = &g.rows.out;
            // SAFETY (every load below): c + 4 <= the padded length of every lane array.
            let load = |a: &[f64], c: usize| unsafe { _mm256_loadu_pd(a.as_ptr().add(c)) };
            let cubic = |[a, b, cc, d]: [f64; 4], c: usize| {
                let ab = _mm256_add_pd(
                    _mm256_mul_pd(_mm256_set1_pd(a), load(&st.v0, c)),
                    _mm256_mul_pd(_mm256_set1_pd(b), load(&st.slope0, c)),
                );
                let abc = _mm256_add_pd(ab, _mm256_mul_pd(_mm256_set1_pd(cc), load(&st.v1, c)));
                _mm256_add_pd(abc, _mm256_mul_pd(_mm256_set1_pd(d), load(&st.slope1, c)))
            };
            match st.second {
                None => {
                    for c in (0..outs.len()).step_by(4) {
                        put4(cubic(st.first, c), outs, c, frame);
                    }
                }
                Some((w, u)) => {
                    for c in (0..outs.len()).step_by(4) {
                        put4(lerp4(cubic(st.first, c), cubic(w, c), u), outs, c, frame);
                    }
                }
            }
        }
    }

    /// `step_row_scalar` four lanes at a time: read the four fields (one 8-byte read when they
    /// fit in it, else one each), shift each into place, sign-extend with the lane's sign bit
    /// (`(x ^ m) - m`), then the same integer update.
    ///
    /// # Safety
    /// avx2 must be present; the lane arrays must have one length, a multiple of 4; every
    /// `row + offset` must leave 8 readable bytes in `data` at its byte.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn step_row(data: &[u8], st: &mut RowState) {
        let n = st.q.len();
        let base = data.as_ptr() as *const i64;
        let row = _mm256_set1_epi64x(st.row as i64);
        let seven = _mm256_set1_epi64x(7);
        let (q, prev) = (st.q.as_mut_ptr(), st.prev.as_mut_ptr());
        let (offset, shift, sign) = (st.offset.as_ptr(), st.shift.as_ptr(), st.sign.as_ptr());
        let (rel, mask) = (st.rel.as_ptr(), st.mask.as_ptr());
        let mut c = 0;
        while c < n {
            // SAFETY: c + 4 <= n for every array (the caller's contract).
            unsafe {
                let load = |p: *const u64| _mm256_loadu_si256(p.add(c) as *const __m256i);
                let read = |bit: u64| {
                    (base as *const u8)
                        .add((bit >> 3) as usize)
                        .cast::<i64>()
                        .read_unaligned()
                };
                let m = load(sign);
                let field = if st.whole[c / 4] {
                    // The chunk's four fields are adjacent: one read, each lane shifts its own.
                    let bit = st.row + *offset.add(c);
                    let word = _mm256_set1_epi64x(read(bit));
                    let at = _mm256_add_epi64(load(rel), _mm256_set1_epi64x((bit & 7) as i64));
                    _mm256_and_si256(_mm256_srlv_epi64(word, at), load(mask))
                } else {
                    // Four scalar loads: faster than a gather on the cores measured.
                    let pos = _mm256_add_epi64(row, load(offset));
                    let at = |k: usize| read(st.row + *offset.add(c + k));
                    let word = _mm256_set_epi64x(at(3), at(2), at(1), at(0));
                    let sh = load(shift);
                    let up = _mm256_sllv_epi64(word, _mm256_sub_epi64(sh, _mm256_and_si256(pos, seven)));
                    _mm256_srlv_epi64(up, sh)
                };
                let residual = _mm256_sub_epi64(_mm256_xor_si256(field, m), m);
                let now = _mm256_loadu_si256(q.add(c) as *const __m256i);
                let before = _mm256_loadu_si256(prev.add(c) as *const __m256i);
                let next = _mm256_add_epi64(_mm256_sub_epi64(_mm256_add_epi64(now, now), before), residual);
                _mm256_storeu_si256(q.add(c) as *mut __m256i, next);
                _mm256_storeu_si256(prev.add(c) as *mut __m256i, now);
            }
            c += 4;
        }
    }
}

/// A set of channels decoded together (the rows, or a kept group): what a channel of it
/// needs to be evaluated on its own through the shared extrapolation mapping.
trait Lanes {
    type State;
    fn outside(&self, lane: usize) -> Outside;
    /// Every lane at sample `s` and fraction `u` into `values[lane]`.
    fn decode_lanes(&self, count: usize, st: &mut Self::State, s: usize, u: f64, values: &mut [f64]);
    fn scratch(st: &mut Self::State) -> &mut Scratch;
}

/// One channel of a `Lanes` as a `KeyRange`: a time in the range decodes the whole set
/// there once (channels with the same modes map to the same time) and reads this lane.
struct LaneView<'a, L> {
    lanes: &'a L,
    timing: &'a Timing,
    lane: usize,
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

/// The `resampled` channels of a group that keep one sample in `stride`: their kept
/// samples are grid indices too, so they are rows over the kept samples; their spans begin
/// and end at the same samples, so a frame computes the cubic's weights once for them and
/// then each channel is four multiply-adds, four lanes at a time.
#[derive(Clone, Debug)]
struct KeptGroup {
    stride: usize,
    /// Kept samples per channel.
    kept: usize,
    rows: Rows,
}

/// An instance's place in a `KeptGroup`: the span (samples `p0..=p1`) every channel holds,
/// the rows at its last kept sample, the values of the last four kept samples read (a ring:
/// kept sample `i` in slot `i % 4`), and per lane (padded to 4) the span's end values and
/// slopes.
#[derive(Clone, Debug)]
struct KeptState {
    span: u32,
    p0: usize,
    p1: usize,
    rows: RowState,
    ring: [Vec<f64>; 4],
    v0: Vec<f64>,
    v1: Vec<f64>,
    slope0: Vec<f64>,
    slope1: Vec<f64>,
    /// How the frame being decoded weighs the span: its sample, and the next one with the
    /// fraction of the way to it.
    first: [f64; 4],
    second: Option<([f64; 4], f64)>,
    scratch: Scratch,
}

impl KeptState {
    fn new(channels: usize) -> KeptState {
        let lanes = channels.div_ceil(LANES) * LANES;
        KeptState {
            span: NOWHERE,
            p0: 1,
            p1: 0,
            rows: RowState::new(channels),
            ring: std::array::from_fn(|_| vec![0.0; lanes]),
            v0: vec![0.0; lanes],
            v1: vec![0.0; lanes],
            slope0: vec![0.0; lanes],
            slope1: vec![0.0; lanes],
            first: [1.0, 0.0, 0.0, 0.0],
            second: None,
            scratch: Scratch::new(channels),
        }
    }

    fn bytes(&self) -> usize {
        std::mem::size_of::<KeptState>() + self.rows.bytes() + self.v0.len() * 8 * 8 + self.scratch.values.len() * 8
    }
}

impl KeptGroup {
    fn bytes(&self) -> usize {
        std::mem::size_of::<KeptGroup>() + self.rows.bytes()
    }

    /// The rows at kept sample `c`, the values of kept samples `c - 3 ..= c` in the ring.
    fn window_to(&self, st: &mut KeptState, c: usize) {
        let at = st.rows.at as usize;
        if st.rows.at == NOWHERE || c < at || c - at > 4 {
            self.rows.move_to(&mut st.rows, c.saturating_sub(3));
            self.keep_value(st);
        }
        while (st.rows.at as usize) < c {
            let next = st.rows.at as usize + 1;
            self.rows.move_to(&mut st.rows, next);
            self.keep_value(st);
        }
    }

    /// The value of the kept sample the rows hold, into its ring slot.
    #[inline]
    fn keep_value(&self, st: &mut KeptState) {
        let slot = &mut st.ring[st.rows.at as usize % 4];
        let rows = &self.rows;
        for (((v, &q), &min), &step) in slot.iter_mut().zip(&st.rows.q).zip(&rows.min).zip(&rows.step) {
            *v = min + step * q as f64;
        }
    }

    /// Every channel's values and slopes for span `m`: what `KeptSpan::read` gives (the
    /// same neighbours, divisions and values).
    fn enter_span(&self, count: usize, st: &mut KeptState, m: usize) {
        let c = (m + 2).min(self.kept - 1);
        self.window_to(st, c);
        let (k, n) = (self.stride, self.kept);
        let ring = &st.ring;
        let at = |i: usize| &ring[i % 4];
        let slope = |between: Option<(usize, usize, f64)>, out: &mut [f64]| match between {
            Some((a, b, samples)) => {
                for ((o, &vb), &va) in out.iter_mut().zip(at(b)).zip(at(a)) {
                    *o = (vb - va) / samples;
                }
            }
            None => out.fill(0.0),
        };
        slope(kept_slope_between(m, k, count, n), &mut st.slope0);
        slope(kept_slope_between(m + 1, k, count, n), &mut st.slope1);
        st.v0.copy_from_slice(at(m));
        st.v1.copy_from_slice(at(m + 1));
        st.span = m as u32;
        st.p0 = m * self.stride;
        st.p1 = (st.p0 + self.stride).min(count - 1);
    }

    /// The span holding sample `s` and how sample `s` and fraction `u` weigh it (into
    /// `st.first` and `st.second`).
    #[inline]
    fn prepare(&self, count: usize, st: &mut KeptState, s: usize, u: f64) {
        let s = s.min(count - 1);
        if !(st.p0 <= s && s < st.p1) {
            // Playing forward enters the next span, found without a division.
            let m = if st.span != NOWHERE && s >= st.p1 && s - st.p1 < self.stride {
                (st.span as usize + 1).min(self.kept - 2)
            } else {
                (s / self.stride).min(self.kept - 2)
            };
            if st.span as usize != m {
                self.enter_span(count, st, m);
            }
        }
        // At the span's ends the weights are exactly (1, 0, 0, 0) and (0, 0, 1, 0), and the
        // sum is exactly the end value: slopes are finite and a kept value `min + step * q`
        // is never -0.0, so adding the zero terms changes nothing.
        let d = st.p1 - st.p0;
        st.first = hermite_phase_weights(s - st.p0, d);
        st.second = (u != 0.0).then(|| (hermite_phase_weights((s + 1).min(count - 1) - st.p0, d), u));
    }

    /// Every channel's value as prepared (what `value_between` gives), into
    /// `out[channel's output index]` or, with `by_lane`, `out[lane]`.
    fn write(&self, st: &KeptState, out: &mut [f64], by_lane: bool) {
        let cubic = |[a, b, c, d]: [f64; 4], lane: usize| {
            a * st.v0[lane] + b * st.slope0[lane] + c * st.v1[lane] + d * st.slope1[lane]
        };
        for (lane, &o) in self.rows.out.iter().enumerate() {
            let a = cubic(st.first, lane);
            let v = match st.second {
                None => a,
                Some((w, u)) => lerp(a, cubic(w, lane), u),
            };
            out[if by_lane { lane } else { o }] = v;
        }
    }
}

/// Every kept group's values as prepared, into `frame`.
#[inline]
fn write_kept(groups: &[KeptGroup], states: &[KeptState], frame: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: avx2 is present; each state was made for its group (lane arrays padded
        // to its channel count).
        unsafe { simd::write_kept(groups, states, frame) };
        return;
    }
    for (g, st) in groups.iter().zip(states) {
        g.write(st, frame, false);
    }
}

impl Lanes for KeptGroup {
    type State = KeptState;
    fn outside(&self, lane: usize) -> Outside {
        self.rows.cold[lane].outside
    }
    fn decode_lanes(&self, count: usize, st: &mut KeptState, s: usize, u: f64, values: &mut [f64]) {
        self.prepare(count, st, s, u);
        self.write(st, values, true);
    }
    fn scratch(st: &mut KeptState) -> &mut Scratch {
        &mut st.scratch
    }
}

/// A `constant` channel as a `KeyRange`: what `CompressedChannel` gives for it (equal ends,
/// zero slopes, and `v + u (v - v)` between samples).
struct ConstantView<'a> {
    value: f64,
    timing: &'a Timing,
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
struct Group {
    timing: Timing,
    rows: Rows,
    kept: Vec<KeptGroup>,
    /// Constant channels: where they go, their value, and their extrapolation modes.
    constant_outs: Vec<usize>,
    constant_values: Vec<f64>,
    constant_modes: Vec<(Extrapolation, Extrapolation)>,
    /// `raw32` and `raw64` channels (and any too wide for the rows), read as they are.
    direct: Vec<(usize, CompressedChannel)>,
}

/// A clip's compressed channels kept compressed for whole-frame playback (module notes).
#[derive(Clone, Debug)]
pub struct PackedClip {
    channels: usize,
    groups: Vec<Group>,
    /// Channels of other kinds (and empty ones), evaluated as they are.
    others: Vec<(usize, AnyChannel)>,
    id: u64,
}

/// One playing instance's bookkeeping for a [`PackedClip`]: where it is in each group's
/// rows and spans.
#[derive(Clone, Debug, Default)]
pub struct PackedCursor {
    id: u64,
    groups: Vec<(GridState, Vec<KeptState>)>,
}

impl PackedCursor {
    /// Bytes this cursor holds.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<PackedCursor>()
            + self
                .groups
                .iter()
                .map(|(grid, kept)| {
                    grid.rows.bytes() + 8 * grid.scratch.values.len() + kept.iter().map(KeptState::bytes).sum::<usize>()
                })
                .sum::<usize>()
    }
}

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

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

    /// Number of channels (the frame length `decode` fills).
    pub fn len(&self) -> usize {
        self.channels
    }

    /// True without channels.
    pub fn is_empty(&self) -> bool {
        self.channels == 0
    }

    /// A cursor for one playing instance (shareable clip, one cursor each).
    pub fn cursor(&self) -> PackedCursor {
        PackedCursor {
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
    pub fn decode(&self, t: f64, cursor: &mut PackedCursor, frame: &mut [f64]) -> Result<(), ClipError> {
        if frame.len() != self.channels {
            return Err(ClipError::WrongLength {
                what: "the frame",
                expected: self.channels,
                found: frame.len(),
            });
        }
        if cursor.id != self.id || cursor.groups.len() != self.groups.len() {
            *cursor = self.cursor();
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

#[cfg(test)]
mod tests {
    use super::*;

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
