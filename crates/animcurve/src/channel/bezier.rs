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

/// One weighted span: its length and its time and value as cubic polynomials of the
/// Bezier parameter (Horner's form of the Bernstein control points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BezierSpan {
    /// The span's length (seconds).
    pub duration: f64,
    /// `1 / duration`: the solve multiplies rather than divides (a division is a third
    /// of a sample's cost here).
    inv_duration: f64,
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
    /// solve (a guess, so float is plenty). Fifth, the largest Newton step from that
    /// guess that one Chebyshev step turns into a parameter and a value within 1e-13
    /// ([`BezierSpan::step`]); 0 where x' vanishes, which sends every time there to the
    /// bracketed solve. Side by side, so what a time reads is 20 bytes in a row (320
    /// bytes a span, only for weighted spans).
    guide: [[f32; 5]; GUIDES],
}

/// One step of the solve (see [`BezierSpan::step`]).
struct Step {
    /// Where it started.
    guess: f64,
    /// The stepped parameter.
    u: f64,
    /// Whether the step was small enough to trust (the part's step limit).
    trusted: bool,
}

/// The largest Newton step `n` whose Chebyshev step leaves the parameter and the value
/// within 1e-13 where `|C| = |2 c2^2 - c3|` is at most `c`: `|n|^3 (3 c + 1) <= 1e-13`
/// (see [`BezierSpan::step_limit_between`]). Cold: evaluation asks it only where a
/// step is past its part's stored limit.
#[cold]
fn step_limit(c: f64) -> f64 {
    (1e-13 / (3.0 * c + 1.0)).cbrt()
}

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
        step_limit(c)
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

    /// The solve's start at span-local time `0 < t <= duration` (`target` its fraction
    /// of the span) and one third-order (Chebyshev) step from there.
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
    fn step<const PREFETCH: bool>(&self, t: f64, target: f64, parts_per_second: f64) -> Step {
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
        // Powers side by side (Estrin's scheme) rather than Horner's chain: the same
        // polynomials in fewer dependent steps, the chain being what a sample waits on.
        let s2 = s * s;
        let guess = (a0 + a1 * s) + s2 * (a2 + a3 * s);
        let (g2, x) = (guess * guess, self.x);
        let time = (x[0] * guess + x[1] * g2) + x[2] * (g2 * guess);
        let rate = 1.0 / ((x[0] + 2.0 * x[1] * guess) + 3.0 * x[2] * g2);
        let half_curvature = x[1] + 3.0 * x[2] * guess;
        let miss = time - target;
        let newton = miss * rate;
        // The step `n (1 + c2 n)`, `c2 = x'' / (2 x')`, as `n + (x''/2) miss^2 rate^3`: its
        // second term waits on the division for two products side by side, not for `n`
        // and three operations after it.
        let u = (guess - newton) - ((half_curvature * (miss * miss)) * rate) * (rate * rate);
        Step {
            guess,
            u,
            // Within the part's limit, or (rarely asked) the estimate at this start is.
            trusted: newton.abs() <= limit || {
                let c2 = half_curvature * rate;
                newton.abs() <= step_limit((2.0 * c2 * c2 - x[2] * rate).abs())
            },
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
        self.parameter_inside::<true>(t, self.parts_per_second)
    }

    /// [`parameter`](Self::parameter) for `0 < t < duration`; `PREFETCH` asks for the
    /// guide's lines first (a span met anew; not the one a cursor sits on, whose lines
    /// are in the cache and whose prefetches would only cost).
    #[inline(always)]
    fn parameter_inside<const PREFETCH: bool>(&self, t: f64, parts_per_second: f64) -> f64 {
        let target = t * self.inv_duration;
        let step = self.step::<PREFETCH>(t, target, parts_per_second);
        if step.trusted && (0.0..=1.0).contains(&step.u) {
            return step.u;
        }
        self.parameter_after_untrusted(target, step.guess, step.u)
    }

    /// The parameter at `target` where the step was not trusted: one Newton step more
    /// from the stepped parameter (a start far off but converging, as from a short
    /// handle's strongly curved end), else the bracketed solve (near a zero-length
    /// handle's end, where x' vanishes).
    #[cold]
    #[inline(never)]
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

    #[inline(always)]
    fn value_with<const PREFETCH: bool>(&self, t: f64, parts_per_second: f64) -> f64 {
        if !(t > 0.0 && t < self.duration) {
            return self.value_off_inside(t);
        }
        // y by Estrin's scheme (its powers side by side): fewer dependent steps than
        // Horner's, after a solve that is already a long chain.
        let (u, y) = (self.parameter_inside::<PREFETCH>(t, parts_per_second), self.y);
        let u2 = u * u;
        (y[0] + y[1] * u) + u2 * (y[2] + y[3] * u)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirds_are_the_hermite_cubic() {
        // Hermite p0 = 1, p1 = 3, slopes 2 and -1 over 2 s: h(u) at u = t / 2.
        let b = BezierSpan::new(2.0, 1.0, 2.0, None, 3.0, -1.0, None);
        for i in 0..=20 {
            let t = i as f64 * 0.1;
            let u = t / 2.0;
            let (h00, h10, h01, h11) = (
                2.0 * u.powi(3) - 3.0 * u * u + 1.0,
                u.powi(3) - 2.0 * u * u + u,
                -2.0 * u.powi(3) + 3.0 * u * u,
                u.powi(3) - u * u,
            );
            let want = h00 * 1.0 + h10 * 2.0 * 2.0 + h01 * 3.0 - h11 * 2.0;
            assert!((b.value(t) - want).abs() < 1e-14, "t={t}: {} vs {want}", b.value(t));
        }
    }

    #[test]
    fn a_long_handle_pulls_the_curve_and_keeps_its_end_slope() {
        // A flat start with a handle 0.9 of the way: the curve stays low longer.
        let long = BezierSpan::new(1.0, 0.0, 0.0, Some(0.9), 1.0, 0.0, None);
        let short = BezierSpan::new(1.0, 0.0, 0.0, Some(0.1), 1.0, 0.0, None);
        assert!(long.value(0.5) < short.value(0.5));
        // End values and slopes are the keys'.
        for b in [long, short] {
            assert_eq!(b.value(0.0), 0.0);
            assert!((b.value(1.0) - 1.0).abs() < 1e-15);
            assert!(b.slope(0.0).abs() < 1e-12 && b.slope(1.0).abs() < 1e-9);
        }
        // A zero-length handle still has a slope: the other handle's direction.
        let zero = BezierSpan::new(1.0, 0.0, 5.0, Some(0.0), 1.0, 0.0, None);
        assert!(zero.slope(0.0).is_finite());
    }

    #[test]
    fn regression_is_the_ellipse_and_keep_ratio_lands_on_it() {
        // Contained, or outside the square but inside the ellipse: not regressive.
        assert!(!is_regressive(1.0, 1.0) && !is_regressive(1.2, 0.2));
        assert!(is_regressive(1.5, 1.0) && is_regressive(0.0, 1.2));
        // Keep ratio: the ratio kept, the pair just inside the limit.
        let (a, b) = keep_ratio(3.0, 1.5);
        assert!((a / b - 2.0).abs() < 1e-4, "{a} {b}");
        let limit = |x: f64, y: f64| x * x + y * y - 2.0 * (x + y) + x * y + 1.0;
        assert!(limit(a, b) < 0.0 && limit(a + 2e-5, b + 2e-5) > 0.0, "{a} {b}");
        assert!(!is_regressive(a, b));
        // Its time is then monotone: no value twice.
        let s = BezierSpan::new(1.0, 0.0, 1.0, Some(3.0), 1.0, 1.0, Some(1.5));
        let xs: Vec<f64> = (0..=1000).map(|i| s.time_at(i as f64 / 1000.0)).collect();
        assert!(xs.windows(2).all(|w| w[1] >= w[0] - 1e-12));
    }

    #[test]
    fn the_guided_step_is_as_accurate_as_the_bracketed_solve() {
        // Random handle pairs (contained, long, near-zero): the fast path's parameter
        // within 1e-12 of the bracketed solve's to a few ulps, and its value within 1e-12
        // of the cubic's size from the value there.
        let mut seed = 7u64;
        let mut unit = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut worst_parameter, mut worst_value) = (0.0f64, 0.0f64);
        let mut trusted = 0;
        for case in 0..2000 {
            let pick = |u: f64| match case % 4 {
                0 => 0.05 + 0.5 * u,
                1 => 1.3 * u,
                2 => 1e-9 * u,
                _ => u,
            };
            let (l0, l1) = (pick(unit()), pick(unit()));
            let b = BezierSpan::new(2.0, 0.0, 3.0 * unit() - 1.5, Some(2.0 * l0), 1.0, 1.0, Some(2.0 * l1));
            let size = b.y[1].abs() + b.y[2].abs() + b.y[3].abs();
            for j in 1..200 {
                let target = (j as f64 / 200.0 + 1e-3 * unit()).min(1.0);
                let exact = b.solve(target, (0.0, 1.0), 0.5);
                worst_parameter = worst_parameter.max((b.parameter(target * 2.0) - exact).abs());
                worst_value = worst_value.max((b.value(target * 2.0) - b.value_at(exact)).abs() / size);
                if case % 4 == 0 {
                    trusted += b.step::<true>(target * 2.0, target, b.parts_per_second).trusted as usize;
                }
            }
        }
        assert!(worst_parameter <= 1e-12, "worst parameter gap {worst_parameter:e}");
        assert!(worst_value <= 1e-12, "worst value gap {worst_value:e}");
        // For handles inside their span, the one step is the usual path.
        assert!(trusted > 500 * 199 * 9 / 10, "{trusted} trusted steps of {}", 500 * 199);
    }

    #[test]
    fn times_off_the_inside_are_the_ends_or_nan() {
        let b = BezierSpan::new(2.0, 1.0, 0.5, Some(1.5), 3.0, -1.0, Some(0.2));
        assert_eq!((b.value(0.0), b.value(-1.0)), (1.0, 1.0));
        assert!((b.value(2.0) - 3.0).abs() < 1e-15 && b.value(2.0) == b.value(5.0));
        assert_eq!((b.parameter(0.0), b.parameter(2.0)), (0.0, 1.0));
        assert!(b.value(f64::NAN).is_nan() && b.parameter(f64::NAN).is_nan());
    }

    #[test]
    fn the_solve_lands_on_the_time_asked() {
        let b = BezierSpan::new(3.0, 0.0, 1.0, Some(2.5), 2.0, -4.0, Some(2.9));
        for i in 1..300 {
            let t = i as f64 * 0.01;
            let u = b.parameter(t);
            assert!((b.time_at(u) * 3.0 - t).abs() < 1e-12, "t={t}");
        }
    }
}
