//! Compression of sampled channels under a user tolerance: the chooser and the encoders.
//!
//! Every method is real and the per-channel choice is automatic: [`compress`] encodes a
//! channel with each method that can meet `tolerance` (maximum absolute error over every
//! sample, in the channel's units), decodes each result, and keeps the smallest that
//! verifiably meets it:
//!
//! | method | stores | error |
//! |---|---|---|
//! | `constant` | one value | half the range |
//! | `quantize16` | 16 bits a sample over the channel's min..max | half a step |
//! | `fixed` | the fewest bits a sample for min..max that meet the tolerance | half a step |
//! | `delta` | the first value, then quantized differences (error fed back, no drift) | half a step |
//! | `resampled` | every k-th sample (a lower frame rate) in fixed point, cubic in between | verified |
//! | `resampled delta` | the same kept samples as quantized differences (error fed back) | verified |
//! | `predictive rice` | samples on a grid, each predicted from the ones before (value, velocity, or the three steps before by fitted weights), the misses Rice-coded | within the tolerance |
//! | `predictive range` | the same, the misses range-coded | within the tolerance |
//! | `raw32` / `raw64` | the samples as `f32` / `f64` (when nothing smaller meets it) | f32 rounding / 0 |
//!
//! Decoding is exact to the stated bound: the chooser measured it on every sample.
//!
//! ```
//! use animcurve::compress::compress;
//! let values: Vec<f64> = (0..240).map(|i| (i as f64 * 0.05).sin() * 90.0).collect();
//! let c = compress(0.0, 1.0 / 120.0, &values, 0.01).unwrap();
//! assert!(c.report().max_error <= 0.01);
//! assert!(c.report().ratio() > 2.5, "{} bytes for {} f32 bytes", c.bytes(), 4 * values.len());
//! for (i, v) in values.iter().enumerate() {
//!     assert!((c.sample_value(i) - v).abs() <= 0.01);
//! }
//! ```

use super::ChannelFailure;
use crate::compressed::bits::pack;
use crate::compressed::predictor::Predictor;
use crate::compressed::resample::{kept_indices, resampled_value};
use crate::compressed::{range, rice, CompressError, CompressedChannel, CompressedParts, Method};
use crate::extrapolation::Extrapolation;

/// Grid indices `q` (value `origin + q step`) within `tolerance` of every sample, each the
/// one nearest the prediction of `predictor`.
fn tube_grid(values: &[f64], origin: f64, step: f64, tolerance: f64, predictor: Predictor) -> Vec<i64> {
    // A hair inside the tube, so the decoded value's rounding cannot step outside it.
    let reach = tolerance * (1.0 - 1e-9);
    let window = |v: f64| {
        let lo = ((v - reach - origin) / step).ceil() as i64;
        let hi = ((v + reach - origin) / step).floor() as i64;
        let nearest = ((v - origin) / step).round() as i64;
        if lo <= hi {
            (lo, hi)
        } else {
            (nearest, nearest)
        }
    };
    let distance = |x: i64, (lo, hi): (i64, i64)| (lo - x).max(x - hi).max(0);
    let mut q: Vec<i64> = Vec::with_capacity(values.len());
    for (i, &v) in values.iter().enumerate() {
        let (lo, hi) = window(v);
        if i == 0 {
            q.push(((v - origin) / step).round() as i64);
            continue;
        }
        let predicted = predictor.predict(&q, i);
        // Of the points in the window, the one whose error now plus the least error the next
        // sample can then have is smallest (ties: the nearest to the prediction). One step of
        // look-ahead keeps the velocity from being bent late and then overshooting.
        let next = values.get(i + 1).map(|&w| window(w));
        let mut cost = |c: i64| {
            let now = (c - predicted).abs();
            let later = next.map_or(0, |win| {
                q.push(c);
                let following = predictor.predict(&q, i + 1);
                q.pop();
                distance(following, win)
            });
            (now + later, now)
        };
        let mut best = predicted.clamp(lo, hi);
        let mut best_cost = cost(best);
        if hi - lo <= 8 {
            for c in lo..=hi {
                let k = cost(c);
                if k < best_cost {
                    best = c;
                    best_cost = k;
                }
            }
        }
        q.push(best);
    }
    q
}

/// The largest `f32` at most `x`, as `f64` (`x` itself where `f32` has no normal number near
/// it): where a grid's origin or step may be any number, one that takes four bytes to store.
fn single_at_most(x: f64) -> f64 {
    let y = x as f32;
    // (A tiny x that rounds to zero keeps itself: a step must not become 0.)
    if !(y.is_normal() || x == 0.0) {
        return x;
    }
    let y = if f64::from(y) > x { y.next_down() } else { y };
    f64::from(y)
}

/// Differences on a grid of `step` from the first value, each taken from the decoded value
/// before it (the error fed back, so no drift): the encoder of `delta` and `resampled delta`.
fn fed_back_deltas(values: impl Iterator<Item = f64>, step: f64) -> Vec<i64> {
    let mut values = values;
    let Some(first) = values.next() else {
        return Vec::new();
    };
    let mut q = 0i64;
    values
        .map(|v| {
            let d = ((v - (first + step * q as f64)) / step).round() as i64;
            q = q.wrapping_add(d);
            d
        })
        .collect()
}

fn max_error(values: &[f64], decoded: impl Fn(usize) -> f64) -> (f64, usize) {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| ((decoded(i) - v).abs(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
}

/// Bits for quantizing `range` with half-steps within `tol`, and the step.
fn fixed_bits(range: f64, tol: f64) -> Option<(u8, f64)> {
    if tol <= 0.0 {
        return None;
    }
    let levels = (range / (2.0 * tol)).ceil() + 1.0;
    let bits = levels.log2().ceil().max(1.0);
    if bits > 32.0 {
        return None;
    }
    let bits = bits as u8;
    let step = if bits >= 64 {
        0.0
    } else {
        range / (((1u64 << bits) - 1) as f64)
    };
    Some((bits, step))
}

/// What the per-channel choice optimizes once the tolerance is met.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Prefer {
    /// The fewest bytes, every method a candidate (what `compress` does).
    #[default]
    Size,
    /// The fastest whole-frame playback from the compressed form: no `resampled` methods,
    /// whose cubic costs a span's setup and four multiply-adds a sample, so that
    /// [`PackedClip`](crate::packed::PackedClip) decodes each frame as one row of grid
    /// indices. Somewhat larger; the same tolerance guarantee.
    Playback,
}

/// Compress samples taken every `period` seconds from `start`, meeting `tolerance`.
pub fn compress(start: f64, period: f64, values: &[f64], tolerance: f64) -> Result<CompressedChannel, CompressError> {
    compress_preferring(start, period, values, tolerance, Prefer::Size)
}

/// [`compress`] with the candidates `prefer` allows: every method that can meet the
/// tolerance is encoded, and the smallest that verifiably meets it is kept.
pub fn compress_preferring(
    start: f64,
    period: f64,
    values: &[f64],
    tolerance: f64,
    prefer: Prefer,
) -> Result<CompressedChannel, CompressError> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(CompressError::BadTolerance(tolerance));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(CompressError::BadSample(i));
    }
    let mut c = Candidates::new(start, period, values, tolerance);
    // The order candidates are added in decides ties of size (the first one wins).
    c.add_raw()?;
    if c.range > 0.0 {
        c.add_quantized()?;
        c.add_delta()?;
        c.add_predictive()?;
        let strides: &[usize] = match prefer {
            Prefer::Size => &[2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 48, 64],
            Prefer::Playback => &[],
        };
        for &k in strides {
            if c.n < 2 * k {
                break;
            }
            c.add_resampled(k)?;
        }
    }
    c.smallest()
}

/// The candidate encodings of one channel's samples, with what every method needs to know.
struct Candidates<'a> {
    start: f64,
    period: f64,
    values: &'a [f64],
    tolerance: f64,
    n: usize,
    lo: f64,
    hi: f64,
    range: f64,
    /// The smallest candidate so far that meets the tolerance, with its error and where.
    /// Kept alone (a candidate holds its decoded samples, eight bytes each, and a channel
    /// has a dozen candidates or more): the first of equal size wins, as candidates are
    /// offered in order.
    best: Option<(CompressedChannel, f64, usize)>,
}

impl<'a> Candidates<'a> {
    fn new(start: f64, period: f64, values: &'a [f64], tolerance: f64) -> Candidates<'a> {
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        Candidates {
            start,
            period,
            values,
            tolerance,
            n: values.len(),
            lo,
            hi,
            range: if values.is_empty() { 0.0 } else { hi - lo },
            best: None,
        }
    }

    fn build(&self, method: Method, min: f64, step: f64, data: Vec<u8>) -> Result<CompressedChannel, CompressError> {
        CompressedChannel::from_stored(CompressedParts {
            start: self.start,
            period: self.period,
            count: self.n,
            method,
            min,
            step,
            data,
            extrapolation: (Extrapolation::Constant, Extrapolation::Constant),
        })
    }

    fn add(&mut self, method: Method, min: f64, step: f64, data: Vec<u8>) -> Result<(), CompressError> {
        let c = self.build(method, min, step, data)?;
        self.offer(c);
        Ok(())
    }

    /// Keep `c` when it meets the tolerance on every sample and is smaller than the best
    /// so far; returns whether it met the tolerance.
    fn offer(&mut self, c: CompressedChannel) -> bool {
        let (error, at) = self.error_of(&c);
        let meets = error <= self.tolerance;
        if meets && self.best.as_ref().is_none_or(|b| c.bytes() < b.0.bytes()) {
            self.best = Some((c, error, at));
        }
        meets
    }

    /// The largest error of `c` over every sample, and where.
    fn error_of(&self, c: &CompressedChannel) -> (f64, usize) {
        max_error(self.values, |i| c.sample_value(i))
    }

    /// raw64 always meets any tolerance; raw32 when f32 rounding is small enough; constant
    /// when the whole range fits in twice the tolerance.
    fn add_raw(&mut self) -> Result<(), CompressError> {
        let values = self.values;
        self.add(
            Method::Raw64,
            0.0,
            0.0,
            values.iter().flat_map(|v| v.to_le_bytes()).collect(),
        )?;
        self.add(
            Method::Raw32,
            0.0,
            0.0,
            values.iter().flat_map(|v| (*v as f32).to_le_bytes()).collect(),
        )?;
        if self.n > 0 && self.range <= 2.0 * self.tolerance {
            self.add(Method::Constant, 0.5 * (self.lo + self.hi), 0.0, Vec::new())?;
        }
        Ok(())
    }

    /// Fixed point over min..max: 16 bits, and the fewest bits that meet the tolerance.
    fn add_quantized(&mut self) -> Result<(), CompressError> {
        let (values, lo, n) = (self.values, self.lo, self.n);
        let quantized = |bits: u8, step: f64| pack(values.iter().map(|v| ((v - lo) / step).round() as u64), bits, n);
        let step16 = self.range / 65535.0;
        self.add(Method::Quantize16, lo, step16, quantized(16, step16))?;
        if let Some((bits, step)) = fixed_bits(self.range, self.tolerance) {
            self.add(Method::Fixed { bits }, lo, step, quantized(bits, step))?;
        }
        Ok(())
    }

    /// Delta with the error fed back: each difference is taken from the decoded previous value.
    fn add_delta(&mut self) -> Result<(), CompressError> {
        if self.tolerance <= 0.0 {
            return Ok(());
        }
        let step = 2.0 * self.tolerance;
        if let Some((bits, data)) = delta_code(self.values.iter().copied(), step, self.n) {
            self.add(Method::Delta { bits }, self.values[0], step, data)?;
        }
        Ok(())
    }

    /// Grid indices `grid` (origin `origin`, step `step`) predicted by `predictor`, both
    /// ways of coding the errors: Rice codes and the range coder.
    fn add_predicted(
        &mut self,
        predictor: Predictor,
        origin: f64,
        step: f64,
        grid: &[i64],
    ) -> Result<(), CompressError> {
        let order = predictor.order();
        self.add(
            Method::Predictive { order },
            origin,
            step,
            rice::encode(grid, predictor),
        )?;
        self.add(
            Method::PredictiveRange { order },
            origin,
            step,
            range::encode(grid, predictor),
        )
    }

    /// On a grid of step 2 x tolerance (error at most half a step) and on finer grids
    /// (the point within the tolerance that best continues the prediction), predicted by
    /// value, velocity or fitted weights, the prediction errors Rice- and range-coded:
    /// smooth motion misses by little.
    fn add_predictive(&mut self) -> Result<(), CompressError> {
        let (values, lo, range, tolerance) = (self.values, self.lo, self.range, self.tolerance);
        // Indices from 0 up to `reach / step` must stay below 2^31 (the streams' first
        // sample is 32 bits).
        let indices_fit = |reach: f64, step: f64| reach / step < (1u64 << 31) as f64;
        // The grids' origins and steps are `f32` numbers (the largest at most the exact
        // choice, so no sample falls below the origin and no step grows): `.acz` stores them
        // in four bytes each instead of eight.
        let origin = single_at_most(lo);
        let step = single_at_most(2.0 * tolerance);
        if !(tolerance > 0.0 && indices_fit(range + (lo - origin), step)) {
            return Ok(());
        }
        let grid: Vec<i64> = values.iter().map(|v| ((v - origin) / step).round() as i64).collect();
        // Order 3's weights fitted to the samples (the same for every grid).
        let fitted = Predictor::fitted(values);
        for predictor in std::iter::once(Predictor::Velocity).chain(fitted) {
            self.add_predicted(predictor, origin, step, &grid)?;
        }
        // A finer grid leaves a choice: of the points within the tolerance of a sample,
        // take the one nearest the prediction, so the errors to code are mostly zero (the
        // decoded curve keeps its value or velocity until the tolerance tube turns it).
        for predictor in [Predictor::Hold, Predictor::Velocity].into_iter().chain(fitted) {
            // (Without the quarter step a fifth less work, the same bytes under plain
            // tolerances but 6 % more for 0005 under a world tolerance of 1: kept.)
            for fraction in [0.25, 0.5, 0.75, 1.0, 1.5] {
                let step = single_at_most(fraction * tolerance);
                // Half a step off too: data already rounded to the tolerance (mocap files
                // often are) then has two grid points in reach instead of one.
                for shift in [0.0, 0.5] {
                    let origin = single_at_most(lo - tolerance - shift * step);
                    if !indices_fit(range + (lo - origin) + tolerance, step) {
                        continue;
                    }
                    let grid = tube_grid(values, origin, step, tolerance, predictor);
                    self.add_predicted(predictor, origin, step, &grid)?;
                    // Weights fitted again to the tube's own path, which is smoother
                    // than the samples: 1-3 % fewer bytes under a world tolerance.
                    if let Predictor::Linear(_) = predictor {
                        let path: Vec<f64> = grid.iter().map(|&q| q as f64).collect();
                        if let Some(refit) = Predictor::fitted(&path) {
                            let grid = tube_grid(values, origin, step, tolerance, refit);
                            self.add_predicted(refit, origin, step, &grid)?;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// A lower frame rate: keep one sample in `k` where a cubic through the kept ones fits,
    /// the kept samples in fixed point and delta-coded.
    fn add_resampled(&mut self, k: usize) -> Result<(), CompressError> {
        let (values, n) = (self.values, self.n);
        let idx = kept_indices(n, k);
        let exact = |m: usize| values[idx[m]];
        let (shape_error, _) = max_error(values, |i| resampled_value(i, k, n, &exact));
        if shape_error > self.tolerance {
            return Ok(());
        }
        // The cubic can grow a quantization error by up to 1.25x: each encoding starts from
        // that budget and halves it (at most four tries) until the decoded curve verifies.
        let start_budget = (self.tolerance - shape_error) / 1.25;
        let lo = self.lo;
        self.first_that_verifies(start_budget, |c, budget| {
            let (bits, step) = fixed_bits(c.range, budget)?;
            let data = pack(
                idx.iter().map(|&i| ((values[i] - lo) / step).round() as u64),
                bits,
                idx.len(),
            );
            Some(c.build(Method::Resampled { stride: k as u16, bits }, lo, step, data))
        })?;
        // The kept samples delta-coded (error fed back, so no drift): smooth motion at a lower
        // rate still changes little from one kept sample to the next.
        self.first_that_verifies(start_budget, |c, budget| {
            if budget <= 0.0 {
                return None;
            }
            let step = 2.0 * budget;
            let (bits, data) = delta_code(idx.iter().map(|&i| values[i]), step, idx.len())?;
            Some(c.build(
                Method::ResampledDelta { stride: k as u16, bits },
                values[idx[0]],
                step,
                data,
            ))
        })
    }

    /// Encode with `budget`, then half of it, ... (four tries) until the result meets the
    /// tolerance on every sample; add that one. `encode` gives `None` when no encoding can
    /// be made for a budget (the tries end there).
    fn first_that_verifies(
        &mut self,
        mut budget: f64,
        encode: impl Fn(&Self, f64) -> Option<Result<CompressedChannel, CompressError>>,
    ) -> Result<(), CompressError> {
        for _ in 0..4 {
            let Some(c) = encode(self, budget) else {
                break;
            };
            if self.offer(c?) {
                break;
            }
            budget *= 0.5;
        }
        Ok(())
    }

    /// The smallest candidate that verifiably meets the tolerance (raw64 always does), with
    /// its measured error in its report.
    fn smallest(self) -> Result<CompressedChannel, CompressError> {
        let (c, err, at) = self.best.ok_or(CompressError::BadSample(0))?;
        Ok(c.with_measured_error(err, at))
    }
}

/// Differences of `values` on a grid of `step`, error fed back, as the packed `bits`-wide
/// two's complement fields `0, d[1], d[2], ...` (`count` of them); `None` when a
/// difference needs 32 bits or more.
fn delta_code(values: impl Iterator<Item = f64>, step: f64, count: usize) -> Option<(u8, Vec<u8>)> {
    let deltas = fed_back_deltas(values, step);
    let widest = deltas.iter().map(|d| d.unsigned_abs()).max().unwrap_or(0);
    if widest >= (1u64 << 31) {
        return None;
    }
    let bits = (64 - widest.leading_zeros() + 1).clamp(1, 32) as u8;
    let mask = (1u64 << bits) - 1;
    let encoded = std::iter::once(0u64).chain(deltas.iter().map(|&d| (d as u64) & mask));
    Some((bits, pack(encoded, bits, count)))
}

/// Compress every raw (or compressed, re-encoded) channel of a clip in parallel; other
/// kinds are sampled every `period` seconds over their key range first.
/// `tolerance_for(name)` gives each channel's tolerance.
pub fn compress_clip(
    clip: &crate::Clip,
    tolerance_for: impl Fn(&str) -> f64 + Sync,
    period: f64,
    progress: impl Fn(usize) + Sync,
) -> Result<crate::Clip, ChannelFailure<CompressError>> {
    compress_clip_preferring(clip, tolerance_for, period, Prefer::Size, progress)
}

/// Channel `index` of `clip` compressed under `tolerance`: a raw or compressed channel
/// from its samples, any other kind sampled every `period` seconds over its key range
/// (or the clip's range); its extrapolation kept.
pub fn compress_channel(
    clip: &crate::Clip,
    index: usize,
    tolerance: f64,
    period: f64,
    prefer: Prefer,
) -> Result<CompressedChannel, CompressError> {
    let ch = &clip.channels()[index];
    let (start, step, values): (f64, f64, Vec<f64>) = match ch {
        crate::AnyChannel::Raw(r) => (r.start(), r.period(), r.values().to_vec()),
        crate::AnyChannel::Compressed(c) => (
            c.timing().0,
            c.timing().1,
            (0..c.len()).map(|k| c.sample_value(k)).collect(),
        ),
        other => {
            let (a, b) = other.key_range().unwrap_or(clip.range());
            let count = crate::limits::samples_over(b - a, period)?;
            (
                a,
                period,
                (0..count).map(|k| other.evaluate(a + k as f64 * period)).collect(),
            )
        }
    };
    let (before, after) = ch.extrapolation();
    compress_preferring(start, step, &values, tolerance, prefer).map(|c| c.with_extrapolation(before, after))
}

/// [`compress_clip`] with the candidates `prefer` allows.
pub fn compress_clip_preferring(
    clip: &crate::Clip,
    tolerance_for: impl Fn(&str) -> f64 + Sync,
    period: f64,
    prefer: Prefer,
    progress: impl Fn(usize) + Sync,
) -> Result<crate::Clip, ChannelFailure<CompressError>> {
    use rayon::prelude::*;
    let results: Vec<Result<CompressedChannel, ChannelFailure<CompressError>>> = clip
        .names()
        .par_iter()
        .enumerate()
        .map(|(i, name)| {
            let out = compress_channel(clip, i, tolerance_for(name), period, prefer)
                .map_err(|e| ChannelFailure::new(name, e));
            progress(i);
            out
        })
        .collect();
    let mut out = crate::Clip::new(clip.range());
    for (name, r) in clip.names().iter().zip(results) {
        let _ = out.push(name.clone(), r?);
    }
    out.keep_markers_of(clip);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::single_at_most;

    #[test]
    fn grid_numbers_are_the_largest_f32_at_most_the_choice() {
        for x in [0.1, 1.0 / 3.0, -2.7, 1e-30, 123_456.789, -1e-9, 0.5] {
            let y = single_at_most(x);
            // An f32 number, not above x, and the next f32 up is above x.
            assert_eq!(f64::from(y as f32), y, "{x}");
            assert!(y <= x, "{x}: {y}");
            assert!(f64::from((y as f32).next_up()) > x, "{x}: {y}");
        }
        // Exact ones stay; where f32 has no normal number near, the choice itself.
        assert_eq!(single_at_most(0.25), 0.25);
        assert_eq!(single_at_most(0.0), 0.0);
        for x in [1e300, -1e300, 1e-320, 1e-40, -1e-40] {
            assert_eq!(single_at_most(x), x);
        }
        // A tolerance below f32's range still compresses within it.
        let values = [0.0, 3e-318, 1e-317, 2e-317, 2.5e-317];
        let c = super::compress(0.0, 0.1, &values, 1e-320).unwrap();
        assert!(c.report().max_error <= 1e-320, "{:?}", c.report());
    }
}
