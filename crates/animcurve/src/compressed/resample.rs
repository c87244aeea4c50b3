//! The `resampled` methods' geometry: which samples a stride keeps, and the cubic through
//! the kept ones that gives every other sample (shared by the channel and the packed form).

/// How many samples a stride keeps, without listing them (a corrupt file may claim
/// billions of samples; nothing is allocated until the data proves them).
pub(super) fn kept_count(count: usize, stride: usize) -> usize {
    match count {
        0 => 0,
        n => {
            let stride = stride.max(1);
            let last = n - 1;
            last / stride + 1 + usize::from(last % stride != 0)
        }
    }
}

/// Indices kept by a stride: 0, k, 2k, ... and the last sample.
pub(crate) fn kept_indices(count: usize, stride: usize) -> Vec<usize> {
    if count == 0 {
        return Vec::new();
    }
    let mut kept: Vec<usize> = (0..count).step_by(stride.max(1)).collect();
    if kept.last() != Some(&(count - 1)) {
        kept.push(count - 1);
    }
    kept
}

/// Sample `i` reconstructed from kept samples by a Catmull-Rom cubic on their positions.
pub(crate) fn resampled_value(i: usize, k: usize, count: usize, kept: &impl Fn(usize) -> f64) -> f64 {
    let m = i / k; // kept sample at or before i
    if kept_position(m, k, count) == i {
        return kept(m);
    }
    KeptSpan::read(m, k, count, kept).value(i)
}

/// [`resampled_value`] of samples `i` and `i + 1` (clamped to the last) together: both lie
/// in one span between kept samples, so its kept values and slopes are read once (the
/// values are the same bits as two separate calls give).
pub(super) fn resampled_pair(i: usize, k: usize, count: usize, kept: &impl Fn(usize) -> f64) -> (f64, f64) {
    let next = (i + 1).min(count - 1);
    let m = i / k;
    if kept_position(m, k, count) == i {
        if next == i {
            return (kept(m), kept(m));
        }
        if kept_position(m + 1, k, count) == next {
            return (kept(m), kept(m + 1));
        }
    }
    let span = KeptSpan::read(m, k, count, kept);
    (span.value(i), span.value(next))
}

/// The slope at kept sample `j` (per sample) is `(kept(b) - kept(a)) / samples` with
/// these neighbours (one-sided at the ends), or 0 when there is only one kept sample.
/// `n_kept` is `kept_count(count, k)`.
#[inline]
pub(crate) fn kept_slope_between(j: usize, k: usize, count: usize, n_kept: usize) -> Option<(usize, usize, f64)> {
    let (a, b) = (j.saturating_sub(1), (j + 1).min(n_kept - 1));
    let pos = |m: usize| kept_position(m, k, count);
    (b > a).then(|| (a, b, (pos(b) - pos(a)) as f64))
}

/// Where kept sample `m` is among the `count` samples (every `k`-th, and the last).
pub(super) fn kept_position(m: usize, k: usize, count: usize) -> usize {
    (m * k).min(count - 1)
}

/// The span from kept sample `m` to the next: where they are, their values, and the
/// slopes per sample from their neighbouring kept samples (one-sided at the ends).
pub(super) struct KeptSpan {
    p0: usize,
    p1: usize,
    v0: f64,
    v1: f64,
    slope0: f64,
    slope1: f64,
}

impl KeptSpan {
    pub(super) fn read(m: usize, k: usize, count: usize, kept: &impl Fn(usize) -> f64) -> KeptSpan {
        let pos = |m: usize| kept_position(m, k, count);
        let n_kept = kept_count(count, k);
        let slope = |j: usize| -> f64 {
            match kept_slope_between(j, k, count, n_kept) {
                Some((a, b, samples)) => (kept(b) - kept(a)) / samples,
                None => 0.0,
            }
        };
        KeptSpan {
            p0: pos(m),
            p1: pos(m + 1),
            v0: kept(m),
            v1: kept(m + 1),
            slope0: slope(m),
            slope1: slope(m + 1),
        }
    }

    /// The cubic Hermite value at sample `i` (a kept sample gives its own value).
    pub(super) fn value(&self, i: usize) -> f64 {
        if i == self.p0 {
            return self.v0;
        }
        if i == self.p1 {
            return self.v1;
        }
        let [a, b, c, d] = hermite_phase_weights(i - self.p0, self.p1 - self.p0);
        a * self.v0 + b * self.slope0 + c * self.v1 + d * self.slope1
    }
}

/// The weights of a span's end values and slopes (per sample) at sample `j` of `d`: the
/// cubic Hermite basis, the slope terms scaled by `d`. One formula for every decoder, so the
/// packed form's weights, computed once per stride, give the same bits as `KeptSpan::value`.
pub(crate) fn hermite_phase_weights(j: usize, d: usize) -> [f64; 4] {
    // Through i64: the same values (far below 2^53), and one instruction each where an
    // unsigned conversion is several on baseline x86-64.
    let d = d as i64 as f64;
    let u = j as i64 as f64 / d;
    let (u2, u3) = (u * u, u * u * u);
    [
        2.0 * u3 - 3.0 * u2 + 1.0,
        (u3 - 2.0 * u2 + u) * d,
        -2.0 * u3 + 3.0 * u2,
        (u3 - u2) * d,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The resampled cubic from the list of kept positions: find the span around `i`, take
    /// central differences of the kept values for its end slopes, evaluate the Hermite cubic.
    fn reference_resampled(i: usize, k: usize, count: usize, kept: &dyn Fn(usize) -> f64) -> f64 {
        let at = kept_indices(count, k);
        let values: Vec<f64> = (0..at.len()).map(kept).collect();
        if let Some(m) = at.iter().position(|&p| p == i) {
            return values[m];
        }
        let m = at.iter().rposition(|&p| p < i).unwrap();
        let central = |j: usize| -> f64 {
            let (lo, hi) = (j.max(1) - 1, (j + 1).min(at.len() - 1));
            if hi == lo {
                return 0.0;
            }
            (values[hi] - values[lo]) / (at[hi] - at[lo]) as f64
        };
        let d = (at[m + 1] - at[m]) as f64;
        let u = (i - at[m]) as f64 / d;
        let (u2, u3) = (u * u, u * u * u);
        (2.0 * u3 - 3.0 * u2 + 1.0) * values[m]
            + (u3 - 2.0 * u2 + u) * d * central(m)
            + (-2.0 * u3 + 3.0 * u2) * values[m + 1]
            + (u3 - u2) * d * central(m + 1)
    }

    #[test]
    fn resampled_pairs_are_the_single_values_bit_for_bit() {
        for count in 1..50usize {
            for k in 2..8usize {
                let kept = |m: usize| ((m * 7919) % 113) as f64 * 0.37 - 20.0;
                for i in 0..count {
                    let next = (i + 1).min(count - 1);
                    let want = (
                        reference_resampled(i, k, count, &kept),
                        reference_resampled(next, k, count, &kept),
                    );
                    let single = (
                        resampled_value(i, k, count, &kept),
                        resampled_value(next, k, count, &kept),
                    );
                    let pair = resampled_pair(i, k, count, &kept);
                    assert_eq!(
                        (single.0.to_bits(), single.1.to_bits()),
                        (want.0.to_bits(), want.1.to_bits()),
                        "{count} {k} {i}"
                    );
                    assert_eq!(
                        (pair.0.to_bits(), pair.1.to_bits()),
                        (want.0.to_bits(), want.1.to_bits()),
                        "{count} {k} {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn kept_count_matches_the_kept_indices() {
        for count in 0..60 {
            for stride in 1..9 {
                assert_eq!(
                    kept_count(count, stride),
                    kept_indices(count, stride).len(),
                    "{count} / {stride}"
                );
            }
        }
    }
}
