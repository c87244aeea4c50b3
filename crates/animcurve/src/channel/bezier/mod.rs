//! Weighted spans: a cubic Bezier in (time, value) whose handles have lengths of their
//! own, as OpenUSD's Ts, Maya's weighted tangents and Blender's handles draw them.
//!
//! A key's side may carry a weight: the time its handle reaches (OpenUSD's tangent
//! width, seconds). The span from key `i` to key `i+1` (`D` long) has control points
//! `(0, p0)`, `(w0, p0 + s0 w0)`, `(D - w1, p1 - s1 w1)`, `(D, p1)` with `s0`, `w0` the
//! first key's out-slope and out-weight and `s1`, `w1` the second's in-slope and
//! in-weight; a side without a weight has `D / 3`, the Hermite's, so a span with no
//! weighted side is the Hermite cubic and is evaluated as before, bit for bit.
//!
//! To evaluate at `t`: solve `x(u) = t` for the Bezier parameter (monotone once each
//! handle is inside the span: one third-order step from the span's guide of `u(x)`,
//! within 1e-12; where the guide is far off, a Newton step more, or safeguarded Newton
//! with bisection to a few ulps; exact at both ends), then `y(u)`. The slope is
//! `y'(u) / x'(u)` (at a zero-length handle's end, where both vanish, the ratio of the
//! second derivatives).
//! Handles long enough to fold the curve back in time (regressive) are shortened along
//! their ratio to the non-regression limit when the span is built: OpenUSD's "keep
//! ratio", which is what its evaluation does, so such a curve plays the same in both.
//! Long handles that do not fold it are kept as they are.

#[cfg(test)]
use super::regression::is_regressive;
use super::regression::keep_ratio;
use crate::fused::Fused;

/// One weighted span: its length and its time and value as cubic polynomials of the
/// Bezier parameter (Horner's form of the Bernstein control points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BezierSpan {
    /// The span's length (seconds).
    pub duration: f64,
    /// `1 / duration`, for the solve's fraction of the span off its usual path.
    inv_duration: f64,
    /// The time cubic in seconds (`x` times the duration), so the usual path's miss is
    /// `x(u) - t` straight from the span-local time.
    x_seconds: [f64; 3],
    /// Its rate's other coefficients, `2 x_seconds[1]` and `3 x_seconds[2]` (the first is
    /// `x_seconds[0]`).
    rate_seconds: [f64; 2],
    /// `GUIDES / duration`: the guide's part straight from the time (not after the
    /// fraction of the span, one product less on the solve's chain).
    parts_per_second: f64,
    /// `x(u) = ((x[2] u + x[1]) u + x[0]) u`, time as a fraction of the span.
    x: [f64; 3],
    /// `y(u) = ((y[3] u + y[2]) u + y[1]) u + y[0]`.
    y: [f64; 4],
    /// Per part `k` of the span's time (from `k / GUIDES` to `(k + 1) / GUIDES`), the
    /// parameter there as a cubic of the position `s` in the part (`c0 + s (c1 + s (c2 +
    /// s c3))`: the cubic Hermite through the parameters and rates `du/dx` at the part's
    /// ends, or the chord where a rate is infinite, at a zero-length handle's end), to
    /// float precision: a guess close enough that one third-order step finishes the
    /// solve (a guess, so float is plenty). Fifth, the largest miss `x(guess) - t`
    /// (seconds) whose Newton step one Chebyshev step turns into a parameter and a value
    /// within 1e-13 ([`BezierSpan::step`]); 0 where x' vanishes, which sends every time
    /// there to the bracketed solve. (On the miss, not on the step: the test then waits
    /// for no division.) Side by side, so what a time reads is 20 bytes in a row (320
    /// bytes a span, only for weighted spans).
    guide: [[f32; 5]; GUIDES],
}

/// One step of the solve (see [`BezierSpan::step`]).
struct Step {
    /// Where it started.
    guess: f64,
    /// The stepped parameter.
    u: f64,
    /// `x(guess) - t`, seconds.
    miss: f64,
    /// The part's limit on `|miss|` for a step to be trusted.
    limit: f64,
    /// `x''(guess) / 2` and `1 / x'(guess)`, for the estimate of a step past the limit.
    half_curvature: f64,
    rate: f64,
}

impl Step {
    /// Whether the step was small enough to trust by its part's limit on the miss (the
    /// usual case: one test, which also fails for a NaN miss). A trusted step is finite
    /// and within about 1e-13 of the root, which is inside the span. Past the limit the
    /// callers ask [`estimate_trusts`] out of line.
    #[inline(always)]
    fn within_limit(&self) -> bool {
        // Strictly: a limit of 0 (x' vanishing in the part) trusts nothing, not even a
        // miss of exactly 0, whose step would divide by the vanished rate.
        self.miss.abs() < self.limit
    }

    /// Its Newton part, `(x(guess) - t) / x'(guess)`.
    fn newton(&self) -> f64 {
        self.miss * self.rate
    }
}

/// Whether a Newton step `newton` past its part's limit is still trusted by the estimate
/// at its start (`x''/2` and `1 / x'` there, the span's `x[2]`).
#[cold]
fn estimate_trusts(newton: f64, half_curvature: f64, rate: f64, x2: f64) -> bool {
    let c2 = half_curvature * rate;
    newton.abs() <= step_limit((2.0 * c2 * c2 - x2 * rate).abs())
}

/// The largest Newton step `n` whose Chebyshev step leaves the parameter and the value
/// within 1e-13 where `|C| = |2 c2^2 - c3|` is at most `c`: `|n|^3 (3 c + 1) <= 1e-13`
/// (see [`BezierSpan::step_limit_between`]). Cold: evaluation asks it only where a
/// step is past its part's stored limit.
#[cold]
fn step_limit(c: f64) -> f64 {
    libm::cbrt(1e-13 / (3.0 * c + 1.0))
}

/// How many times the batch solves at once.
const LANES: usize = 4;

/// How many equal parts of time the solve's guide splits a span into.
const GUIDES: usize = 16;

/// The power-basis coefficients of the Bernstein cubic with control points `p`.
fn power_basis(p: [f64; 4]) -> [f64; 4] {
    [
        p[0],
        3.0 * (p[1] - p[0]),
        3.0 * (p[2] - 2.0 * p[1] + p[0]),
        p[3] - 3.0 * p[2] + 3.0 * p[1] - p[0],
    ]
}

impl BezierSpan {
    /// The span from a key (value `p0`, out-slope `s0`, out-weight `w0`) to the next
    /// (`p1`, in-slope `s1`, in-weight `w1`), `duration` apart; a weight of `None` is the
    /// Hermite's third. Regressive handles are shortened
    /// ([`is_regressive`](crate::channel::is_regressive)).
    pub fn new(duration: f64, p0: f64, s0: f64, w0: Option<f64>, p1: f64, s1: f64, w1: Option<f64>) -> BezierSpan {
        let third = duration / 3.0;
        let (l0, l1) = keep_ratio(w0.unwrap_or(third) / duration, w1.unwrap_or(third) / duration);
        let (w0, w1) = (l0 * duration, l1 * duration);
        let x = power_basis([0.0, w0 / duration, 1.0 - w1 / duration, 1.0]);
        let mut span = BezierSpan {
            duration,
            inv_duration: 1.0 / duration,
            parts_per_second: GUIDES as f64 / duration,
            x: [x[1], x[2], x[3]],
            x_seconds: [x[1] * duration, x[2] * duration, x[3] * duration],
            rate_seconds: [2.0 * x[2] * duration, 3.0 * x[3] * duration],
            y: power_basis([p0, p0 + s0 * w0, p1 - s1 * w1, p1]),
            guide: [[0.0; 5]; GUIDES],
        };
        let mut ends = [(0.0, 0.0); GUIDES + 1];
        for (k, end) in ends.iter_mut().enumerate() {
            let target = k as f64 / GUIDES as f64;
            let u = if k == 0 || k == GUIDES {
                target
            } else {
                span.solve(target, (0.0, 1.0), target)
            };
            *end = (u, 1.0 / span.time_rate(u));
        }
        for k in 0..GUIDES {
            let ((u0, m0), (u1, m1)) = (ends[k], ends[k + 1]);
            let [c0, c1, c2, c3] = if m0.is_finite() && m1.is_finite() {
                let (m0, m1) = (m0 / GUIDES as f64, m1 / GUIDES as f64);
                [u0, m0, 3.0 * (u1 - u0) - 2.0 * m0 - m1, 2.0 * (u0 - u1) + m0 + m1]
            } else {
                [u0, u1 - u0, 0.0, 0.0]
            };
            let limit = span.step_limit_between(u0, u1);
            span.guide[k] = [c0, c1, c2, c3, limit].map(|c| c as f32);
        }
        span
    }

    /// The largest trusted Newton step for starts between parameters `a` and `b` (and
    /// a margin around them, for the guess's own error).
    ///
    /// From a start with Newton step `n`, the Chebyshev step leaves the parameter about
    /// `|n|^3 |C|` off, `C = 2 c2^2 - c3` with `ck = x^(k) / (k! x')`, and so the value
    /// at most `|y'|` times that, `|y'|` being at most 3 times the sum of the value
    /// cubic's coefficients. Over the interval x' is a quadratic (its least value at an
    /// end or its vertex) and x'' is linear (its largest size at an end), which bound
    /// `|c2|` and `|C|`; the limit keeps `|n|^3 (3 |C| + 1)` below 1e-13 (the 1 for a
    /// straight x, where `C` is 0).
    fn step_limit_between(&self, a: f64, b: f64) -> f64 {
        const MARGIN: f64 = 1e-3;
        let (a, b) = ((a - MARGIN).max(0.0), (b + MARGIN).min(1.0));
        let vertex = -self.x[1] / (3.0 * self.x[2]);
        let mut least_rate = self.time_rate(a).min(self.time_rate(b));
        if vertex > a && vertex < b {
            least_rate = least_rate.min(self.time_rate(vertex));
        }
        let curvature = |u: f64| self.time_curvature(u).abs();
        let rate = 1.0 / least_rate;
        if least_rate <= 1e-6 || !rate.is_finite() {
            return 0.0;
        }
        let c2 = 0.5 * curvature(a).max(curvature(b)) * rate;
        let c = 2.0 * c2 * c2 + self.x[2].abs() * rate;
        // On the miss in seconds: |newton| = |miss| / x'(guess) <= |miss| / (least_rate D).
        step_limit(c) * least_rate * self.duration
    }

    fn time_at(&self, u: f64) -> f64 {
        ((self.x[2] * u + self.x[1]) * u + self.x[0]) * u
    }

    fn time_rate(&self, u: f64) -> f64 {
        (3.0 * self.x[2] * u + 2.0 * self.x[1]) * u + self.x[0]
    }

    /// `x''(u)`.
    fn time_curvature(&self, u: f64) -> f64 {
        6.0 * self.x[2] * u + 2.0 * self.x[1]
    }

    fn value_at(&self, u: f64) -> f64 {
        ((self.y[3] * u + self.y[2]) * u + self.y[1]) * u + self.y[0]
    }

    fn value_rate(&self, u: f64) -> f64 {
        (3.0 * self.y[3] * u + 2.0 * self.y[2]) * u + self.y[1]
    }

    /// Ask for the guide's cache lines while the part holding a time is being found
    /// (which waits on the span's own fields): a span met for the first time, as in
    /// playback that steps over keys or seeks, then costs one memory wait, not two.
    #[inline(always)]
    fn prefetch_guide(&self) {
        crate::prefetch::lines(&self.guide);
    }

    /// The solve's start at span-local time `0 < t <= duration` and one third-order
    /// (Chebyshev) step from there, in seconds (the time cubic scaled by the duration:
    /// no fraction of the span to take first).
    ///
    /// The start is the guide's cubic for the part holding `t`, about 1e-5 of the span
    /// off. With x, x' and x'' there and one division, the step takes that error `e` to
    /// about `C e^3` (below 1e-13 when the step is within its part's limit); two Newton
    /// steps would need a second x after the first, a longer chain of dependent
    /// operations. Where the step is not
    /// trusted (a start far off, near a zero-length handle's end), the callers go to the
    /// bracketed solve. The test of trust is off the value's chain: its branch is
    /// predicted.
    #[inline(always)]
    fn step<const PREFETCH: bool>(&self, t: f64, parts_per_second: f64) -> Step {
        if PREFETCH {
            self.prefetch_guide();
        }
        let scaled = t * parts_per_second;
        // SAFETY: the callers pass `0 < t <= duration`, so `scaled` is a finite number in
        // `(0, GUIDES]` (rounding may land it on `GUIDES`): in `i32`'s range. The checked
        // conversion's saturation and NaN handling were a dozen instructions on the chain
        // from the time to the guide's load.
        let whole: i32 = unsafe { scaled.to_int_unchecked() };
        let k = (whole as usize).min(GUIDES - 1);
        let [a0, a1, a2, a3, limit] = self.guide[k].map(f64::from);
        let s = scaled - k as f64;
        // Powers side by side (Estrin's scheme) rather than Horner's chain, and fused
        // multiply-adds (see `value_inside_met`): the same polynomials in fewer dependent
        // steps, the chain being what a sample waits on.
        let s2 = s * s;
        let guess = s2.fused(a3.fused(s, a2), a1.fused(s, a0));
        let (g2, x, d) = (guess * guess, self.x_seconds, self.rate_seconds);
        // `x(guess) - t` in seconds, the time folded into the first product's sum.
        let miss = x[2].fused(g2 * guess, x[1].fused(g2, x[0].fused(guess, -t)));
        let rate = 1.0 / d[1].fused(g2, d[0].fused(guess, x[0]));
        let half_curvature = d[1].fused(guess, x[1]);
        // The step `n (1 + c2 n)`, `c2 = x'' / (2 x')`, as `n + (x''/2) miss^2 rate^3`: its
        // second term waits on the division for two products side by side, not for `n`
        // and three operations after it.
        let second = (half_curvature * (miss * miss)) * rate;
        let u = (-second).fused(rate * rate, (-miss).fused(rate, guess));
        Step {
            guess,
            u,
            miss,
            limit,
            half_curvature,
            rate,
        }
    }

    /// The Bezier parameter where the curve is at span-local time `t`.
    fn parameter(&self, t: f64) -> f64 {
        // The span's ends exactly (a product could land an ulp inside).
        if !(t > 0.0 && t < self.duration) {
            return if t <= 0.0 {
                0.0
            } else if t >= self.duration {
                1.0
            } else {
                f64::NAN
            };
        }
        parameter_inside_met(self, t)
    }

    /// [`parameter`](Self::parameter) for `0 < t < duration`; `PREFETCH` asks for the
    /// guide's lines first (a span met anew; not the one a cursor sits on, whose lines
    /// are in the cache and whose prefetches would only cost).
    #[inline(always)]
    fn parameter_inside<const PREFETCH: bool>(&self, t: f64, parts_per_second: f64) -> f64 {
        self.solve_inside::<PREFETCH, false>(t, parts_per_second)
    }

    /// The parameter at `0 < t < duration` or (`VALUE`) the value there: the step, taken
    /// when it is within its part's limit; else an out-of-line path, which takes the
    /// step's numbers in registers, so the common path keeps no stack frame (a struct
    /// this size would go through the stack, stored on the common path too).
    #[inline(always)]
    fn solve_inside<const PREFETCH: bool, const VALUE: bool>(&self, t: f64, parts_per_second: f64) -> f64 {
        let step = self.step::<PREFETCH>(t, parts_per_second);
        if step.within_limit() {
            return if VALUE { self.value_at_fused(step.u) } else { step.u };
        }
        let target = t * self.inv_duration;
        let newton = step.newton();
        let Step {
            guess,
            u,
            half_curvature,
            rate,
            ..
        } = step;
        if VALUE {
            self.value_past_limit(target, guess, u, newton, half_curvature, rate)
        } else {
            self.parameter_past_limit(target, guess, u, newton, half_curvature, rate)
        }
    }

    /// The parameter at `target` where the step was past its part's limit: the step
    /// itself if the estimate at its start trusts it, else
    /// [`parameter_after_untrusted`](Self::parameter_after_untrusted).
    #[cold]
    #[inline(never)]
    fn parameter_past_limit(
        &self,
        target: f64,
        guess: f64,
        u: f64,
        newton: f64,
        half_curvature: f64,
        rate: f64,
    ) -> f64 {
        if estimate_trusts(newton, half_curvature, rate, self.x_seconds[2]) && (0.0..=1.0).contains(&u) {
            return u;
        }
        self.parameter_after_untrusted(target, guess, u)
    }

    /// The parameter at `target` where the step was not trusted: one Newton step more
    /// from the stepped parameter (a start far off but converging, as from a short
    /// handle's strongly curved end), else the bracketed solve (near a zero-length
    /// handle's end, where x' vanishes).
    fn parameter_after_untrusted(&self, target: f64, guess: f64, u: f64) -> f64 {
        if (0.0..=1.0).contains(&u) {
            let rate = 1.0 / self.time_rate(u);
            let newton = (self.time_at(u) - target) * rate;
            let c2 = 0.5 * self.time_curvature(u) * rate;
            let polished = u - newton;
            // Newton's error is about c2 n^2.
            if newton * newton * c2.abs() <= 1e-14 && (0.0..=1.0).contains(&polished) {
                return polished;
            }
        }
        self.solve(target, (0.0, 1.0), guess)
    }

    /// Solve `x(u) = target` within the bracket `(lo, hi)` from `guess`.
    fn solve(&self, target: f64, (mut lo, mut hi): (f64, f64), guess: f64) -> f64 {
        // Keep the bracket, take Newton's step when it stays inside and at least halves
        // the bracket's worth of progress, else bisect (Numerical Recipes' rtsafe), so
        // flat stretches of x cannot stall it.
        let mut u = if guess > lo && guess < hi {
            guess
        } else {
            0.5 * (lo + hi)
        };
        for _ in 0..200 {
            let f = self.time_at(u) - target;
            // Within a few ulps of the time asked (normalized to the span): done.
            if f.abs() <= 4.0 * f64::EPSILON * target {
                return u;
            }
            if f < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            if hi - lo <= 2.0 * f64::EPSILON {
                break;
            }
            let df = self.time_rate(u);
            let step = f / df;
            let newton = u - step;
            u = if df > 0.0 && newton > lo && newton < hi && step.abs() < 0.5 * (hi - lo) {
                newton
            } else {
                0.5 * (lo + hi)
            };
        }
        u
    }

    /// The value at span-local time `t` (`0 <= t <= duration`).
    pub fn value(&self, t: f64) -> f64 {
        self.value_with::<true>(t, self.parts_per_second)
    }

    /// [`value`](Self::value) on a span met anew, its [`parts_per_second`](Self::parts_per_second)
    /// given from where the caller has it in cache (this span's own lines are on their way).
    #[inline]
    pub(crate) fn value_met(&self, t: f64, parts_per_second: f64) -> f64 {
        self.value_with::<true>(t, parts_per_second)
    }

    /// `GUIDES / duration`, what finds the guide's part from a time.
    pub(crate) fn parts_per_second(&self) -> f64 {
        self.parts_per_second
    }

    /// [`value`](Self::value) on the span a cursor sits on (its lines in the cache: no
    /// prefetch).
    #[inline]
    pub(crate) fn value_resident(&self, t: f64) -> f64 {
        self.value_with::<false>(t, self.parts_per_second)
    }

    /// [`value_resident`](Self::value_resident) inlined into its caller, compiled with
    /// the caller's instructions ([`values_resident`]'s, within the batch's build).
    #[inline(always)]
    fn value_resident_inline(&self, t: f64) -> f64 {
        if !(t > 0.0 && t < self.duration) {
            return self.value_off_inside(t);
        }
        self.value_inside::<false>(t, self.parts_per_second)
    }

    #[inline(always)]
    fn value_with<const PREFETCH: bool>(&self, t: f64, parts_per_second: f64) -> f64 {
        if !(t > 0.0 && t < self.duration) {
            return self.value_off_inside(t);
        }
        if PREFETCH {
            value_inside_met(self, t, parts_per_second)
        } else {
            value_inside_resident(self, t)
        }
    }

    /// The value at `0 < t < duration`: the solve, then y by Estrin's scheme (its powers
    /// side by side: fewer dependent steps than Horner's, after a solve that is already a
    /// long chain).
    #[inline(always)]
    fn value_inside<const PREFETCH: bool>(&self, t: f64, parts_per_second: f64) -> f64 {
        self.solve_inside::<PREFETCH, true>(t, parts_per_second)
    }

    /// [`value_inside`](Self::value_inside) where the step was past its part's limit.
    #[cold]
    #[inline(never)]
    fn value_past_limit(&self, target: f64, guess: f64, u: f64, newton: f64, half_curvature: f64, rate: f64) -> f64 {
        self.value_at_fused(self.parameter_past_limit(target, guess, u, newton, half_curvature, rate))
    }

    /// `y(u)` by Estrin's scheme in fused multiply-adds (see [`value_inside_met`]).
    #[inline(always)]
    fn value_at_fused(&self, u: f64) -> f64 {
        let (u2, y) = (u * u, self.y);
        u2.fused(y[3].fused(u, y[2]), y[1].fused(u, y[0]))
    }

    /// The value at a span-local time that is not strictly inside: an end's (the start's
    /// exactly), or NaN for a NaN time.
    #[cold]
    fn value_off_inside(&self, t: f64) -> f64 {
        // 0, 1 or NaN here.
        let u = self.parameter(t);
        if u == 0.0 {
            self.y[0]
        } else {
            self.value_at(u)
        }
    }

    /// The values at four times of the span starting at `start`, where all four are
    /// strictly inside it and every step is within its part's limit: the scalar solve's
    /// operations lane by lane, which the compiler packs into vectors (inlined, so it is
    /// compiled with its caller's instructions).
    #[inline(always)]
    fn lanes(&self, start: f64, times: [f64; LANES]) -> Option<[f64; LANES]> {
        let x = times.map(|t| t - start);
        let inside = x.iter().fold(true, |acc, &x| acc & (x > 0.0) & (x < self.duration));
        if !inside {
            return None;
        }
        let mut value = [0.0; LANES];
        let mut trusted = true;
        for k in 0..LANES {
            let step = self.step::<false>(x[k], self.parts_per_second);
            trusted &= step.within_limit();
            value[k] = self.value_at_fused(step.u);
        }
        trusted.then_some(value)
    }

    /// The slope (value per second) at span-local time `t`.
    pub fn slope(&self, t: f64) -> f64 {
        let u = self.parameter(t);
        let (dx, dy) = (self.time_rate(u), self.value_rate(u));
        if dx > 1e-12 {
            return dy / (dx * self.duration);
        }
        // A zero-length handle at this end: x' and y' vanish together; their ratio is
        // the ratio of the second derivatives there.
        let ddx = self.time_curvature(u);
        let ddy = 6.0 * self.y[3] * u + 2.0 * self.y[2];
        if ddx.abs() > 1e-300 {
            ddy / (ddx * self.duration)
        } else {
            (self.value_at(1.0) - self.y[0]) / self.duration
        }
    }
}

/// Values at times `times` of the span starting at `start` into `out` (as long), each what
/// [`BezierSpan::value_resident`] gives at `t - start` (`key_value` where that is 0, as the
/// channel gives its key's value bit for bit): four at a time ([`BezierSpan::lanes`]), the
/// last two or three as a group of four too, else one at a time. Inlined into the batch's
/// build for AVX2 and FMA (`weighted_runs` in `channel/playback.rs`), so a run of a few
/// times costs no call of its own.
#[inline(always)]
pub(crate) fn values_resident(span: &BezierSpan, (start, key_value): (f64, f64), times: &[f64], out: &mut [f64]) {
    let n = times.len().min(out.len());
    let one = |t: f64| {
        let x = t - start;
        if x == 0.0 {
            key_value
        } else {
            span.value_resident_inline(x)
        }
    };
    let mut i = 0;
    while i + LANES <= n {
        let t: [f64; LANES] = times[i..i + LANES].try_into().expect("LANES times");
        match span.lanes(start, t) {
            Some(value) => out[i..i + LANES].copy_from_slice(&value),
            None => {
                for k in 0..LANES {
                    out[i + k] = one(t[k]);
                }
            }
        }
        i += LANES;
    }
    // The last two or three times as one group of four, the last repeated: a group
    // costs less than two solves one at a time, more than one (measured: a last time
    // alone in a group read steady play 5 % slower).
    let rest = n - i;
    if rest >= 2 {
        let t: [f64; LANES] = std::array::from_fn(|k| times[i + k.min(rest - 1)]);
        if let Some(value) = span.lanes(start, t) {
            for (o, v) in out[i..n].iter_mut().zip(value) {
                *o = v;
            }
            return;
        }
    }
    for k in i..n {
        out[k] = one(times[k]);
    }
}

/// [`BezierSpan::value_inside`] on a span met anew (its guide's lines asked for first).
///
/// **Fused multiply-adds.** The solve and the value are spelled with fused multiply-adds
/// ([`Fused::fused`]): on the chain a sample waits on, a fused operation is one step where
/// a product and a sum are two (measured: 0.91x a sample stepping over keys, 0.77x in
/// steady play, 0.91x at random times). It is one correctly rounded operation on every
/// target, so every build gives the same bits: this function and its two siblings are
/// compiled for AVX2 and FMA as well as the baseline (picked at run time), and the
/// baseline's is the C library's `fma` (hardware where the processor has it, software
/// where not); WebAssembly has no fused instruction, and there it is emulated exactly with
/// rounded operations (`crate::fused`, about 20 of them), for the same numbers as the
/// command line.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn value_inside_met(span: &BezierSpan, t: f64, parts_per_second: f64) -> f64 {
    span.value_inside::<true>(t, parts_per_second)
}

/// [`BezierSpan::value_inside`] on the span a cursor sits on (no prefetch), compiled as
/// [`value_inside_met`] is.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn value_inside_resident(span: &BezierSpan, t: f64) -> f64 {
    span.value_inside::<false>(t, span.parts_per_second)
}

/// [`BezierSpan::parameter_inside`] for `0 < t < duration`, compiled as
/// [`value_inside_met`] is.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn parameter_inside_met(span: &BezierSpan, t: f64) -> f64 {
    span.parameter_inside::<true>(t, span.parts_per_second)
}

#[cfg(test)]
mod tests;
