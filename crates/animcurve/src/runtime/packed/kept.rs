//! Kept groups: the `resampled` channels that keep one sample in the same stride, decoded
//! together so a frame computes the cubic's weights once for all of them.

use super::*;
use crate::compressed::resample::{hermite_phase_weights, kept_slope_between};

/// The `resampled` channels of a group that keep one sample in `stride`: their kept
/// samples are grid indices too, so they are rows over the kept samples; their spans begin
/// and end at the same samples, so a frame computes the cubic's weights once for them and
/// then each channel is four multiply-adds, four lanes at a time.
#[derive(Clone, Debug)]
pub(crate) struct KeptGroup {
    pub(crate) stride: usize,
    /// Kept samples per channel.
    pub(crate) kept: usize,
    pub(crate) rows: Rows,
}

/// An instance's place in a `KeptGroup`: the span (samples `p0..=p1`) every channel holds,
/// the rows at its last kept sample, the values of the last four kept samples read (a ring:
/// kept sample `i` in slot `i % 4`), and per lane (padded to 4) the span's end values and
/// slopes.
#[derive(Clone, Debug)]
pub(crate) struct KeptState {
    pub(crate) span: u32,
    pub(crate) p0: usize,
    pub(crate) p1: usize,
    pub(crate) rows: RowState,
    pub(crate) ring: [Vec<f64>; 4],
    pub(crate) v0: Vec<f64>,
    pub(crate) v1: Vec<f64>,
    pub(crate) slope0: Vec<f64>,
    pub(crate) slope1: Vec<f64>,
    /// How the frame being decoded weighs the span: its sample, and the next one with the
    /// fraction of the way to it.
    pub(crate) first: [f64; 4],
    pub(crate) second: Option<([f64; 4], f64)>,
    pub(crate) scratch: Scratch,
}

impl KeptState {
    pub(crate) fn new(channels: usize) -> KeptState {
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

    pub(crate) fn bytes(&self) -> usize {
        std::mem::size_of::<KeptState>() + self.rows.bytes() + self.v0.len() * 8 * 8 + self.scratch.values.len() * 8
    }
}

impl KeptGroup {
    pub(crate) fn bytes(&self) -> usize {
        std::mem::size_of::<KeptGroup>() + self.rows.bytes()
    }

    /// The rows at kept sample `c`, the values of kept samples `c - 3 ..= c` in the ring.
    pub(crate) fn window_to(&self, st: &mut KeptState, c: usize) {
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
    pub(crate) fn keep_value(&self, st: &mut KeptState) {
        let slot = &mut st.ring[st.rows.at as usize % 4];
        let rows = &self.rows;
        for (((v, &q), &min), &step) in slot.iter_mut().zip(&st.rows.q).zip(&rows.min).zip(&rows.step) {
            *v = min + step * q as f64;
        }
    }

    /// Every channel's values and slopes for span `m`: what `KeptSpan::read` gives (the
    /// same neighbours, divisions and values).
    pub(crate) fn enter_span(&self, count: usize, st: &mut KeptState, m: usize) {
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
    pub(crate) fn prepare(&self, count: usize, st: &mut KeptState, s: usize, u: f64) {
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
    pub(crate) fn write(&self, st: &KeptState, out: &mut [f64], by_lane: bool) {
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
pub(crate) fn write_kept(groups: &[KeptGroup], states: &[KeptState], frame: &mut [f64]) {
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
